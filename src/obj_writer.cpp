#include "jawsim/obj_writer.hpp"

#include <cstdio>
#include <memory>
#include <stdexcept>

namespace jawsim {

void write_obj(const std::filesystem::path& file, const Eigen::VectorXd& x_W,
               const std::vector<std::array<int, 3>>& triangles) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> out(std::fopen(file.c_str(), "w"), &std::fclose);
  if (!out) throw std::runtime_error("cannot write " + file.string());
  std::fputs("# jawsim outer skin layer, metres, head frame\n", out.get());
  // %.9g keeps nanometres at face scale: far below any displacement that matters.
  for (Eigen::Index i = 0; i + 2 < x_W.size(); i += 3) {
    std::fprintf(out.get(), "v %.9g %.9g %.9g\n", x_W[i], x_W[i + 1], x_W[i + 2]);
  }
  for (const auto& t : triangles)
    std::fprintf(out.get(), "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
  if (std::ferror(out.get()) != 0 || std::fclose(out.release()) != 0) {
    throw std::runtime_error("error writing " + file.string());
  }
}

}  // namespace jawsim
