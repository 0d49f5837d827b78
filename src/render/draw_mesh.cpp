#include "jawsim/render/draw_mesh.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace jawsim::render {

DrawMesh mesh_view(const std::vector<Vec3>& vertices,
                   const std::vector<std::array<int, 3>>& triangles) {
  DrawMesh m;
  // Vec3 is a fixed-size, unaligned Eigen vector of 3 doubles: 24 bytes, packed.
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be 3 packed doubles");
  m.positions = vertices.empty() ? nullptr : vertices.front().data();
  m.vertex_count = static_cast<int>(vertices.size());
  m.triangles = triangles.data();
  m.triangle_count = static_cast<int>(triangles.size());
  return m;
}

DrawMesh mesh_view(const Eigen::VectorXd& xyz, const std::vector<std::array<int, 3>>& triangles) {
  DrawMesh m;
  m.positions = xyz.data();
  m.vertex_count = static_cast<int>(xyz.size() / 3);
  m.triangles = triangles.data();
  m.triangle_count = static_cast<int>(triangles.size());
  return m;
}

namespace {

Eigen::Vector3d position(const DrawMesh& mesh, int i) {
  return Eigen::Map<const Eigen::Vector3d>(mesh.positions + 3 * static_cast<long>(i));
}

void check_triangle(const DrawMesh& mesh, const std::array<int, 3>& t) {
  for (int v : t) {
    if (v < 0 || v >= mesh.vertex_count) {
      throw std::invalid_argument("render: triangle index " + std::to_string(v) +
                                  " out of range (" + std::to_string(mesh.vertex_count) +
                                  " vertices)");
    }
  }
}

}  // namespace

void area_weighted_normals(const DrawMesh& mesh, std::vector<Eigen::Vector3f>& n_M) {
  std::vector<Eigen::Vector3d> sum(static_cast<std::size_t>(mesh.vertex_count),
                                   Eigen::Vector3d::Zero());
  for (int k = 0; k < mesh.triangle_count; ++k) {
    const std::array<int, 3>& t = mesh.triangles[k];
    check_triangle(mesh, t);
    const Eigen::Vector3d a = position(mesh, t[0]);
    // |(b - a) x (c - a)| = 2 area: summing the raw cross products weights by area.
    const Eigen::Vector3d n2A = (position(mesh, t[1]) - a).cross(position(mesh, t[2]) - a);
    for (int v : t) sum[static_cast<std::size_t>(v)] += n2A;
  }
  n_M.resize(sum.size());
  for (std::size_t i = 0; i < sum.size(); ++i) {
    const double len = sum[i].norm();
    n_M[i] = len > 0.0 ? Eigen::Vector3f((sum[i] / len).cast<float>()) : Eigen::Vector3f::Zero();
  }
}

void unique_edges(const DrawMesh& mesh, std::vector<std::array<int, 2>>& edges) {
  edges.clear();
  edges.reserve(3 * static_cast<std::size_t>(mesh.triangle_count));
  for (int k = 0; k < mesh.triangle_count; ++k) {
    const std::array<int, 3>& t = mesh.triangles[k];
    check_triangle(mesh, t);
    for (int e = 0; e < 3; ++e) {
      const int a = t[e], b = t[(e + 1) % 3];
      edges.push_back({std::min(a, b), std::max(a, b)});
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
}

}  // namespace jawsim::render
