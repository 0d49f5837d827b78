// The offscreen renderer against truths computed without GL: silhouettes of a cube and
// a sphere against their analytic projections, background, depth order, orientation of
// the written PNG, blending and wireframes. llvmpipe output varies with CPU and LLVM, so
// every comparison has a tolerance; there are no golden images.

#include "jawsim/render/osmesa_renderer.hpp"
#include "jawsim/render/png_io.hpp"
#include "test_render_support.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace jawsim::render {
namespace {

using testing::axis_camera;
using testing::Shape;

constexpr int kW = 320;
constexpr int kH = 240;
constexpr double kFov = 40.0 * M_PI / 180.0;
// Colours that 8 bits store exactly (k / 255), so a pixel's coverage can be read off.
const Eigen::Vector3d kBg = Eigen::Vector3d(26, 51, 77) / 255.0;
const Eigen::Vector3d kRed = Eigen::Vector3d(230, 26, 26) / 255.0;
const Eigen::Vector3d kGreen = Eigen::Vector3d(26, 204, 51) / 255.0;

RenderSettings test_settings() {
  RenderSettings s;
  s.background = kBg.cast<float>();
  return s;
}

DrawMesh flat(const Shape& s, const Eigen::Vector3d& rgb, const Iso3& X_WM = Iso3::Identity()) {
  DrawMesh m = mesh_view(s.vertices, s.triangles);
  m.colour << rgb.cast<float>(), 1.0f;
  m.shaded = false;
  m.X_WM = X_WM;
  return m;
}

// A cube turned off every axis and moved off-centre: its silhouette is the convex hull
// of its 8 projected corners (shoelace area and centroid).
TEST(Render, CubeSilhouetteMatchesTheProjectedHull) {
  const double d = 5.0;
  Iso3 X_WM = Iso3::Identity();
  X_WM.linear() = Eigen::AngleAxisd(0.7, Vec3(1, 2, 0.5).normalized()).toRotationMatrix();
  X_WM.translation() = Vec3(0.4, -0.3, 0.2);
  const Shape cube = testing::cube(1.0);
  std::vector<Eigen::Vector2d> corners;
  for (const Vec3& p_M : cube.vertices)
    corners.push_back(testing::pinhole(X_WM * p_M, d, kFov, kW, kH));
  const auto [area, centroid] = testing::polygon_area_centroid(testing::convex_hull(corners));

  OsmesaRenderer r(test_settings());
  const Image img = r.render({flat(cube, kRed, X_WM)}, axis_camera(d, kFov), kW, kH);
  const auto [got_area, got_centroid] = testing::silhouette(img, kBg, kRed);
  std::printf("cube: area %.1f / %.1f px^2, centroid off by %.3f px\n", got_area, area,
              (got_centroid - centroid).norm());
  EXPECT_NEAR(got_area / area, 1.0, 0.01) << "analytic " << area << " px^2";
  EXPECT_NEAR((got_centroid - centroid).norm(), 0.0, 0.3) << got_centroid.transpose();
}

// Off-axis sphere of radius r at distance L from the eye, at angle beta from the axis:
// its silhouette is the conic cut by the image plane from the tangent cone of half-angle
// alpha = asin(r / L). Along the plane through the axis and the centre, the edges are at
// f tan(beta -+ alpha) from the principal point: centre f (tan(b+a) + tan(b-a)) / 2,
// semi-major f (tan(b+a) - tan(b-a)) / 2; semi-minor f sin(a) / sqrt(cos^2 b - sin^2 a).
TEST(Render, SphereSilhouetteMatchesTheProjectedEllipse) {
  const double d = 6.0, r = 1.0;
  const Vec3 c_W(1.3, 0.9, -1.0);
  const Vec3 c_C = c_W - Vec3(0, 0, d);  // camera frame of axis_camera
  const double L = c_C.norm();
  const double alpha = std::asin(r / L);
  const double beta = std::acos(-c_C.z() / L);
  const double f = 0.5 * kH / std::tan(0.5 * kFov);
  const double semi_major = 0.5 * f * (std::tan(beta + alpha) - std::tan(beta - alpha));
  const double semi_minor =
      f * std::sin(alpha) / std::sqrt(std::pow(std::cos(beta), 2) - std::pow(std::sin(alpha), 2));
  const double offset = 0.5 * f * (std::tan(beta + alpha) + std::tan(beta - alpha));
  const Eigen::Vector2d dir_uv = Eigen::Vector2d(c_C.x(), -c_C.y()).normalized();
  const Eigen::Vector2d centre = Eigen::Vector2d(0.5 * kW, 0.5 * kH) + offset * dir_uv;
  const double area = M_PI * semi_major * semi_minor;

  Iso3 X_WM = Iso3::Identity();
  X_WM.translation() = c_W;
  OsmesaRenderer rr(test_settings());
  const Image img =
      rr.render({flat(testing::icosphere(4, r), kGreen, X_WM)}, axis_camera(d, kFov), kW, kH);
  const auto [got_area, got_centroid] = testing::silhouette(img, kBg, kGreen);
  std::printf("sphere: area %.1f / %.1f px^2, centroid off by %.3f px\n", got_area, area,
              (got_centroid - centre).norm());
  // The icosphere is inscribed in the sphere: about 0.2 % less area.
  EXPECT_NEAR(got_area / area, 1.0, 0.012) << "analytic " << area << " px^2";
  EXPECT_NEAR((got_centroid - centre).norm(), 0.0, 0.4) << got_centroid.transpose();
}

// Far from the projected hull, every pixel is exactly the background colour.
TEST(Render, BackgroundWhereNothingIsDrawn) {
  const double d = 5.0;
  const Shape cube = testing::cube(1.0);
  OsmesaRenderer r(test_settings());
  const Image img = r.render({flat(cube, kRed)}, axis_camera(d, kFov), kW, kH);
  // The cube's corners project within f * (0.5 * sqrt(3)) / (d - 0.87) px of the centre.
  const double f = 0.5 * kH / std::tan(0.5 * kFov);
  const double reach = f * 0.5 * std::sqrt(3.0) / (d - 0.5 * std::sqrt(3.0)) + 2.0;
  int checked = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      if (std::hypot(x + 0.5 - 0.5 * kW, y + 0.5 - 0.5 * kH) < reach) continue;
      ASSERT_LE(testing::channel_error(img, x, y, kBg), 1.0) << x << ", " << y;
      ++checked;
    }
  }
  EXPECT_GT(checked, kW * kH / 2);
  EXPECT_LE(testing::channel_error(img, kW / 2, kH / 2, kRed), 1.0);
}

// A near square covers a far one whatever the draw order.
TEST(Render, NearObjectCoversFarOneInEitherDrawOrder) {
  const Shape near_quad = testing::quad(1.0, 0.0, 0.0, 0.5);
  const Shape far_quad = testing::quad(2.0, 0.5, 0.0, -0.5);
  OsmesaRenderer r(test_settings());
  for (bool near_first : {true, false}) {
    std::vector<DrawMesh> list = {flat(near_quad, kRed), flat(far_quad, kGreen)};
    if (!near_first) std::swap(list[0], list[1]);
    const Image img = r.render(list, axis_camera(5.0, kFov), kW, kH);
    EXPECT_LE(testing::channel_error(img, kW / 2, kH / 2, kRed), 1.0) << near_first;
    // Right of the near square, only the far one: world x = 1.2 at z = -0.5.
    const Eigen::Vector2d uv = testing::pinhole(Vec3(1.2, 0.0, -0.5), 5.0, kFov, kW, kH);
    EXPECT_LE(testing::channel_error(img, int(uv.x()), int(uv.y()), kGreen), 1.0) << near_first;
  }
}

// A sphere up and to the right in the world (camera up +Y, right +X) lands in the top
// right quadrant of the PNG file, read back with libpng: neither flipped nor mirrored.
TEST(Render, WrittenPngIsTheRightWayUp) {
  Iso3 X_WM = Iso3::Identity();
  X_WM.translation() = Vec3(1.0, 0.9, 0.0);
  OsmesaRenderer r(test_settings());
  const Shape sphere = testing::icosphere(3, 0.4);
  const Image img = r.render({flat(sphere, kRed, X_WM)}, axis_camera(5.0, kFov), kW, kH);
  const std::filesystem::path png =
      std::filesystem::temp_directory_path() / ("jawsim_up_" + std::to_string(::getpid()) + ".png");
  write_png(img, png);
  const Image back = read_png(png);
  std::filesystem::remove(png);
  ASSERT_EQ(back.width, kW);
  ASSERT_EQ(back.height, kH);
  const auto [area, centroid] = testing::silhouette(back, kBg, kRed);
  ASSERT_GT(area, 100.0);
  EXPECT_LT(centroid.y(), 0.5 * kH - 20.0);  // top half (rows count down from the top)
  EXPECT_GT(centroid.x(), 0.5 * kW + 20.0);  // right half
  const Eigen::Vector2d expect = testing::pinhole(X_WM.translation(), 5.0, kFov, kW, kH);
  EXPECT_NEAR((centroid - expect).norm(), 0.0, 1.0) << centroid.transpose();
}

// Translucent red (alpha 0.5) in front of opaque green blends to their mean, and over
// the background to the mean of red and background, even when listed first.
TEST(Render, TranslucentShowsWhatIsBehind) {
  const Shape front_quad = testing::quad(1.0, 0.0, 0.0, 0.5);
  const Shape back_quad = testing::quad(1.0, 0.5, 0.0, -0.5);
  DrawMesh front = flat(front_quad, kRed);  // a view: the Shape must outlive it
  front.style = MeshStyle::kTranslucent;
  front.colour.w() = 0.5f;
  const DrawMesh back = flat(back_quad, kGreen);
  OsmesaRenderer r(test_settings());
  const Image img = r.render({front, back}, axis_camera(5.0, kFov), kW, kH);
  const Eigen::Vector2d over_green = testing::pinhole(Vec3(0.3, 0.0, 0.5), 5.0, kFov, kW, kH);
  const Eigen::Vector2d over_bg = testing::pinhole(Vec3(-0.3, 0.0, 0.5), 5.0, kFov, kW, kH);
  EXPECT_LE(
      testing::channel_error(img, int(over_green.x()), int(over_green.y()), 0.5 * (kRed + kGreen)),
      2.0);
  EXPECT_LE(testing::channel_error(img, int(over_bg.x()), int(over_bg.y()), 0.5 * (kRed + kBg)),
            2.0);
}

// One translucent mesh of two parallel squares, near blue and far red (vertex colours),
// alpha 0.5 over black: back to front gives 0.5 blue + 0.25 red whatever the triangle
// order in the mesh (front to back would give 0.5 red + 0.25 blue).
TEST(Render, TranslucentTrianglesAreSortedBackToFront) {
  Shape two = testing::quad(1.0, 0.0, 0.0, 0.5);
  const Shape far_quad = testing::quad(1.0, 0.0, 0.0, -0.5);
  for (const Vec3& v : far_quad.vertices) two.vertices.push_back(v);
  two.triangles.push_back({4, 5, 6});
  two.triangles.push_back({4, 6, 7});
  std::vector<Eigen::Vector3f> colours(4, Eigen::Vector3f(0, 0, 1));
  colours.resize(8, Eigen::Vector3f(1, 0, 0));
  RenderSettings black;
  black.background.setZero();
  OsmesaRenderer r(black);
  for (bool reversed : {false, true}) {
    Shape s = two;
    if (reversed) std::reverse(s.triangles.begin(), s.triangles.end());
    DrawMesh m = mesh_view(s.vertices, s.triangles);
    m.vertex_colours = colours.data();
    m.colour.w() = 0.5f;
    m.style = MeshStyle::kTranslucent;
    m.shaded = false;
    const Image img = r.render({m}, axis_camera(5.0, kFov), kW, kH);
    EXPECT_LE(testing::channel_error(img, kW / 2, kH / 2, Eigen::Vector3d(0.25, 0.0, 0.5)), 2.0)
        << reversed;
  }
}

// A wireframe sphere draws its edges and leaves most of its silhouette background.
TEST(Render, WireframeLeavesMostPixelsBackground) {
  const Shape sphere = testing::icosphere(1, 1.0);  // 80 triangles, 120 edges
  DrawMesh m = flat(sphere, kRed);
  m.style = MeshStyle::kWireframe;
  OsmesaRenderer r(test_settings());
  const Image img = r.render({m}, axis_camera(5.0, kFov), kW, kH);
  const double f = 0.5 * kH / std::tan(0.5 * kFov);
  const double radius_px = f * std::tan(std::asin(1.0 / 5.0));
  int inside = 0, drawn = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      if (std::hypot(x + 0.5 - 0.5 * kW, y + 0.5 - 0.5 * kH) > radius_px - 1.0) continue;
      ++inside;
      drawn += testing::channel_error(img, x, y, kBg) > 8.0 ? 1 : 0;
    }
  }
  EXPECT_GT(drawn, inside / 20);  // the edges are there ...
  EXPECT_LT(drawn, inside / 2);   // ... but most of the disc is background
}

// Lambert shading: the side of a sphere facing the key light (upper left, in front) is
// brighter than the opposite side.
TEST(Render, ShadingIsBrighterTowardTheKeyLight) {
  OsmesaRenderer r(test_settings());
  const Shape sphere = testing::icosphere(3, 1.0);
  DrawMesh m = flat(sphere, Eigen::Vector3d(0.8, 0.8, 0.8));
  m.shaded = true;
  const Image img = r.render({m}, axis_camera(5.0, kFov), kW, kH);
  auto grey = [&](double u, double v) {
    const std::uint8_t* p = img.pixel(int(0.5 * kW + u), int(0.5 * kH + v));
    return (p[0] + p[1] + p[2]) / 3.0;
  };
  EXPECT_GT(grey(-25, -25), grey(25, 25) + 40.0);
}

// Supersampling (the fallback when MSAA is refused) gives the same silhouette.
TEST(Render, SupersamplingFallbackGivesTheSameSilhouette) {
  RenderSettings s = test_settings();
  s.msaa_samples = 0;
  s.supersample = 2;
  OsmesaRenderer r(s);
  EXPECT_EQ(r.info().msaa_samples, 0);
  EXPECT_EQ(r.info().supersample, 2);
  const Shape cube = testing::cube(1.0);
  Iso3 X_WM = Iso3::Identity();
  X_WM.linear() = Eigen::AngleAxisd(0.5, Vec3(0.3, 1, 0.2).normalized()).toRotationMatrix();
  std::vector<Eigen::Vector2d> corners;
  for (const Vec3& p_M : cube.vertices)
    corners.push_back(testing::pinhole(X_WM * p_M, 5.0, kFov, kW, kH));
  const auto [area, centroid] = testing::polygon_area_centroid(testing::convex_hull(corners));
  const Image img = r.render({flat(cube, kRed, X_WM)}, axis_camera(5.0, kFov), kW, kH);
  const auto [got_area, got_centroid] = testing::silhouette(img, kBg, kRed);
  std::printf("supersampled cube: area %.1f / %.1f px^2, centroid off by %.3f px\n", got_area, area,
              (got_centroid - centroid).norm());
  EXPECT_NEAR(got_area / area, 1.0, 0.01);
  EXPECT_NEAR((got_centroid - centroid).norm(), 0.0, 0.3);
}

TEST(Render, ReportsItsContextAndResizes) {
  OsmesaRenderer r(test_settings());
  const RendererInfo& info = r.info();
  std::printf("backend %s, GL %s, %s, core %d, msaa %d, supersample %d\n", info.backend.c_str(),
              info.gl_version.c_str(), info.gl_renderer.c_str(), info.core_profile ? 1 : 0,
              info.msaa_samples, info.supersample);
  EXPECT_FALSE(info.gl_version.empty());
  EXPECT_TRUE(info.msaa_samples > 0 || info.supersample > 1);
  const Shape cube = testing::cube(1.0);
  const Image a = r.render({flat(cube, kRed)}, axis_camera(5.0, kFov), 64, 48);
  const Image b = r.render({flat(cube, kRed)}, axis_camera(5.0, kFov), 33, 17);
  EXPECT_EQ(a.width, 64);
  EXPECT_EQ(a.height, 48);
  EXPECT_EQ(b.width, 33);
  EXPECT_EQ(b.height, 17);
  EXPECT_THROW(r.render({}, axis_camera(5.0, kFov), 0, 10), std::invalid_argument);
}

}  // namespace
}  // namespace jawsim::render
