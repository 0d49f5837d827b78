#include "jawsim/lattice/convex_pieces.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace jawsim {

std::vector<Vec3> fibonacci_directions(int count) {
  // Point k at height z = 1 - (2k + 1) / N, turned by the golden angle 2 pi (1 - 1/phi)
  // from the one before: equal areas per point, no two at the same longitude.
  std::vector<Vec3> u;
  u.reserve(static_cast<std::size_t>(std::max(count, 0)));
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < count; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / count;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    u.emplace_back(r * std::cos(golden * k), r * std::sin(golden * k), z);
  }
  return u;
}

namespace {

// Angle of p about the vertical axis through a, from +Z toward +X, rad.
double arch_angle(const Vec3& p, const Vec3& a) {
  return std::atan2(p.x() - a.x(), p.z() - a.z());
}

// The k-DOP of `points` along `dirs`, grown by margin.
ConvexPiece dop_piece(const std::vector<Vec3>& points, const std::vector<Vec3>& dirs, BodyId body,
                      double margin_m) {
  ConvexPiece piece;
  piece.body = body;
  for (const Vec3& u : dirs) {
    double d = -std::numeric_limits<double>::infinity();
    for (const Vec3& p : points) d = std::max(d, u.dot(p));
    piece.n_B.push_back(u);
    piece.d_m.push_back(d + margin_m);
  }
  // The six axis planes are among dirs: the box is the piece's extent along them.
  for (int a = 0; a < 3; ++a) {
    piece.box_max_B[a] = std::numeric_limits<double>::infinity();
    piece.box_min_B[a] = -std::numeric_limits<double>::infinity();
  }
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    for (int a = 0; a < 3; ++a) {
      if (dirs[k] == Vec3::Unit(a)) piece.box_max_B[a] = piece.d_m[k];
      if (dirs[k] == -Vec3::Unit(a)) piece.box_min_B[a] = -piece.d_m[k];
    }
  }
  return piece;
}

}  // namespace

std::vector<ConvexPiece> wedge_pieces(const std::vector<Vec3>& vertices_B,
                                      const std::vector<std::array<int, 3>>& triangles, BodyId body,
                                      const WedgeSlicing& s) {
  std::vector<ConvexPiece> pieces;
  if (vertices_B.empty() || s.pieces < 1 || s.bands < 1) return pieces;
  const std::size_t n = vertices_B.size();
  std::vector<double> phi(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    phi[i] = arch_angle(vertices_B[i], s.axis_point_B);
    y[i] = vertices_B[i].y();
  }
  const auto [phi_lo, phi_hi] = std::minmax_element(phi.begin(), phi.end());
  const auto [y_lo, y_hi] = std::minmax_element(y.begin(), y.end());
  const double phi0 = *phi_lo, width = std::max(*phi_hi - *phi_lo, 1e-12) / s.pieces;
  const double y0 = *y_lo, height = std::max(*y_hi - *y_lo, 1e-12) / s.bands;
  auto cell_of = [&](int i) {
    const int w = std::clamp(static_cast<int>((phi[i] - phi0) / width), 0, s.pieces - 1);
    const int b = std::clamp(static_cast<int>((y[i] - y0) / height), 0, s.bands - 1);
    return w * s.bands + b;
  };
  // Each cell's points: its own vertices and every vertex of a triangle touching it.
  const int cells = s.pieces * s.bands;
  std::vector<std::vector<char>> member(cells, std::vector<char>(n, 0));
  for (std::size_t i = 0; i < n; ++i) member[cell_of(static_cast<int>(i))][i] = 1;
  for (const auto& t : triangles) {
    for (int c = 0; c < 3; ++c) {
      const int cell = cell_of(t[c]);
      for (int v : t) member[cell][v] = 1;
    }
  }
  std::vector<Vec3> base = fibonacci_directions(s.directions);
  for (int a = 0; a < 3; ++a) {
    base.push_back(Vec3::Unit(a));
    base.push_back(-Vec3::Unit(a));
  }
  for (int cell = 0; cell < cells; ++cell) {
    std::vector<Vec3> points;
    for (std::size_t i = 0; i < n; ++i)
      if (member[cell][i]) points.push_back(vertices_B[i]);
    if (points.empty()) continue;
    // The wedge's sides: the vertical planes at its two bounding angles, outward.
    std::vector<Vec3> dirs = base;
    const double a0 = phi0 + (cell / s.bands) * width, a1 = a0 + width;
    dirs.emplace_back(-std::cos(a0), 0.0, std::sin(a0));  // below a0: toward smaller phi
    dirs.emplace_back(std::cos(a1), 0.0, -std::sin(a1));  // beyond a1
    pieces.push_back(dop_piece(points, dirs, body, s.margin_m));
  }
  return pieces;
}

}  // namespace jawsim
