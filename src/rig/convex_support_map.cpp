#include "jawsim/rig/convex_support_map.hpp"

#include <LinearMath/btConvexHullComputer.h>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace jawsim {

ConvexSupportMap::ConvexSupportMap(std::vector<Vec3> p,
                                   const std::vector<std::pair<int, int>>& edges)
    : p_(std::move(p)) {
  const int n = vertex_count();
  std::vector<int> degree(static_cast<std::size_t>(n), 0);
  for (const auto& [a, b] : edges) {
    if (a < 0 || b < 0 || a >= n || b >= n || a == b) {
      throw std::invalid_argument("ConvexSupportMap: edge (" + std::to_string(a) + ", " +
                                  std::to_string(b) + ") is not between two of the " +
                                  std::to_string(n) + " vertices");
    }
    ++degree[static_cast<std::size_t>(a)];
    ++degree[static_cast<std::size_t>(b)];
  }
  first_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (int i = 0; i < n; ++i) {
    if (degree[static_cast<std::size_t>(i)] == 0) {
      throw std::invalid_argument("ConvexSupportMap: vertex " + std::to_string(i) + " has no edge");
    }
    first_[static_cast<std::size_t>(i) + 1] =
        first_[static_cast<std::size_t>(i)] + degree[static_cast<std::size_t>(i)];
  }
  neighbours_.resize(static_cast<std::size_t>(first_.back()));
  std::vector<int> fill(first_.begin(), first_.end() - 1);
  for (const auto& [a, b] : edges) {
    neighbours_[static_cast<std::size_t>(fill[static_cast<std::size_t>(a)]++)] = {
        p_[static_cast<std::size_t>(b)], b};
    neighbours_[static_cast<std::size_t>(fill[static_cast<std::size_t>(b)]++)] = {
        p_[static_cast<std::size_t>(a)], a};
  }
  // The start table: the scan's answer through each cell's centre.
  start_.resize(6 * kCells * kCells);
  for (int face = 0; face < 6; ++face) {
    const int a = face / 2;
    for (int i = 0; i < kCells; ++i) {
      for (int j = 0; j < kCells; ++j) {
        Vec3 d;
        d[a] = face % 2 ? -1.0 : 1.0;
        d[(a + 1) % 3] = -1.0 + (2.0 * i + 1.0) / kCells;
        d[(a + 2) % 3] = -1.0 + (2.0 * j + 1.0) / kCells;
        start_[static_cast<std::size_t>((face * kCells + i) * kCells + j)] = scan(d);
      }
    }
  }
}

int ConvexSupportMap::cell(const Vec3& d) {
  const Vec3 m = d.cwiseAbs();
  const int a = (m.x() >= m.y() && m.x() >= m.z()) ? 0 : (m.y() >= m.z() ? 1 : 2);
  if (!(m[a] > 0.0)) return 0;  // d = 0 (or not finite): any start will do
  const int face = 2 * a + (d[a] < 0.0 ? 1 : 0);
  auto bin = [&](double u) {  // u in [-1, 1] -> 0 .. kCells - 1
    return std::clamp(static_cast<int>((u / m[a] + 1.0) * 0.5 * kCells), 0, kCells - 1);
  };
  return (face * kCells + bin(d[(a + 1) % 3])) * kCells + bin(d[(a + 2) % 3]);
}

int ConvexSupportMap::climb(const Vec3& d, int start) const {
  int best = start;
  double best_dot = d.dot(p_[static_cast<std::size_t>(best)]);
  for (;;) {  // each move raises best_dot strictly: no vertex is visited twice
    int next = best;
    const Neighbour* nb = neighbours_.data() + first_[static_cast<std::size_t>(best)];
    const Neighbour* const end = neighbours_.data() + first_[static_cast<std::size_t>(best) + 1];
    for (; nb != end; ++nb) {
      const double v = d.dot(nb->p);
      if (v > best_dot) {
        best_dot = v;
        next = nb->index;
      }
    }
    if (next == best) return best;
    best = next;
  }
}

int ConvexSupportMap::scan(const Vec3& d) const {
  int best = 0;
  double best_dot = d.dot(p_[0]);
  for (int i = 1; i < vertex_count(); ++i) {
    const double v = d.dot(p_[static_cast<std::size_t>(i)]);
    if (v > best_dot) {
      best_dot = v;
      best = i;
    }
  }
  return best;
}

ConvexSupportMap shrunk_convex_hull(const std::vector<Vec3>& points, double shrink,
                                    double* shrunk) {
  btConvexHullComputer hull;
  // shrinkClamp 0.25: never shrink by more than a quarter of the hull's inner radius.
  const double taken = points.empty()
                           ? -1.0
                           : hull.compute(points[0].data(), static_cast<int>(sizeof(Vec3)),
                                          static_cast<int>(points.size()), shrink, 0.25);
  if (shrunk) *shrunk = taken;
  if (taken < 0.0 || hull.vertices.size() < 4) {
    throw std::runtime_error("no convex hull with volume");
  }
  std::vector<Vec3> p(static_cast<std::size_t>(hull.vertices.size()));
  for (int i = 0; i < hull.vertices.size(); ++i) {
    const btVector3& v = hull.vertices[i];
    p[static_cast<std::size_t>(i)] = Vec3(v.x(), v.y(), v.z());
  }
  // Each edge is stored twice (one per direction, the other its reverse): keep one.
  std::vector<std::pair<int, int>> edges;
  edges.reserve(static_cast<std::size_t>(hull.edges.size() / 2));
  for (int i = 0; i < hull.edges.size(); ++i) {
    const btConvexHullComputer::Edge& e = hull.edges[i];
    const int a = e.getSourceVertex(), b = e.getTargetVertex();
    if (a < b) edges.emplace_back(a, b);
  }
  return ConvexSupportMap(std::move(p), edges);
}

}  // namespace jawsim
