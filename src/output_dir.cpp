#include "jawsim/output_dir.hpp"

#include "jawsim/errors.hpp"
#include "jawsim/run_limits.hpp"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>

namespace jawsim {

namespace fs = std::filesystem;

namespace {

std::string unique_suffix() {
  std::random_device rd;
  return std::to_string(::getpid()) + "-" + std::to_string(rd() % 1000000u);
}

}  // namespace

StagedOutputDir::StagedOutputDir(fs::path final_dir) : final_(std::move(final_dir)) {
  const std::string label = final_.string();
  if (final_.empty()) throw InputError("command line", "--out", "empty output path");
  std::error_code ec;
  const fs::file_status st = fs::status(final_, ec);
  if (fs::exists(st) && !fs::is_directory(st)) {
    throw InputError("command line", "--out", "'" + label + "' exists and is not a folder");
  }
  fs::path parent = final_.has_parent_path() ? final_.parent_path() : fs::path(".");
  if (final_.filename().empty()) {  // "out/" -> parent of "out"
    final_ = final_.parent_path();
    parent = final_.has_parent_path() ? final_.parent_path() : fs::path(".");
  }
  if (!fs::is_directory(parent, ec)) {
    throw InputError("command line", "--out",
                     "parent folder '" + parent.string() + "' of the output does not exist");
  }
  staging_ = parent / ("." + final_.filename().string() + ".staging-" + unique_suffix());
  if (!fs::create_directory(staging_, ec)) {
    throw InputError("command line", "--out",
                     "cannot create a folder in '" + parent.string() + "': " + ec.message());
  }
}

StagedOutputDir::~StagedOutputDir() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagedOutputDir::commit() {
  // A signal that came after the last step (while rendering, encoding or charting)
  // still abandons the run: the earlier result stays.
  if (stop_signal() != 0) throw Interrupted(stop_signal());
  std::error_code ec;
  if (fs::exists(final_, ec)) {
    // Swap the two folders atomically, then delete what used to be the result.
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, final_.c_str(), RENAME_EXCHANGE) != 0) {
      throw std::runtime_error("cannot move the result into '" + final_.string() +
                               "': " + std::strerror(errno));
    }
    committed_ = true;
    fs::remove_all(staging_, ec);  // now the old result
    return;
  }
  fs::rename(staging_, final_, ec);
  if (ec) {
    throw std::runtime_error("cannot move the result into '" + final_.string() +
                             "': " + ec.message());
  }
  committed_ = true;
}

}  // namespace jawsim
