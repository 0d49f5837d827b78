#include "jawsim/face/lip_field.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <utility>

namespace jawsim {

namespace {

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

Vec3 node(const Eigen::VectorXd& x, int i) {
  return x.segment<3>(3 * i);
}

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];  // path halving
  return i;
}

// Vertex sets of the boundary loops (edges used by one triangle), joined through the
// boundary edges with union-find, and each loop's total edge length.
std::vector<std::pair<double, std::vector<int>>> boundary_loops(
    const Eigen::VectorXd& x, const std::vector<std::array<int, 3>>& triangles) {
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : triangles)
    for (int e = 0; e < 3; ++e) ++uses[std::minmax(t[e], t[(e + 1) % 3])];
  const int n = static_cast<int>(x.size() / 3);
  std::vector<int> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<char> on_boundary(static_cast<std::size_t>(n), 0);
  std::vector<std::pair<int, int>> edges;
  for (const auto& [e, count] : uses) {
    if (count != 1) continue;
    edges.push_back(e);
    on_boundary[e.first] = on_boundary[e.second] = 1;
    parent[find_root(parent, e.first)] = find_root(parent, e.second);
  }
  std::map<int, std::pair<double, std::vector<int>>> loops;
  for (const auto& [a, b] : edges)
    loops[find_root(parent, a)].first += (node(x, a) - node(x, b)).norm();
  for (int i = 0; i < n; ++i)
    if (on_boundary[i]) loops[find_root(parent, i)].second.push_back(i);
  std::vector<std::pair<double, std::vector<int>>> out;
  for (auto& [root, loop] : loops) out.push_back(std::move(loop));
  return out;
}

}  // namespace

std::vector<float> lip_field(const Eigen::VectorXd& rest_x_W,
                             const std::vector<std::array<int, 3>>& triangles) {
  const int n = static_cast<int>(rest_x_W.size() / 3);
  std::vector<float> w(static_cast<std::size_t>(n), kNoLip);
  auto loops = boundary_loops(rest_x_W, triangles);
  if (loops.size() < 2) return w;
  const auto& mouth = std::min_element(loops.begin(), loops.end())->second;
  Vec3 c = Vec3::Zero();
  for (int i : mouth) c += node(rest_x_W, i);
  c /= static_cast<double>(mouth.size());
  double a = 0.0;
  for (int i : mouth) a = std::max(a, std::abs(node(rest_x_W, i).x() - c.x()));
  if (a <= 0.0) return w;
  for (int i = 0; i < n; ++i) {
    const Vec3 p = node(rest_x_W, i);
    if (p.z() < c.z() - a) continue;  // far behind the mouth
    const double s = (p.x() - c.x()) / a;
    const double dy = p.y() - c.y();
    const double d = dy / (dy > 0.0 ? 0.36 * a : 0.42 * a);
    w[i] = static_cast<float>(std::min(s * s + d * d, static_cast<double>(kNoLip)));
  }
  return w;
}

std::vector<float> lip_field_if_any(const Eigen::VectorXd& rest_x_W,
                                    const std::vector<std::array<int, 3>>& triangles) {
  std::vector<float> q = lip_field(rest_x_W, triangles);
  if (std::none_of(q.begin(), q.end(), [](float v) { return v < 1.0f; })) q.clear();
  return q;
}

float lip_weight_of(float field) {
  return static_cast<float>(1.0 - smoothstep(kLipEdges[0], kLipEdges[1], field));
}

}  // namespace jawsim
