#include "jawsim/mesh/mesh_checks.hpp"

#include "jawsim/base/errors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <unordered_map>

namespace jawsim {

namespace {

[[noreturn]] void fail(const MeshOrigin& o, const std::string& problem) {
  throw InputError(o.scene_file, o.key_path, "mesh file '" + o.mesh_file + "': " + problem);
}

std::string point(const Vec3& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.6g, %.6g, %.6g)", p.x(), p.y(), p.z());
  return buf;
}

double bounding_diagonal_squared(const std::vector<Vec3>& vertices) {
  if (vertices.empty()) return 0.0;
  Vec3 lo = vertices.front(), hi = vertices.front();
  for (const Vec3& p : vertices) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).squaredNorm();
}

}  // namespace

void check_finite_vertices(const std::vector<Vec3>& vertices, const MeshOrigin& origin) {
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    // Loaders renumber vertices, so the file's own numbering is not known here.
    if (!vertices[i].allFinite()) fail(origin, "a vertex has a coordinate that is not finite");
  }
}

void check_triangles(const std::vector<Vec3>& vertices,
                     const std::vector<std::array<int, 3>>& triangles, const MeshOrigin& origin) {
  const int n = static_cast<int>(vertices.size());
  // Twice the area is |(b - a) x (c - a)|; compare squares, so no sqrt per triangle.
  const double min_twice_area = 2e-12 * bounding_diagonal_squared(vertices);
  for (std::size_t k = 0; k < triangles.size(); ++k) {
    const std::array<int, 3>& t = triangles[k];
    for (int v : t) {
      if (v < 0 || v >= n)
        fail(origin, "triangle " + std::to_string(k) + " names a vertex that does not exist");
    }
    // Corners by position (loaders renumber vertices and triangles), formatted only for
    // the message: three snprintf calls per triangle were most of a face load's checks.
    auto corners = [&] {
      return point(vertices[t[0]]) + ", " + point(vertices[t[1]]) + ", " + point(vertices[t[2]]);
    };
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      fail(origin, "a triangle uses one vertex twice: " + corners());
    const Vec3 twice_area =
        (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
    if (twice_area.squaredNorm() <= min_twice_area * min_twice_area)
      fail(origin, "a triangle has zero area (degenerate): " + corners());
  }
}

void check_manifold(const SurfaceMesh& mesh, const MeshOrigin& origin) {
  std::unordered_map<std::uint64_t, int> uses;  // undirected edge (lo, hi) -> triangles
  uses.reserve(3 * mesh.triangles.size());
  for (const std::array<int, 3>& t : mesh.triangles) {
    for (int e = 0; e < 3; ++e) {
      const auto lo = static_cast<std::uint32_t>(std::min(t[e], t[(e + 1) % 3]));
      const auto hi = static_cast<std::uint32_t>(std::max(t[e], t[(e + 1) % 3]));
      if (++uses[(static_cast<std::uint64_t>(lo) << 32) | hi] > 2) {
        fail(origin, "the edge " + point(mesh.vertices_W[lo]) + " - " + point(mesh.vertices_W[hi]) +
                         " belongs to more than two triangles (the surface is not a manifold)");
      }
    }
  }
}

}  // namespace jawsim
