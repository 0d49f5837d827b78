// The face renderer on the bundled assets: not blank, the face fills a stated share of
// the front view, teeth hidden with the mouth closed and visible when it opens or the
// skin is translucent, and the time per frame at the default size. With
// JAWSIM_RENDER_SAMPLES=DIR set, also writes sample pictures into DIR.

#include "jawsim/face/face_mesh.hpp"
#include "jawsim/face/face_skin.hpp"
#include "jawsim/mesh/triangle_mesh.hpp"
#include "jawsim/render/face_renderer.hpp"
#include "jawsim/render/png_io.hpp"
#include "jawsim/render/video.hpp"

#include "test_render_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace jawsim::render {
namespace {

namespace fs = std::filesystem;

const fs::path kMeshes = fs::path(JAWSIM_SOURCE_ASSETS) / "meshes";

FaceBones bones() {
  FaceBones b;
  b.skull = load_mesh_objects(kMeshes / "skull.obj", "test", "skull");
  b.mandible = load_mesh_objects(kMeshes / "mandible.obj", "test", "mandible");
  b.upper_teeth = load_mesh_objects(kMeshes / "upper_teeth.obj", "test", "upper_teeth");
  b.lower_teeth = load_mesh_objects(kMeshes / "lower_teeth.obj", "test", "lower_teeth");
  return b;
}

// The default face (3095 nodes) as a two-layer skin: its rest shape, triangles, inner
// layer and mandible weights.
const FaceSkin& face_skin() {
  static const FaceSkin skin = [] {
    FaceMeshSource src;
    src.mesh_file = kMeshes / "face.obj";
    return build_face_skin(load_face_mesh(src, "test", "face"), FaceSkinParams{});
  }();
  return skin;
}

// A fake open jaw: the mandible turned by angle about the hinge (X axis through the
// origin; positive opens), and each skin node turned by its mandible weight w times it.
struct Pose {
  Eigen::VectorXd x_W;
  Iso3 X_WM = Iso3::Identity();
};
Pose open_jaw(double angle_rad) {
  const FaceSkin& skin = face_skin();
  Pose pose;
  pose.X_WM.linear() = Eigen::AngleAxisd(angle_rad, Vec3::UnitX()).toRotationMatrix();
  pose.x_W = skin.initial.x_W;
  for (int i = 0; i < skin.initial.node_count(); ++i) {
    const double w = skin.mandible_weight[i];
    pose.x_W.segment<3>(3 * i) =
        Eigen::AngleAxisd(w * angle_rad, Vec3::UnitX()) * skin.initial.x(i);
  }
  return pose;
}

FaceRenderer make_renderer(const FaceRenderOptions& opt = {}) {
  return FaceRenderer(bones(), skin_geometry(face_skin()), opt);
}

bool is_background(const Image& img, int x, int y, const Eigen::Vector3f& bg) {
  const std::uint8_t* p = img.pixel(x, y);
  for (int k = 0; k < 3; ++k)
    if (std::abs(p[k] - 255.0f * bg[k]) > 2.0f) return false;
  return true;
}

double drawn_share(const Image& img, const Eigen::Vector3f& bg) {
  long drawn = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) drawn += is_background(img, x, y, bg) ? 0 : 1;
  return double(drawn) / (double(img.width) * img.height);
}

// Pixels whose colour differs by more than 24/255 in some channel.
long changed_pixels(const Image& a, const Image& b) {
  long n = 0;
  for (std::size_t i = 0; i < a.rgb.size(); i += 3) {
    int d = 0;
    for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(a.rgb[i + k]) - int(b.rgb[i + k])));
    n += d > 24 ? 1 : 0;
  }
  return n;
}

// Front view, skin only: the face fills 25-60 % of the 480 x 360 frame (measured 31 %
// on llvmpipe); with the bones the head fills more, and the picture is not flat.
TEST(FaceRender, FrontViewIsNotBlankAndTheFaceFillsAStatedShare) {
  FaceRenderOptions opt;
  opt.show_skull = opt.show_mandible = opt.show_teeth = false;
  FaceRenderer skin_only = make_renderer(opt);
  const Pose rest = open_jaw(0.0);
  const Image img = skin_only.render(rest.x_W, rest.X_WM);
  ASSERT_EQ(img.width, 480);
  ASSERT_EQ(img.height, 360);
  const double share = drawn_share(img, opt.settings.background);
  std::printf("front view: skin covers %.1f %% of the frame\n", 100.0 * share);
  EXPECT_GT(share, 0.25);
  EXPECT_LT(share, 0.60);
  double sum = 0.0, sum2 = 0.0;  // luminance spread: shading, not one flat colour
  for (std::uint8_t v : img.rgb) sum += v, sum2 += double(v) * v;
  const double n = double(img.rgb.size());
  EXPECT_GT(std::sqrt(sum2 / n - (sum / n) * (sum / n)), 20.0);
  // The lips are coloured: some skin nodes are lips, most are not.
  long lips = 0;
  for (float w : skin_only.lip_weight()) lips += w > 0.5f ? 1 : 0;
  std::printf("lip nodes: %ld of %zu\n", lips, skin_only.lip_weight().size());
  EXPECT_GT(lips, 30);
  EXPECT_LT(lips, 400);
}

// Closed mouth, opaque skin: the teeth are hidden (showing them changes almost nothing:
// only the 0.2 mm slit between the lips, about 80 pixels). Open by 25 deg: they show
// through the mouth. Translucent skin: they show even closed.
TEST(FaceRender, TeethShowWhenTheMouthOpensOrTheSkinIsTranslucent) {
  FaceRenderOptions with, without;
  without.show_teeth = false;
  FaceRenderer a = make_renderer(with), b = make_renderer(without);
  const Pose closed = open_jaw(0.0), open = open_jaw(25.0 * M_PI / 180.0);
  const long hidden =
      changed_pixels(a.render(closed.x_W, closed.X_WM), b.render(closed.x_W, closed.X_WM));
  const long shown = changed_pixels(a.render(open.x_W, open.X_WM), b.render(open.x_W, open.X_WM));
  a.set_skin_style(MeshStyle::kTranslucent);
  b.set_skin_style(MeshStyle::kTranslucent);
  const long through =
      changed_pixels(a.render(closed.x_W, closed.X_WM), b.render(closed.x_W, closed.X_WM));
  std::printf("teeth pixels: closed %ld, open %ld, translucent %ld\n", hidden, shown, through);
  EXPECT_LT(hidden, 250);
  EXPECT_GT(shown, 800);
  EXPECT_GT(through, 1500);
}

// Time per frame at the default size with everything drawn (skin normals recomputed,
// buffers re-uploaded), averaged over frames after the first.
TEST(FaceRender, TimePerFrame) {
  FaceRenderOptions opt;
  if (const char* aa = std::getenv("JAWSIM_RENDER_AA")) {  // "MSAA,SS" to compare, e.g. 0,2
    std::sscanf(aa, "%d,%d", &opt.settings.msaa_samples, &opt.settings.supersample);
  }
  FaceRenderer r = make_renderer(opt);
  const Pose pose = open_jaw(0.1);
  r.render(pose.x_W, pose.X_WM);  // warm-up: first upload, shader variants
  const int frames = 8;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < frames; ++k) r.render(pose.x_W, pose.X_WM);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
      frames;
  const char* threads = std::getenv("LP_NUM_THREADS");
  std::printf("render %dx%d: %.1f ms per frame (%s, msaa %d, supersample %d, LP_NUM_THREADS=%s)\n",
              r.options().width, r.options().height, ms, r.info().gl_renderer.c_str(),
              r.info().msaa_samples, r.info().supersample, threads ? threads : "unset");
  RecordProperty("ms_per_frame", std::to_string(ms));
  EXPECT_LT(ms, 2000.0);  // a sanity bound, not a benchmark
}

TEST(FaceRender, RejectsAStateOfTheWrongSize) {
  FaceRenderer r = make_renderer();
  EXPECT_THROW(r.render(Eigen::VectorXd::Zero(9), Iso3::Identity()), std::invalid_argument);
}

// A bundled closed head (head.obj, head_coarse.obj) as a two-layer skin at rest.
FaceSkin load_head_skin(const char* file) {
  FaceMeshSource src;
  src.mesh_file = kMeshes / file;
  return build_face_skin(load_face_mesh(src, "test", "head"), FaceSkinParams{});
}

const FaceSkin& head_skin() {
  static const FaceSkin skin = load_head_skin("head.obj");
  return skin;
}

// Pixels where a render with skull and mandible differs from one without them: a bone
// pixel is visible exactly where it is drawn in front of everything else, and the
// depth test makes the two renders identical everywhere else (same draw list otherwise,
// deterministic rasteriser). Both draw the teeth, which stand in front of the bone
// behind the lips.
long visible_bone_pixels(const FaceSkin& skin, FaceView view) {
  FaceRenderOptions with;
  with.width = 240;
  with.height = 180;
  with.view = view;
  FaceRenderOptions without = with;
  without.show_skull = without.show_mandible = false;
  FaceRenderer a(bones(), skin_geometry(skin), with);
  FaceRenderer b(bones(), skin_geometry(skin), without);
  return testing::differing_pixels(a.render(skin.initial.x_W, Iso3::Identity()),
                                   b.render(skin.initial.x_W, Iso3::Identity()));
}

// Issue 15: with the mouth closed no skull or mandible pixel is visible on the closed
// head, from the front or three-quarter view.
TEST(FaceRender, OnTheClosedHeadNoBonePixelShowsFromTheFrontOrThreeQuarter) {
  EXPECT_EQ(visible_bone_pixels(head_skin(), FaceView::kFront), 0);
  EXPECT_EQ(visible_bone_pixels(head_skin(), FaceView::kThreeQuarter), 0);
}

// The bare jawsim's head: chew.json runs on head_coarse.glb, and its figure shows the
// front and three-quarter views; its coarser cells must not let bone through either.
TEST(FaceRender, OnTheCoarseClosedHeadNoBonePixelShowsFromTheFrontOrThreeQuarter) {
  const FaceSkin coarse = load_head_skin("head_coarse.obj");
  EXPECT_EQ(visible_bone_pixels(coarse, FaceView::kFront), 0);
  EXPECT_EQ(visible_bone_pixels(coarse, FaceView::kThreeQuarter), 0);
}

// The same check can fail: the open face sheet (face.obj) ends at the hairline and the
// ears, so the skull cap shows above and behind it in the three-quarter view.
TEST(FaceRender, OnTheOpenFaceSheetTheSkullShowsInTheThreeQuarterView) {
  EXPECT_GT(visible_bone_pixels(face_skin(), FaceView::kThreeQuarter), 500);
}

// Issue 15, eyes: eyes.obj (skull-fixed eyeballs) on the closed head at rest, front
// view. Eye pixels are where a render with the eyes differs from one without (the depth
// test leaves every other pixel identical). Each eye shows through its lids, not
// covered by skin: on each half of the picture (the subject's right eye on the left) a
// few dozen eye pixels, among them dark iris and pupil pixels and light, unsaturated
// sclera pixels, and pink caruncle pixels in each fissure's medial corner (eyes.obj
// before session 16 had no caruncle: none); and all of them lie within the upper half
// of the head's height. With every eye colour set to black the only light left on an
// eye is its specular highlight: each eye still has bright pixels, its catch light.
struct EyePixels {
  long left = 0, right = 0;                ///< eye pixels in each half of the picture
  long dark = 0, sclera = 0;               ///< max channel < 90; light grey
  long pink_left = 0, pink_right = 0;      ///< red above green and blue by 40, per half
  long bright_left = 0, bright_right = 0;  ///< max channel > 150, per half
  int y_min = 1 << 30, y_max = -1;         ///< rows holding eye pixels
};

EyePixels eye_pixels(const FaceColours& colours) {
  FaceBones with_eyes = bones();
  with_eyes.eyes = load_mesh_objects(kMeshes / "eyes.obj", "test", "eyes");
  FaceRenderOptions with;
  with.colours = colours;
  FaceRenderOptions without = with;
  without.show_eyes = false;
  FaceRenderer a(with_eyes, skin_geometry(head_skin()), with);
  FaceRenderer b(with_eyes, skin_geometry(head_skin()), without);
  const Image ia = a.render(head_skin().initial.x_W, Iso3::Identity());
  const Image ib = b.render(head_skin().initial.x_W, Iso3::Identity());
  EyePixels e;
  for (int y = 0; y < ia.height; ++y) {
    for (int x = 0; x < ia.width; ++x) {
      const std::uint8_t* p = ia.pixel(x, y);
      if (std::equal(p, p + 3, ib.pixel(x, y))) continue;
      (x < ia.width / 2 ? e.left : e.right) += 1;
      const int hi = std::max({p[0], p[1], p[2]}), lo = std::min({p[0], p[1], p[2]});
      e.dark += hi < 90 ? 1 : 0;
      e.sclera += lo > 150 && hi - lo < 45 ? 1 : 0;
      if (p[0] > 100 && p[0] > p[1] + 40 && p[0] > p[2] + 40)
        (x < ia.width / 2 ? e.pink_left : e.pink_right) += 1;
      (x < ia.width / 2 ? e.bright_left : e.bright_right) += hi > 150 ? 1 : 0;
      e.y_min = std::min(e.y_min, y);
      e.y_max = std::max(e.y_max, y);
    }
  }
  return e;
}

TEST(FaceRender, OnTheHeadTheEyesShowThroughTheLidsAndCatchTheLight) {
  const EyePixels e = eye_pixels(FaceColours{});
  std::printf(
      "eye pixels (front, 480 x 360): left %ld, right %ld; dark %ld, sclera %ld, pink %ld and "
      "%ld, rows %d-%d\n",
      e.left, e.right, e.dark, e.sclera, e.pink_left, e.pink_right, e.y_min, e.y_max);
  EXPECT_GT(e.left, 40);
  EXPECT_GT(e.right, 40);
  EXPECT_GT(e.dark, 20);
  EXPECT_GT(e.sclera, 10);
  EXPECT_GE(e.pink_left, 3);
  EXPECT_GE(e.pink_right, 3);
  EXPECT_GE(e.y_min, 0);
  EXPECT_LT(e.y_max, 180);  // the eyes sit in the upper half of the head's picture
  FaceColours black;
  black.sclera = black.iris = black.pupil = black.caruncle = Eigen::Vector3f::Zero();
  const EyePixels glint = eye_pixels(black);
  std::printf("black eyes: %ld and %ld pixels brighter than 150 (the highlights)\n",
              glint.bright_left, glint.bright_right);
  EXPECT_GE(glint.bright_left, 2);
  EXPECT_GE(glint.bright_right, 2);
}

// How far a curve y(x) (one value per column) strays from the least-squares
// polynomial of degree 6 in x, px.
double off_smooth_fit(const std::vector<double>& y) {
  const int n = static_cast<int>(y.size());
  Eigen::MatrixXd A(n, 7);
  Eigen::VectorXd b(n);
  for (int k = 0; k < n; ++k) {
    const double u = 2.0 * k / (n - 1) - 1.0;
    for (int j = 0; j < 7; ++j) A(k, j) = std::pow(u, j);
    b[k] = y[k];
  }
  return (b - A * A.colPivHouseholderQr().solve(b)).cwiseAbs().maxCoeff();
}

// The vermilion border is a smooth curve, not a staircase along the triangles' edges.
// Lip pixels are where a render with the lip colour differs from one without (by more
// than 24/255 in a channel); per column the upper border is the topmost lip pixel and
// the lower border the lowest. Over the middle 80 % of the mouth each border of the lip
// ellipse is close to a polynomial of degree 6 in x: it may stray from the
// least-squares one by at most 1 px (pixel rounding and the ellipse's steepening ends).
// The lip colour blended per vertex (before) made a staircase along the rows of the
// head's 3 mm triangles, 3.0 (upper) and 2.5 px (lower) off the fit; now 0.8 and 0.7.
TEST(FaceRender, OnTheHeadTheLipsBorderIsSmooth) {
  FaceRenderOptions with;
  with.width = 1200;
  with.height = 900;
  FaceRenderOptions without = with;
  without.colour_lips = false;
  FaceRenderer a(bones(), skin_geometry(head_skin()), with);
  FaceRenderer b(bones(), skin_geometry(head_skin()), without);
  const Image ia = a.render(head_skin().initial.x_W, Iso3::Identity());
  const Image ib = b.render(head_skin().initial.x_W, Iso3::Identity());
  auto is_lip = [&](int x, int y) {
    const std::uint8_t *p = ia.pixel(x, y), *q = ib.pixel(x, y);
    int d = 0;
    for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(p[k]) - int(q[k])));
    return d > 24;
  };
  std::vector<int> top(static_cast<std::size_t>(ia.width), -1), bottom = top;
  int x_min = ia.width, x_max = -1;
  for (int x = 0; x < ia.width; ++x) {
    for (int y = 0; y < ia.height; ++y) {
      if (!is_lip(x, y)) continue;
      if (top[x] < 0) top[x] = y;
      bottom[x] = y;
    }
    if (top[x] >= 0) x_min = std::min(x_min, x), x_max = std::max(x_max, x);
  }
  ASSERT_GT(x_max - x_min, 60) << "the lips span " << x_max - x_min << " px";
  const int inset = (x_max - x_min) / 10;
  std::vector<double> upper, lower;
  for (int x = x_min + inset; x <= x_max - inset; ++x) {
    ASSERT_GE(top[x], 0) << "column " << x << " has no lip pixel";
    upper.push_back(top[x]);
    lower.push_back(bottom[x]);
  }
  const double off_upper = off_smooth_fit(upper), off_lower = off_smooth_fit(lower);
  std::printf(
      "lips %d px wide; the borders stray up to %.2f (upper) and %.2f px (lower) from "
      "a smooth fit\n",
      x_max - x_min, off_upper, off_lower);
  EXPECT_LE(off_upper, 1.0);
  EXPECT_LE(off_lower, 1.0);
}

// Sample pictures for people (not checked): JAWSIM_RENDER_SAMPLES=DIR ctest -R Samples.
TEST(FaceRender, WritesSamplesWhenAsked) {
  const char* dir = std::getenv("JAWSIM_RENDER_SAMPLES");
  if (dir == nullptr) GTEST_SKIP() << "set JAWSIM_RENDER_SAMPLES=DIR to write samples";
  fs::create_directories(dir);
  const fs::path out(dir);
  FaceRenderOptions opt;
  opt.show_inner_layer = true;
  FaceRenderer r = make_renderer(opt);
  const Pose closed = open_jaw(0.0), open = open_jaw(25.0 * M_PI / 180.0);
  const Image front = r.render(closed.x_W, closed.X_WM);
  write_png(front, out / "front.png");
  const Image front_open = r.render(open.x_W, open.X_WM);
  write_png(front_open, out / "open_jaw_front.png");
  write_png(side_by_side(front, front_open), out / "initial_final.png");
  r.set_view(FaceView::kThreeQuarter);
  r.write_frame(closed.x_W, closed.X_WM, out / "three_quarter.png");
  r.write_frame(open.x_W, open.X_WM, out / "open_jaw_three_quarter.png");
  r.set_skin_style(MeshStyle::kTranslucent);
  r.write_frame(closed.x_W, closed.X_WM, out / "translucent_three_quarter.png");
  r.set_view(FaceView::kFront);
  r.write_frame(closed.x_W, closed.X_WM, out / "translucent_front.png");
  r.set_skin_style(MeshStyle::kWireframe);
  r.write_frame(open.x_W, open.X_WM, out / "wireframe_open_front.png");
  // A short opening and closing as the runner would write it, and its video.
  r.set_skin_style(MeshStyle::kOpaque);
  fs::create_directories(out / "frames");
  const int n = 24;
  for (int k = 0; k < n; ++k) {
    const Pose p = open_jaw(25.0 * M_PI / 180.0 * std::sin(M_PI * k / (n - 1)));
    r.write_frame(p.x_W, p.X_WM, out / "frames" / frame_name(k));
  }
  std::string why;
  if (!encode_video(out / "frames", 12.0, out / "animation.mp4", &why))
    std::printf("%s\n", why.c_str());
}

}  // namespace
}  // namespace jawsim::render
