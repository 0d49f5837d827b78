// The jaw rig's scene keys, motions and outputs: exact validation messages for every
// "jaw" key, the motion generators against their definitions, mass properties
// against closed forms, and the bundled rig scenes end to end (jaw.csv, summary.json).

#include "jaw_test_support.hpp"

#include "jawsim/base/errors.hpp"
#include "jawsim/base/install_paths.hpp"
#include "jawsim/rig/jaw_motion.hpp"
#include "jawsim/rig/mass_properties.hpp"
#include "jawsim/run/runner.hpp"
#include "jawsim/run/simulation.hpp"
#include "jawsim/scene/scene.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace jawsim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace jawsim::testing;

const std::string kMeshDir = std::string(JAWSIM_SOURCE_ASSETS) + "/meshes/";
const std::string kSceneDir = std::string(JAWSIM_SOURCE_ASSETS) + "/scenes/";

bool bundled_meshes_exist() {
  return fs::exists(kMeshDir + "lower_teeth.obj");
}

/// Small box meshes on disk (fast to load, unlike the bundled ones): one box each for
/// skull and mandible, one box tooth per arch, 1 mm apart at rest.
const fs::path& box_mesh_dir() {
  static const fs::path dir = [] {
    const fs::path d =
        fs::temp_directory_path() / ("jawsim_jaw_boxes_" + std::to_string(::getpid()));
    fs::create_directories(d);
    const JawRigSpec spec = box_rig(1e-3);
    const JawGeometry& g = *spec.geometry;
    write_obj(d / "skull.obj", {box_mesh("skull", Vec3(0.0, 0.05, 0.0), Vec3::Constant(0.05))});
    write_obj(d / "mandible.obj", g.mandible);
    write_obj(d / "upper_teeth.obj", g.upper_teeth);
    write_obj(d / "lower_teeth.obj", g.lower_teeth);
    return d;
  }();
  return dir;
}

// Removes the box meshes when the test binary ends.
struct BoxMeshCleanup {
  ~BoxMeshCleanup() {
    std::error_code ec;
    fs::remove_all(fs::temp_directory_path() / ("jawsim_jaw_boxes_" + std::to_string(::getpid())),
                   ec);
  }
} box_mesh_cleanup;

json rig_scene() {
  const fs::path& d = box_mesh_dir();
  return {{"duration_s", 0.1},
          {"fps", 30},
          {"jaw",
           {{"meshes",
             {{"skull", (d / "skull.obj").string()},
              {"mandible", (d / "mandible.obj").string()},
              {"upper_teeth", (d / "upper_teeth.obj").string()},
              {"lower_teeth", (d / "lower_teeth.obj").string()}}}}}};
}

std::string error_of(const json& scene) {
  try {
    parse_scene(scene.dump(), "s.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

/// A folder of its own for one test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("jawsim_jaw_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// ---------------------------------------------------------------------------
// Mass properties against the closed forms of a box.

TEST(MassProperties, BoxMatchesTheClosedForm) {
  const Vec3 c(0.01, -0.02, 0.03), h(0.02, 0.01, 0.005);
  const TriangleMesh box = box_mesh("b", c, h);
  const MassProperties p = solid_mass_properties({&box}, 0.3);
  EXPECT_NEAR(p.volume_m3, 8.0 * h.prod(), 1e-18);
  EXPECT_LT((p.p_BCcm - c).norm(), 1e-15);
  // I_xx = m (b^2 + c^2) / 3 with half extents (a, b, c); no products of inertia.
  const Vec3 I(0.3 * (h.y() * h.y() + h.z() * h.z()) / 3.0,
               0.3 * (h.x() * h.x() + h.z() * h.z()) / 3.0,
               0.3 * (h.x() * h.x() + h.y() * h.y()) / 3.0);
  EXPECT_LT((p.I_Bcm - Eigen::Matrix3d(I.asDiagonal())).norm(), 1e-15);
  // Wound inside out it is the same solid.
  TriangleMesh flipped = box;
  for (auto& t : flipped.triangles) std::swap(t[1], t[2]);
  EXPECT_NEAR(solid_mass_properties({&flipped}, 0.3).volume_m3, p.volume_m3, 1e-18);
  // Two disjoint boxes: the parallel-axis theorem.
  const TriangleMesh other = box_mesh("o", c + Vec3(0.1, 0.0, 0.0), h);
  const MassProperties two = solid_mass_properties({&box, &other}, 0.6);
  EXPECT_NEAR(two.I_Bcm(1, 1), 2.0 * (I.y() + 0.3 * 0.05 * 0.05), 1e-15);
}

// ---------------------------------------------------------------------------
// Motions.

TEST(JawMotion, KeyframesAreC1AndNeverOvershootTheirKeys) {
  JawMotionSpec m = keyframe_motion({key(0.0, kOpening, 0.0), key(0.3, kOpening, 0.5),
                                     key(0.5, kOpening, 0.5), key(0.9, kOpening, 0.1)});
  const JawTrajectory tr(m);
  JointCoordinates q, dq, q2, dq2;
  const double d = 1e-7;
  for (double t = -0.1; t < 1.0; t += 0.0013) {
    tr.evaluate(t, q, dq);
    EXPECT_GE(q.rot_x_rad, -1e-15);
    EXPECT_LE(q.rot_x_rad, 0.5 + 1e-15);
    tr.evaluate(t + d, q2, dq2);
    JointCoordinates q1, dq1;
    tr.evaluate(t - d, q1, dq1);
    EXPECT_NEAR((q2.rot_x_rad - q1.rot_x_rad) / (2 * d), dq.rot_x_rad, 1e-6) << t;
    EXPECT_NEAR(dq2.rot_x_rad, dq1.rot_x_rad, 1e-5) << t;  // no jump in rate
  }
  tr.evaluate(0.3, q, dq);
  EXPECT_DOUBLE_EQ(q.rot_x_rad, 0.5);
  EXPECT_EQ(dq.rot_x_rad, 0.0);  // a flat key (plateau) has zero slope
}

TEST(JawMotion, OpenCloseOpensToTheGapeHoldsAndCloses) {
  JawMotionSpec m;
  m.kind = JawMotionSpec::Kind::kOpenClose;
  m.open_close.gape_rad = 0.6;
  const OpenCloseSpec& s = m.open_close;
  const JawTrajectory tr(m);
  EXPECT_EQ(tr.target(0.0).rot_x_rad, 0.0);
  EXPECT_DOUBLE_EQ(tr.target(s.start_s + s.open_s + 0.5 * s.hold_s).rot_x_rad, 0.6);
  EXPECT_NEAR(tr.target(s.start_s + 0.5 * s.open_s).rot_x_rad, 0.3, 1e-15);  // symmetric ramp
  EXPECT_EQ(tr.target(tr.end_s() + 0.1).rot_x_rad, 0.0);
  // Quintic smoothstep: peak rate 15/8 gape / open_s.
  EXPECT_NEAR(tr.peak_rate(kOpening), 1.875 * 0.6 / s.open_s, 1e-9);
}

TEST(JawMotion, ChewCyclesAreTeardropsShiftedToTheChewingSide) {
  JawMotionSpec m;
  m.kind = JawMotionSpec::Kind::kChew;
  ChewSpec& c = m.chew;
  c.gape_rad = 11.0 * kDeg;
  c.lateral_rad = 3.0 * kDeg;
  c.bennett_m = 1.0 * kMm;
  c.closed_rad = -1.0 * kDeg;
  const JawTrajectory tr(m);
  const double T = 1.0 / c.frequency_hz;
  const JawJointSpec joint;
  for (int k = 0; k < c.cycles; ++k) {
    const double t0 = c.start_s + k * T;
    double peak_lateral = 0.0, lateral_while_opening = 0.0;
    for (double u = 0.0; u < 1.0; u += 0.002) {
      const JointCoordinates q = tr.target(t0 + u * T);
      for (int a = 0; a < kJawAxisCount; ++a) {  // inside every limit
        if (joint.limits[a].limited()) {
          EXPECT_GE(q.get(a), joint.limits[a].lower - 1e-15) << jaw_axis_key(a);
          EXPECT_LE(q.get(a), joint.limits[a].upper + 1e-15) << jaw_axis_key(a);
        }
      }
      peak_lateral = std::max(peak_lateral, q.rot_y_rad);
      if (u < c.open_fraction) lateral_while_opening = std::max(lateral_while_opening, q.rot_y_rad);
      EXPECT_GE(q.rot_y_rad, 0.0);  // only toward the chewing side
    }
    EXPECT_NEAR(peak_lateral, c.lateral_rad, 1e-4);  // the closing swings out fully
    EXPECT_EQ(lateral_while_opening, 0.0);           // opening straight down
    // The bottom of the cycle: the gape, centred.
    const JointCoordinates bottom = tr.target(t0 + c.open_fraction * T);
    EXPECT_NEAR(bottom.rot_x_rad, c.gape_rad, 1e-12);
    EXPECT_NEAR(bottom.rot_y_rad, 0.0, 1e-12);
    // In contact at the start of the glide, still shifted; back to centre at the end.
    const JointCoordinates contact = tr.target(t0 + (1.0 - c.contact_fraction) * T + 1e-9);
    EXPECT_NEAR(contact.rot_x_rad, c.closed_rad, 1e-9);
    EXPECT_NEAR(contact.rot_y_rad, c.contact_fraction_of_lateral * c.lateral_rad, 1e-9);
    EXPECT_NEAR(tr.target(t0 + T - 1e-9).rot_y_rad, 0.0, 1e-9);
  }
}

TEST(JawMotion, CondylarGuidanceGlidesForwardAndDownOnlyBeyondTheHingePhase) {
  CondylarGuidance g;
  g.enabled = true;
  g.hinge_rad = 12.0 * kDeg;
  g.glide_m_per_rad = 0.4 * kMm / kDeg;
  g.incline_rad = 40.0 * kDeg;
  g.blend_rad = 2.0 * kDeg;
  auto at = [&](double opening_deg) {
    JointCoordinates q, dq;
    q.rot_x_rad = opening_deg * kDeg;
    dq.rot_x_rad = 1.0;
    apply_condylar_guidance(g, q, dq);
    return std::make_pair(q, dq);
  };
  EXPECT_EQ(at(9.9).first.trans_z_m, 0.0);  // pure hinge below 12 - 2 deg
  const auto [q, dq] = at(30.0);
  EXPECT_NEAR(q.trans_z_m, 0.4e-3 * 18.0 * std::cos(40.0 * kDeg), 1e-12);
  EXPECT_NEAR(q.trans_y_m, -std::tan(40.0 * kDeg) * q.trans_z_m, 1e-15);  // down the path
  // C1 through the rounded kink: the rate from the formula matches a difference
  // (its error there is d times the jump in curvature, C1 being all it promises).
  for (double deg = 9.0; deg < 15.0; deg += 0.25) {
    const double d = 1e-8;
    const double fd =
        (at(deg + d / kDeg).first.trans_z_m - at(deg - d / kDeg).first.trans_z_m) / (2 * d);
    EXPECT_NEAR(at(deg).second.trans_z_m, fd, 2e-9) << deg;
  }
}

// ---------------------------------------------------------------------------
// Validation of every jaw key.

TEST(JawSceneErrors, EachValidationNamesKeyAndProblem) {
  struct Case {
    const char* pointer;
    json value;
    std::string message;
  };
  const json oc = {{"start_s", 0.2}, {"open_s", 0.5}, {"gape_deg", 30}};
  const std::vector<Case> cases = {
      {"/jaw/mass_kg", -1, "s.json: jaw.mass_kg: must be > 0, got -1"},
      {"/jaw/colour", 1,
       "s.json: jaw.colour: unknown key (expected one of: meshes, mass_kg, incisal_point_m, joint, "
       "servo, motion, bullet)"},
      {"/jaw/incisal_point_m", json::array({0, 1}),
       "s.json: jaw.incisal_point_m: expected an array of 3 numbers"},
      {"/jaw/joint/opening_deg", json::array({1}),
       "s.json: jaw.joint.opening_deg: expected [lower, upper] (2 numbers) or \"free\""},
      {"/jaw/joint/opening_deg", json::array({-2, 200}),
       "s.json: jaw.joint.opening_deg: must lie inside (-180, 180) deg, got [-2, 200]"},
      {"/jaw/joint/lateral_deg", json::array({-95, 5}),
       "s.json: jaw.joint.lateral_deg: the middle Euler axis must stay inside (-90, 90) deg, got "
       "[-95, 5]"},
      {"/jaw/joint/protrusion_mm", json::array({0, "far"}),
       "s.json: jaw.joint.protrusion_mm[1]: expected a number, got a string"},
      {"/jaw/joint/stop_erp", 1.5, "s.json: jaw.joint.stop_erp: must be in (0, 1], got 1.5"},
      {"/jaw/joint/stop_cfm", -1, "s.json: jaw.joint.stop_cfm: must be >= 0, got -1"},
      {"/jaw/joint/hinge", 1,
       "s.json: jaw.joint.hinge: unknown key (expected one of: origin_m, opening_deg, lateral_deg, "
       "roll_deg, lateral_mm, vertical_mm, protrusion_mm, stop_erp, stop_cfm)"},
      {"/jaw/servo/max_torque_Nm", 0, "s.json: jaw.servo.max_torque_Nm: must be > 0, got 0"},
      {"/jaw/servo/max_force_N", -5, "s.json: jaw.servo.max_force_N: must be > 0, got -5"},
      {"/jaw/servo/erp", 2, "s.json: jaw.servo.erp: must be in (0, 1], got 2"},
      {"/jaw/servo/translation_speed_mm_s", 0,
       "s.json: jaw.servo.translation_speed_mm_s: must be > 0, got 0"},
      {"/jaw/bullet/dt_s", 0.05, "s.json: jaw.bullet.dt_s: must be at most 0.01 s, got 0.05"},
      {"/jaw/bullet/solver_iterations", 0,
       "s.json: jaw.bullet.solver_iterations: must be in [1, 10000], got 0"},
      {"/jaw/bullet/solver_residual", -1,
       "s.json: jaw.bullet.solver_residual: must be >= 0, got -1"},
      {"/jaw/bullet/margin_m", 0.01,
       "s.json: jaw.bullet.margin_m: must be at most 0.002 m, got 0.01"},
      {"/jaw/bullet/margin_m", 0, "s.json: jaw.bullet.margin_m: must be > 0, got 0"},
      {"/jaw/bullet/friction", -0.1, "s.json: jaw.bullet.friction: must be >= 0, got -0.1"},
      {"/jaw/motion",
       {{"keyframes", json::array()}},
       "s.json: jaw.motion.keyframes: give at least one keyframe"},
      {"/jaw/motion",
       {{"keyframes", {{{"t_s", 0.5}}, {{"t_s", 0.5}}}}},
       "s.json: jaw.motion.keyframes[1].t_s: must be later than the previous keyframe's (0.5 s), "
       "got 0.5"},
      {"/jaw/motion",
       {{"keyframes", {{{"t_s", -1}}}}},
       "s.json: jaw.motion.keyframes[0].t_s: must be >= 0, got -1"},
      {"/jaw/motion",
       {{"keyframes", {{{"t_s", 0}, {"opening", 3}}}}},
       "s.json: jaw.motion.keyframes[0].opening: unknown key (expected one of: t_s, opening_deg, "
       "lateral_deg, protrusion_mm, lateral_mm, vertical_mm)"},
      {"/jaw/motion",
       {{"keyframes", {{{"t_s", 0}}}}, {"chew", json::object()}},
       "s.json: jaw.motion: give at most one of 'keyframes', 'open_close' or 'chew'"},
      {"/jaw/motion",
       {{"open_close", json::object()}},
       "s.json: jaw.motion.open_close: give one of 'gape_deg' or 'gape_mm'"},
      {"/jaw/motion",
       {{"open_close", {{"gape_deg", 30}, {"gape_mm", 40}}}},
       "s.json: jaw.motion.open_close: give one of 'gape_deg' or 'gape_mm', not both"},
      {"/jaw/motion",
       {{"open_close", {{"gape_mm", 200}}}},
       "s.json: jaw.motion.open_close.gape_mm: a gape of 200 mm at the incisors needs more than "
       "the opening limit of 40 deg"},
      {"/jaw/motion",
       {{"open_close", {{"gape_deg", 30}, {"open_s", 0}}}},
       "s.json: jaw.motion.open_close.open_s: must be > 0, got 0"},
      {"/jaw/motion",
       {{"open_close", {{"gape_deg", 30}, {"repeat", 0}}}},
       "s.json: jaw.motion.open_close.repeat: must be in [1, 100000], got 0"},
      {"/jaw/motion",
       {{"chew", {{"side", "up"}}}},
       "s.json: jaw.motion.chew.side: unknown side 'up' (expected left or right)"},
      {"/jaw/motion",
       {{"chew", {{"bennett_mm", 7}}}},
       "s.json: jaw.motion.chew.bennett_mm: must not exceed lateral_mm (5.5 mm), got 7"},
      {"/jaw/motion",
       {{"chew", {{"open_fraction", 0.6}, {"contact_fraction", 0.5}}}},
       "s.json: jaw.motion.chew.contact_fraction: open_fraction + contact_fraction must be < 1 "
       "(leaving time to close), got 1.1"},
      {"/jaw/motion",
       {{"chew", {{"open_fraction", 1.0}}}},
       "s.json: jaw.motion.chew.open_fraction: must be in (0, 1), got 1"},
      {"/jaw/motion",
       {{"chew", {{"contact_lateral_fraction", 1.5}}}},
       "s.json: jaw.motion.chew.contact_lateral_fraction: must be in [0, 1], got 1.5"},
      {"/jaw/motion",
       {{"chew", {{"cycles", 0}}}},
       "s.json: jaw.motion.chew.cycles: must be in [1, 1000000], got 0"},
      {"/jaw/motion",
       {{"chew", {{"frequency_hz", 0}}}},
       "s.json: jaw.motion.chew.frequency_hz: must be > 0, got 0"},
      {"/jaw/motion",
       {{"chew", {{"gape_mm", 18}, {"gape_deg", 10}}}},
       "s.json: jaw.motion.chew: give one of 'gape_deg' or 'gape_mm', not both"},
      {"/jaw/motion",
       {{"dance", json::object()}},
       "s.json: jaw.motion.dance: unknown key (expected one of: keyframes, open_close, chew, "
       "condylar_guidance)"},
      {"/jaw/motion",
       {{"condylar_guidance", {{"incline_deg", 85}}}},
       "s.json: jaw.motion.condylar_guidance.incline_deg: must lie inside (-80, 80) deg, got 85"},
      {"/jaw/motion",
       {{"condylar_guidance", {{"hinge_deg", -1}}}},
       "s.json: jaw.motion.condylar_guidance.hinge_deg: must be >= 0, got -1"},
      {"/jaw/motion", {{"open_close", oc}}, "(no error)"},
      {"/jaw/servo", {{"rotation_speed_deg_s", 100}}, "(no error)"},  // no motion: nothing to track
      {"/kinematic_motion",
       {{"body", "mandible"}},
       "s.json: kinematic_motion: cannot be combined with 'jaw' (the jaw rig moves the mandible)"},
      {"/rest",
       {{"enabled", true}},
       "s.json: rest: rest mode relaxes a skin: the scene has no 'skin'"},
      {"/jaw/meshes/mandible", "missing.obj",
       "s.json: jaw.meshes.mandible: mesh file 'missing.obj' does not exist"},
      {"/jaw/meshes/upper_teeth", "",
       "s.json: jaw.meshes.upper_teeth: expected a mesh file path, "
       "got an empty string"},
      {"/jaw/meshes/lower_teeth", 3,
       "s.json: jaw.meshes.lower_teeth: expected a string, got a number"},
      {"/jaw/meshes/skull", "/tmp", "s.json: jaw.meshes.skull: mesh file '/tmp' is a directory"},
      {"/jaw/meshes/jaw", "x.obj",
       "s.json: jaw.meshes.jaw: unknown key (expected one of: skull, mandible, upper_teeth, "
       "lower_teeth)"},
  };
  for (const Case& c : cases) {
    json j = rig_scene();
    j[json::json_pointer(c.pointer)] = c.value;
    EXPECT_EQ(error_of(j), c.message) << c.pointer;
  }
  // The servo check, against the quintic ramp's peak 15/8 * 30 deg / 0.5 s = 112.5 deg/s.
  json j = rig_scene();
  j["jaw"]["motion"] = {{"open_close", oc}};
  j["jaw"]["servo"] = {{"rotation_speed_deg_s", 100}};
  EXPECT_EQ(error_of(j),
            "s.json: jaw.servo.rotation_speed_deg_s: 100 deg/s cannot track the motion's peak "
            "opening_deg rate of 112.5 deg/s (needs at least 1.2 times it)");
  // A lateral shift no rotation reaches.
  j = rig_scene();
  j["jaw"]["incisal_point_m"] = {0.0, -0.036, 0.09};
  j["jaw"]["motion"] = {{"chew", {{"lateral_mm", 200}, {"bennett_mm", 1}}}};
  EXPECT_EQ(error_of(j),
            "s.json: jaw.motion.chew.lateral_mm: cannot be reached by a lateral rotation: the "
            "incisal point is 90 mm ahead of the joint");
}

TEST(JawSceneErrors, MeshFilesThatAreNotUsable) {
  TempDir dir;
  const fs::path faceless = dir.path() / "faceless.obj", garbage = dir.path() / "garbage.xyz",
                 flat = dir.path() / "flat.obj", open = dir.path() / "open.obj";
  std::ofstream(faceless) << "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  std::ofstream(garbage) << "hello\n";
  std::ofstream(flat)
      << "o flat\nv 0 0 0\nv 0.01 0 0\nv 0.01 0 0.01\nv 0 0 0.01\nf 1 2 3\nf 1 3 4\n";
  TriangleMesh box = box_mesh("half_box", Vec3::Zero(), Vec3::Constant(0.01));
  box.triangles.pop_back();  // one triangle short of closed
  write_obj(open, {box});
  auto with = [&](const char* key, const fs::path& p) {
    json j = rig_scene();
    j["jaw"]["meshes"][key] = p.string();
    return error_of(j);
  };
  EXPECT_EQ(with("mandible", faceless),
            "s.json: jaw.meshes.mandible: mesh file '" + faceless.string() + "' has no triangles");
  EXPECT_EQ(with("mandible", garbage),
            "s.json: jaw.meshes.mandible: cannot read mesh file '" + garbage.string() +
                "': No suitable reader found for the file format of file \"" + garbage.string() +
                "\".");
  EXPECT_EQ(with("upper_teeth", flat),
            "s.json: jaw.meshes.upper_teeth: object 'flat' of mesh file '" + flat.string() +
                "' is flat: a tooth needs a convex hull with volume");
  EXPECT_EQ(with("mandible", open),
            "s.json: jaw.meshes.mandible: object 'half_box' of mesh file '" + open.string() +
                "' is not closed (an edge is shared by 1 triangles, not 2): its volume and "
                "inertia are undefined");
}

TEST(JawScene, MeshPathsAreRelativeToTheSceneFileAndDefaultToTheBundledOnes) {
  if (!bundled_meshes_exist()) GTEST_SKIP() << "assets/meshes not generated";
  TempDir dir;
  fs::create_directories(dir.path() / "m");
  write_obj(dir.path() / "m" / "teeth.obj",
            {box_mesh("t", Vec3(0, -0.04, 0.08), Vec3::Constant(0.003))});
  json j = {{"duration_s", 0.1}, {"jaw", {{"meshes", {{"lower_teeth", "m/teeth.obj"}}}}}};
  std::ofstream(dir.path() / "scene.json") << j.dump();
  const Scene s = load_scene(dir.path() / "scene.json");
  ASSERT_TRUE(s.jaw);
  EXPECT_EQ(s.jaw->geometry->lower_teeth.size(), 1u);
  EXPECT_EQ(s.jaw->geometry->lower_teeth_file, (dir.path() / "m" / "teeth.obj").string());
  EXPECT_EQ(s.jaw->geometry->upper_teeth.size(), 14u);  // bundled
  EXPECT_EQ(fs::path(s.jaw->geometry->upper_teeth_file),
            asset_dir() / "meshes" / "upper_teeth.obj");
  EXPECT_FALSE(s.has_skin());
  // The incisal point defaults to the most anterior lower-teeth vertex (assimp reads
  // coordinates in single precision).
  EXPECT_NEAR(s.jaw->incisal_point_M.z(), 0.08 + 0.003, 1e-8);
}

// ---------------------------------------------------------------------------
// The bundled rig scenes end to end.

struct JawCsv {
  std::string header;
  std::vector<std::array<double, 8>> rows;
};

JawCsv read_jaw_csv(const fs::path& p) {
  JawCsv csv;
  std::ifstream in(p);
  std::getline(in, csv.header);
  std::string line;
  while (std::getline(in, line)) {
    std::array<double, 8> r{};
    std::stringstream ss(line);
    for (double& x : r) {
      std::string cell;
      std::getline(ss, cell, ',');
      x = std::stod(cell);
    }
    csv.rows.push_back(r);
  }
  return csv;
}

JointCoordinates row_coordinates(const std::array<double, 8>& r) {
  JointCoordinates q;
  q.rot_x_rad = r[1];
  q.rot_y_rad = r[2];
  q.rot_z_rad = r[3];
  q.trans_x_m = r[4];
  q.trans_y_m = r[5];
  q.trans_z_m = r[6];
  return q;
}

void expect_inside_limits(const JawJointSpec& joint, const JointCoordinates& q, double t) {
  for (int a = 0; a < kJawAxisCount; ++a) {
    const AxisLimit& l = joint.limits[a];
    const double tol = is_rotation_axis(a) ? 0.5 * kDeg : 0.2 * kMm;
    if (l.free()) continue;
    EXPECT_GE(q.get(a), l.lower - tol) << jaw_axis_key(a) << " at t = " << t;
    EXPECT_LE(q.get(a), l.upper + tol) << jaw_axis_key(a) << " at t = " << t;
  }
}

TEST(JawScenes, OpenCloseReachesTheGapeAndClosesWithoutInterpenetration) {
  if (!bundled_meshes_exist()) GTEST_SKIP() << "assets/meshes not generated";
  TempDir dir;
  const Scene scene = load_scene(kSceneDir + "jaw_open_close.json");
  ASSERT_TRUE(scene.jaw);
  EXPECT_FALSE(scene.has_skin());
  const SimulationResult r = run_scene(scene, dir.path() / "out");
  ASSERT_TRUE(r.outcome.ok());
  const JawCsv csv = read_jaw_csv(dir.path() / "out" / "jaw.csv");
  EXPECT_EQ(csv.header,
            "t,rot_x_rad,rot_y_rad,rot_z_rad,trans_x_m,trans_y_m,trans_z_m,teeth_gap_m");
  ASSERT_EQ(static_cast<int>(csv.rows.size()), scene.frame_count());
  double max_open = 0.0, min_gap = 1.0;
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    EXPECT_EQ(csv.rows[k][0], static_cast<double>(k) / scene.fps);  // exact frame times
    const JointCoordinates q = row_coordinates(csv.rows[k]);
    expect_inside_limits(scene.jaw->joint, q, csv.rows[k][0]);
    max_open = std::max(max_open, q.rot_x_rad);
    min_gap = std::min(min_gap, csv.rows[k][7]);
  }
  EXPECT_NEAR(max_open, 38.0 * kDeg, 0.1 * kDeg);  // the scene's gape
  EXPECT_GT(min_gap, -0.5 * kMm);
  // Guidance: the condyles glided forward and down at the gape, and came back.
  const JointCoordinates held =
      row_coordinates(csv.rows[static_cast<std::size_t>(1.2 * scene.fps)]);
  EXPECT_GT(held.trans_z_m, 7.0 * kMm);
  EXPECT_LT(held.trans_y_m, -5.0 * kMm);
  const JointCoordinates last = row_coordinates(csv.rows.back());
  EXPECT_NEAR(last.rot_x_rad, 0.0, 0.1 * kDeg);
  EXPECT_NEAR(last.trans_z_m, 0.0, 0.05 * kMm);
  // summary.json keeps the contract's keys (no skin: zero nodes) and adds jaw stats.
  std::ifstream in(dir.path() / "out" / "summary.json");
  const json summary = json::parse(in);
  for (const char* k : {"status", "method", "adaptive", "skin", "nodes", "springs", "anchors",
                        "frames", "sim_time_s", "wall_time_s", "steps_accepted", "steps_rejected",
                        "force_evals", "dt_min_s", "dt_max_s"}) {
    EXPECT_TRUE(summary.contains(k)) << k;
  }
  EXPECT_EQ(summary["nodes"], 0);
  EXPECT_EQ(summary["status"], "ok");
  EXPECT_NEAR(summary["jaw"]["max_opening_deg"].get<double>(), 38.0, 0.1);
  EXPECT_EQ(summary["jaw"]["bullet_steps"], static_cast<long long>(r.jaw->bullet_steps));
  std::printf("[ jaw scenes ] open_close: %.3f s wall for %.1f s\n", r.wall_time_s,
              scene.duration_s);
}

TEST(JawScenes, ChewShowsItsCyclesAndLateralShiftInsideEveryLimit) {
  if (!bundled_meshes_exist()) GTEST_SKIP() << "assets/meshes not generated";
  std::ifstream in(kSceneDir + "jaw_chew.json");
  json j = json::parse(in);
  j["duration_s"] = 1.6;  // two of the scene's cycles keep the test short
  j["jaw"]["motion"]["chew"]["cycles"] = 2;
  for (auto& [key_name, path] : j["jaw"]["meshes"].items()) path = kMeshDir + key_name + ".obj";
  const Scene scene = parse_scene(j.dump(), "jaw_chew.json");
  struct Recorder final : FrameSink {
    std::vector<JawFrame> frames;
    void on_frame(int, const SkinState&) override {}
    void on_jaw(int, const JawFrame& f) override { frames.push_back(f); }
  } rec;
  const SimulationResult r = simulate(scene, &rec);
  ASSERT_TRUE(r.outcome.ok());
  ASSERT_EQ(static_cast<int>(rec.frames.size()), scene.frame_count());
  const JawRigSpec& spec = *scene.jaw;
  const ChewSpec& c = spec.motion.chew;
  const double T = 1.0 / c.frequency_hz;
  int peaks = 0;
  double min_gap = 1.0;
  for (std::size_t k = 0; k < rec.frames.size(); ++k) {
    const JawFrame& f = rec.frames[k];
    expect_inside_limits(spec.joint, f.q, f.t_s);
    min_gap = std::min(min_gap, f.teeth_gap_m);
    if (k > 0 && k + 1 < rec.frames.size() && f.q.rot_x_rad > 5.0 * kDeg &&
        f.q.rot_x_rad >= rec.frames[k - 1].q.rot_x_rad &&
        f.q.rot_x_rad > rec.frames[k + 1].q.rot_x_rad) {
      ++peaks;
    }
  }
  EXPECT_EQ(peaks, 2);  // one opening per cycle
  EXPECT_GT(min_gap, -0.5 * kMm);
  // The lateral shift of the incisal point: to the left (+X), by the scene's 5.5 mm
  // at most, none while opening, back to centre by the end of each cycle.
  for (int cycle = 0; cycle < 2; ++cycle) {
    const double t0 = c.start_s + cycle * T;
    double peak = -1.0, while_opening = 0.0;
    for (const JawFrame& f : rec.frames) {
      if (f.t_s < t0 || f.t_s >= t0 + T) continue;
      const Vec3 p = mandible_pose_in_skull(spec.joint, f.q) * spec.incisal_point_M;
      const double shift = p.x() - spec.incisal_point_M.x();
      peak = std::max(peak, shift);
      if (f.t_s < t0 + c.open_fraction * T)
        while_opening = std::max(while_opening, std::abs(shift));
    }
    EXPECT_GT(peak, 4.5 * kMm) << "cycle " << cycle;
    EXPECT_LT(peak, 5.6 * kMm) << "cycle " << cycle;
    EXPECT_LT(while_opening, 0.3 * kMm) << "cycle " << cycle;
  }
  const JawFrame& last = rec.frames.back();
  EXPECT_NEAR(last.q.rot_y_rad, 0.0, 0.05 * kDeg);
  EXPECT_NEAR(last.teeth_gap_m, 0.0, 0.05 * kMm);  // ends in contact
  std::printf("[ jaw scenes ] chew (2 cycles): %.3f s wall, min gap %.4g mm\n", r.wall_time_s,
              min_gap / kMm);
}

TEST(JawScenes, BundledRigScenesLoad) {
  if (!bundled_meshes_exist()) GTEST_SKIP() << "assets/meshes not generated";
  for (const char* name : {"jaw_open_close.json", "jaw_chew.json"}) {
    EXPECT_NO_THROW(load_scene(kSceneDir + name)) << name;
  }
}

TEST(JawScenes, ASkinAnchoredToTheMandibleFollowsTheRig) {
  json j = rig_scene();
  j["duration_s"] = 0.5;
  j["fps"] = 10;
  j["integrator"] = {{"method", "rk4"}, {"dt_s", 5e-4}};
  j["jaw"]["motion"] = {{"keyframes", {{{"t_s", 0.0}}, {{"t_s", 0.3}, {"opening_deg", 20}}}}};
  // One light node held by a stiff zero-length spring to a chin point.
  j["skin"] = {{"lattice",
                {{"nodes", {{{"x", {0.0, -0.09, 0.09}}, {"mass_kg", 1e-4}}}},
                 {"anchors",
                  {{{"node", 0},
                    {"body", "mandible"},
                    {"point", {0.0, -0.09, 0.09}},
                    {"ks", 50.0},
                    {"kd", 0.05},
                    {"rest_m", 0.0}}}},
                 {"node_damping", 0.0}}}};
  const Scene scene = parse_scene(j.dump(), "s.json");
  struct Last final : FrameSink {
    SkinState state;
    JawFrame jaw;
    void on_frame(int, const SkinState& s) override { state = s; }
    void on_jaw(int, const JawFrame& f) override { jaw = f; }
  } last;
  ASSERT_TRUE(simulate(scene, &last).outcome.ok());
  const Vec3 chin = mandible_pose_in_skull(scene.jaw->joint, last.jaw.q) * Vec3(0.0, -0.09, 0.09);
  EXPECT_LT((last.state.x(0) - chin).norm(), 0.2 * kMm);
  EXPECT_LT(chin.y(), -0.09 - 0.01);  // the chin came down
}

}  // namespace
}  // namespace jawsim
