#pragma once
// Running the jawsim binary from a test: a scratch folder per test, the command's exit
// code and its captured stdout and stderr. Shared by the CLI, render-run, compare and
// robustness tests.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace jawsim::testing {

namespace fs = std::filesystem;

struct Outcome {
  int exit_code = -1;  ///< the exit status, or 128 + N for death by signal N
  std::string out, err;
};

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline nlohmann::json load_json(const fs::path& p) {
  return nlohmann::json::parse(read_file(p));
}

/// The contract's two-node chain for 0.5 s at 20 fps, traced: fast enough for any CLI test.
inline nlohmann::json chain_scene() {
  return nlohmann::json::parse(R"({
    "duration_s": 0.5, "fps": 20,
    "integrator": {"method": "rk4", "dt_s": 0.001},
    "skin": {"lattice": {
      "nodes": [{"x": [0.1, 0, 0], "mass_kg": 1.0}, {"x": [0.2, 0, 0], "mass_kg": 0.5}],
      "springs": [{"a": 0, "b": 1, "ks": 100.0, "rest_m": 0.05}],
      "anchors": [{"node": 0, "body": "world", "point": [0, 0, 0], "ks": 100.0, "rest_m": 0.0}]}},
    "output": {"trace": true}})");
}

/// A fixture with an empty scratch folder named for the test, removed afterwards.
class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("jawsim_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name() + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Runs `jawsim ARGS` through the shell, with `env` (e.g. "PATH=/x") before it and
  /// from `cwd` when given; stdin is /dev/null.
  Outcome jawsim(const std::string& args, const std::string& env = "", const fs::path& cwd = {}) {
    const fs::path o = dir_ / "stdout.txt", e = dir_ / "stderr.txt";
    std::string cmd;
    if (!cwd.empty()) cmd = "cd '" + cwd.string() + "' && ";
    cmd += env + (env.empty() ? "" : " ") + "'" + JAWSIM_BINARY + "' " + args + " >'" + o.string() +
           "' 2>'" + e.string() + "' </dev/null";
    const int status = std::system(cmd.c_str());
    Outcome r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = read_file(o);
    r.err = read_file(e);
    return r;
  }

  fs::path write_scene(const std::string& name, const nlohmann::json& j) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << j.dump(2);
    return p;
  }

  fs::path write_text(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

  /// Staging folders left beside an output would be half-written results.
  bool no_staging_left() const {
    for (const auto& e : fs::directory_iterator(dir_)) {
      if (e.path().filename().string().find(".staging-") != std::string::npos) return false;
    }
    return true;
  }

  static int lines(const std::string& s) {
    return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
  }

  fs::path dir_;
};

}  // namespace jawsim::testing
