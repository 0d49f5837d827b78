#pragma once
// Shapes with known projections and an independent pinhole model for the render tests.

#include "jawsim/render/camera.hpp"
#include "jawsim/render/image.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

namespace jawsim::render::testing {

struct Shape {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
};

/// Axis-aligned cube of edge `size` centred on the origin, triangles outward (CCW).
inline Shape cube(double size = 1.0) {
  Shape s;
  const double h = 0.5 * size;
  for (int k = 0; k < 8; ++k)
    s.vertices.emplace_back(k & 1 ? h : -h, k & 2 ? h : -h, k & 4 ? h : -h);
  // Each face as a quad (a, b, c, d) counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    s.triangles.push_back({q[0], q[1], q[2]});
    s.triangles.push_back({q[0], q[2], q[3]});
  }
  return s;
}

/// Icosphere of radius r about the origin: an icosahedron split `levels` times, new
/// vertices pushed onto the sphere (20 * 4^levels triangles, outward).
inline Shape icosphere(int levels, double r = 1.0) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  Shape s;
  const double base[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                              {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                              {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (const auto& v : base) s.vertices.push_back(Vec3(v[0], v[1], v[2]).normalized());
  s.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      s.vertices.push_back((s.vertices[a] + s.vertices[b]).normalized());
      return mid[key] = static_cast<int>(s.vertices.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& f : s.triangles) {
      const int ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
      next.push_back({f[0], ab, ca});
      next.push_back({f[1], bc, ab});
      next.push_back({f[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    s.triangles = std::move(next);
  }
  for (Vec3& v : s.vertices) v *= r;
  return s;
}

/// Square of edge `size` in the plane z = z0 centred on (cx, cy), facing +Z.
inline Shape quad(double size, double cx, double cy, double z0) {
  const double h = 0.5 * size;
  Shape s;
  s.vertices = {Vec3(cx - h, cy - h, z0), Vec3(cx + h, cy - h, z0), Vec3(cx + h, cy + h, z0),
                Vec3(cx - h, cy + h, z0)};
  s.triangles = {{0, 1, 2}, {0, 2, 3}};
  return s;
}

/// A camera on +Z at distance d looking at the origin, up +Y: the camera frame is the
/// world frame shifted by d along Z, so a world point (x, y, z) has camera coordinates
/// (x, y, z - d) and lies at depth d - z in front of the eye.
inline Camera axis_camera(double d, double fov_y_rad) {
  Camera c;
  c.p_WE = Vec3(0, 0, d);
  c.p_WT = Vec3::Zero();
  c.up_W = Vec3::UnitY();
  c.fov_y_rad = fov_y_rad;
  c.near_m = 0.1;
  c.far_m = 100.0;
  return c;
}

/// Pinhole projection for axis_camera, written out independently of Camera's matrices:
/// focal length f = (H / 2) / tan(fov_y / 2) pixels, u = W / 2 + f x / (d - z) to the
/// right, v = H / 2 - f y / (d - z) down from the top edge (pixel (i, j) has its centre
/// at (i + 0.5, j + 0.5)).
inline Eigen::Vector2d pinhole(const Vec3& p_W, double d, double fov_y_rad, int W, int H) {
  const double f = 0.5 * H / std::tan(0.5 * fov_y_rad);
  const double depth = d - p_W.z();
  return {0.5 * W + f * p_W.x() / depth, 0.5 * H - f * p_W.y() / depth};
}

/// Area (px^2) and centroid of a simple polygon (shoelace formula).
inline std::pair<double, Eigen::Vector2d> polygon_area_centroid(
    const std::vector<Eigen::Vector2d>& p) {
  double a2 = 0.0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d& u = p[i];
    const Eigen::Vector2d& v = p[(i + 1) % p.size()];
    const double cross = u.x() * v.y() - v.x() * u.y();
    a2 += cross;
    c += cross * (u + v);
  }
  return {0.5 * std::abs(a2), c / (3.0 * a2)};
}

/// Convex hull (Andrew's monotone chain), counter-clockwise in (u, v).
inline std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const auto& o, const auto& a, const auto& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

/// Coverage of a pixel by a flat (unshaded) colour over the background, from the
/// projection of (pixel - bg) onto (colour - bg): 0 background, 1 fully covered, the
/// anti-aliased edge pixels in between. Summing it gives the silhouette area in px^2.
/// Both colours are first rounded to 8 bits as GL stores them: otherwise every
/// background pixel would count a sliver of coverage (0.1 is stored as 26/255).
inline double coverage(const Image& img, int x, int y, const Eigen::Vector3d& bg,
                       const Eigen::Vector3d& colour) {
  auto stored = [](const Eigen::Vector3d& c) {
    return Eigen::Vector3d((255.0 * c).array().round());
  };
  const std::uint8_t* p = img.pixel(x, y);
  const Eigen::Vector3d q(p[0], p[1], p[2]);
  const Eigen::Vector3d d = stored(colour) - stored(bg);
  return std::clamp((q - stored(bg)).dot(d) / d.squaredNorm(), 0.0, 1.0);
}

/// Silhouette area (px^2) and centroid (u, v) of a flat colour, from coverage.
inline std::pair<double, Eigen::Vector2d> silhouette(const Image& img, const Eigen::Vector3d& bg,
                                                     const Eigen::Vector3d& colour) {
  double area = 0.0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const double c = coverage(img, x, y, bg, colour);
      area += c;
      sum += c * Eigen::Vector2d(x + 0.5, y + 0.5);
    }
  }
  return {area, area > 0.0 ? Eigen::Vector2d(sum / area) : sum};
}

/// Pixels where two renders of the same size differ in any channel. With one draw list
/// that differs by a single mesh, on a deterministic rasteriser, these are exactly the
/// pixels where that mesh is visible (the depth test leaves every other pixel identical).
inline long differing_pixels(const Image& a, const Image& b) {
  long n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      n += !std::equal(a.pixel(x, y), a.pixel(x, y) + 3, b.pixel(x, y));
  return n;
}

/// Largest channel difference between a pixel and an RGB colour in [0, 1], in 1/255.
inline double channel_error(const Image& img, int x, int y, const Eigen::Vector3d& rgb) {
  const std::uint8_t* p = img.pixel(x, y);
  double e = 0.0;
  for (int k = 0; k < 3; ++k) e = std::max(e, std::abs(p[k] - 255.0 * rgb[k]));
  return e;
}

}  // namespace jawsim::render::testing
