// The two-layer face on the bundled meshes, each check against an independent truth:
// rest and the linear static sag, an opening jaw (anchors, inversion, strain, the gap
// spanned), closed lips while chewing, the sleeping-skin bound, and seam welding.

#include "jawsim/base/errors.hpp"
#include "jawsim/face/face_mesh.hpp"
#include "jawsim/lattice/blend_frames.hpp"
#include "jawsim/lattice/forces.hpp"
#include "jawsim/run/simulation.hpp"
#include "jawsim/run/skin_stepper.hpp"

#include "former_eat_integrator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>

namespace jawsim {
namespace {

using nlohmann::json;

const std::string kAssets = JAWSIM_SOURCE_ASSETS;

struct Recorder final : FrameSink {
  std::vector<SkinState> frames;
  std::vector<JawFrame> jaw;
  void on_frame(int, const SkinState& s) override { frames.push_back(s); }
  void on_jaw(int, const JawFrame& f) override { jaw.push_back(f); }
};

json load_json(const std::string& file) {
  std::ifstream in(file);
  return json::parse(in);
}

// A face scene on the coarse mesh (845 vertices) with a prescribed mandible motion:
// rotation about the hinge (X through the condyles) by amplitude (1 - cos(2 pi f t)).
json kinematic_face(double amplitude_rad, double gravity, double duration_s) {
  json face = testing::former_eat_face();  // eat.json's face keys before the head
  face["mesh"] = kAssets + "/meshes/face_coarse.glb";
  return {{"duration_s", duration_s},
          {"fps", 20},
          {"gravity", {0.0, -gravity, 0.0}},
          {"integrator", {{"method", "rk4"}, {"dt_s", 5e-4}}},
          {"kinematic_motion",
           {{"body", "mandible"},
            {"axis", {1, 0, 0}},
            {"amplitude_rad", amplitude_rad},
            {"frequency_hz", 0.5},
            {"phase_rad", -M_PI / 2}}},
          {"skin", {{"face", face}}}};
}

SimulationResult run(const Scene& scene, Recorder& rec) {
  const SimulationResult r = simulate(scene, &rec);
  EXPECT_TRUE(r.outcome.ok()) << r.outcome.reason;
  return r;
}

double max_displacement(const SkinState& a, const SkinState& b) {
  double d = 0.0;
  for (int i = 0; i < a.node_count(); ++i) d = std::max(d, (a.x(i) - b.x(i)).norm());
  return d;
}

// skin.face.regions names one of four sources; anything else is refused with all four.
TEST(FaceScene, AnUnknownRegionSourceIsRefusedWithTheChoices) {
  json j = kinematic_face(0.0, 0.0, 0.1);
  j["skin"]["face"]["regions"] = "vertex_colours";
  try {
    parse_scene(j.dump(), "s.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "s.json: skin.face.regions: unknown region source 'vertex_colours' (expected auto, "
              "skin_weights, sidecar or parting_plane)");
  }
}

// skin.face.corner_radius_m is a distance: negative is refused with the key named.
TEST(FaceScene, ANegativeCornerRadiusIsRefused) {
  json j = kinematic_face(0.0, 0.0, 0.1);
  j["skin"]["face"]["corner_radius_m"] = -0.01;
  try {
    parse_scene(j.dump(), "s.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "s.json: skin.face.corner_radius_m: must be >= 0, got -0.01");
  }
}

// skin.face.eyes: the bundled eyes.obj loads as eight skull-fixed objects (pupil, iris,
// sclera and caruncle per eye); an empty path and a missing file are refused naming the
// key.
TEST(FaceScene, EyesLoadAsSkullFixedObjectsAndBadPathsAreRefused) {
  json j = kinematic_face(0.0, 0.0, 0.1);
  j["skin"]["face"]["eyes"] = kAssets + "/meshes/eyes.obj";
  const Scene scene = parse_scene(j.dump(), "s.json");
  ASSERT_EQ(scene.eyes.size(), 8u);
  EXPECT_EQ(scene.eyes.front().name, "eye_R_pupil");
  EXPECT_EQ(scene.eyes.back().name, "eye_L_caruncle");
  EXPECT_TRUE(parse_scene(kinematic_face(0.0, 0.0, 0.1).dump(), "s.json").eyes.empty());
  j["skin"]["face"]["eyes"] = "";
  try {
    parse_scene(j.dump(), "s.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "s.json: skin.face.eyes: expected a file path, got an empty string");
  }
  j["skin"]["face"]["eyes"] = "/nonexistent/eyes.obj";
  try {
    parse_scene(j.dump(), "s.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("s.json: skin.face.eyes: ", 0), 0u) << what;
    EXPECT_NE(what.find("/nonexistent/eyes.obj"), std::string::npos) << what;
  }
}

// The bundled eat_head.json: eat.json on the closed head with its eyes.
TEST(FaceScene, TheBundledHeadSceneLoadsTheHeadAndItsEyes) {
  const Scene scene = load_scene(kAssets + "/scenes/eat_head.json");
  ASSERT_TRUE(scene.face);
  EXPECT_EQ(scene.face->model.node_count(), 5483);
  EXPECT_EQ(scene.eyes.size(), 8u);  // pupil, iris, sclera, caruncle per eye
  ASSERT_TRUE(scene.jaw);
}

// integrator.linear_solver "auto" (the default): CHOLMOD on chew.json's own head_coarse
// (1512 nodes), CG on face (3095) and face_fine (25320 nodes, above kAutoCgNodes),
// CHOLMOD again on face_fine in rest mode (a static solve at every frame); a named solver
// is kept whatever the size.
TEST(FaceScene, TheAutoLinearSolverPicksBySizeAndKeepsRestModeOnCholmod) {
  std::ifstream in(kAssets + "/scenes/chew.json");
  json base = json::parse(in);
  base["integrator"].erase("linear_solver");
  const auto solver_for = [&](const std::string& mesh, bool rest, const char* requested) {
    json j = base;
    j["skin"]["face"]["mesh"] = kAssets + "/meshes/" + mesh;
    if (requested) j["integrator"]["linear_solver"] = requested;
    if (rest) j["rest"] = {{"solver", "newton"}};
    const Scene scene = parse_scene(j.dump(), kAssets + "/scenes/chew.json");
    return skin_integrator_config(scene).linear_solver;
  };
  EXPECT_EQ(solver_for("head_coarse.glb", false, nullptr), LinearSolverKind::kCholmod);
  EXPECT_EQ(solver_for("face.glb", false, "auto"), LinearSolverKind::kCg);
  EXPECT_EQ(solver_for("face_fine.glb", false, nullptr), LinearSolverKind::kCg);
  EXPECT_EQ(solver_for("face_fine.glb", true, nullptr), LinearSolverKind::kCholmod);
  EXPECT_EQ(solver_for("face_fine.glb", false, "cholmod"), LinearSolverKind::kCholmod);
  EXPECT_EQ(solver_for("face_coarse.glb", true, "cg"), LinearSolverKind::kCg);
}

// skin.face.blend_field names one of two fields; harmonic_*_m are positive distances.
TEST(FaceScene, AnUnknownBlendFieldOrANonPositiveHarmonicDistanceIsRefused) {
  json j = kinematic_face(0.0, 0.0, 0.1);
  j["skin"]["face"]["blend_field"] = "laplace";
  try {
    parse_scene(j.dump(), "s.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "s.json: skin.face.blend_field: unknown blend field 'laplace' (expected band or "
              "harmonic)");
  }
  j["skin"]["face"]["blend_field"] = "harmonic";
  j["skin"]["face"]["harmonic_lower_m"] = 0.0;
  try {
    parse_scene(j.dump(), "s.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "s.json: skin.face.harmonic_lower_m: must be > 0, got 0");
  }
}

// The harmonic field's pin values are weights in [0, 1]; the modiolus' radius is a
// distance >= 0 and its scale a stiffening >= 1. Each bad value names its key.
TEST(FaceScene, OutOfRangePinWeightsOrModiolusValuesAreRefused) {
  const std::vector<std::pair<json, std::string>> cases = {
      {{{"harmonic_lower_w", 1.5}}, "s.json: skin.face.harmonic_lower_w: must be in [0, 1]"},
      {{{"harmonic_lower_w", -0.1}}, "s.json: skin.face.harmonic_lower_w: must be >= 0, got -0.1"},
      {{{"lip_weights", {0.1, 0.4, 1.2}}},
       "s.json: skin.face.lip_weights: each weight (upper lip, corner, lower lip) must be in "
       "[-0.125, 1]"},
      {{{"lip_weights", {-0.2, 0.4, 0.4}}},  // below the lift frame's -1/8
       "s.json: skin.face.lip_weights: each weight (upper lip, corner, lower lip) must be in "
       "[-0.125, 1]"},
      {{{"modiolus_radius_m", -0.01}},
       "s.json: skin.face.modiolus_radius_m: must be >= 0, got -0.01"},
      {{{"modiolus_edge_scale", 0.5}}, "s.json: skin.face.modiolus_edge_scale: must be >= 1"},
      {{{"anchor_area_m2", -1e-5}}, "s.json: skin.face.anchor_area_m2: must be >= 0, got -1e-05"},
      {{{"translate_bottom_m", -0.06}},
       "s.json: skin.face.translate_bottom_m: translate_bottom_m must be below translate_top_m"},
      {{{"translate_top_m", -0.1}},
       "s.json: skin.face.translate_top_m: translate_bottom_m must be below translate_top_m"},
      {{{"neck_bottom_m", -0.09}},
       "s.json: skin.face.neck_bottom_m: neck_bottom_m must be below neck_top_m"},
      {{{"neck_top_m", -0.13}},
       "s.json: skin.face.neck_top_m: neck_bottom_m must be below neck_top_m"},
      {{{"neck_scale", {1, 3, -0.5}}},
       "s.json: skin.face.neck_scale: each factor (x, y, z) must be >= 0"},
      {{{"submental_frames", "slide"}},
       "s.json: skin.face.submental_frames: unknown submental frames 'slide' (expected turn or "
       "translate)"},
  };
  for (const auto& [keys, message] : cases) {
    json j = kinematic_face(0.0, 0.0, 0.1);
    for (const auto& [key, value] : keys.items()) j["skin"]["face"][key] = value;
    try {
      parse_scene(j.dump(), "s.json");
      ADD_FAILURE() << "no error for " << keys.dump();
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), message);
    }
  }
}

TEST(FaceScene, StaticJawWithoutGravityKeepsTheRestShape) {
  const Scene scene = parse_scene(kinematic_face(0.0, 0.0, 0.5).dump(), "static.json");
  Recorder rec;
  run(scene, rec);
  EXPECT_LT(max_displacement(rec.frames.back(), scene.initial), 1e-12);
}

// With gravity the skin sags by u = K^-1 f_g to first order: K assembled column by
// column from finite differences of the net force, solved with a sparse Cholesky.
TEST(FaceScene, GravitySagMatchesTheLinearStaticSolution) {
  const double g = 9.81;
  Scene scene = parse_scene(kinematic_face(0.0, g, 0.5).dump(), "sag.json");
  scene.rest.enabled = true;  // the static equilibrium itself
  scene.rest.relax.force_tol_N = 1e-9;
  scene.rest.relax.speed_tol_mps = 1e-9;
  scene.rest.relax.max_steps = 200000;
  scene.duration_s = 0.0001;
  Recorder rec;
  run(scene, rec);
  const SkinModel& m = *scene.skin;
  const Eigen::Index n3 = scene.initial.x_W.size();
  AllBodyKinematics bodies;
  StaticBodies().kinematics(0.0, bodies);
  SkinModel no_gravity = m;
  no_gravity.gravity.setZero();
  const Eigen::VectorXd v0 = Eigen::VectorXd::Zero(n3);
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::VectorXd fp(n3), fm(n3);
  const double h = 1e-7;
  for (Eigen::Index j = 0; j < n3; ++j) {
    Eigen::VectorXd x = scene.initial.x_W;
    x[j] += h;
    compute_net_forces(no_gravity, bodies, x.data(), v0.data(), fp.data());
    x[j] -= 2 * h;
    compute_net_forces(no_gravity, bodies, x.data(), v0.data(), fm.data());
    for (Eigen::Index i = 0; i < n3; ++i) {
      const double k = -(fp[i] - fm[i]) / (2 * h);
      if (std::abs(k) > 1e-9) entries.emplace_back(static_cast<int>(i), static_cast<int>(j), k);
    }
  }
  Eigen::SparseMatrix<double> K(n3, n3);
  K.setFromTriplets(entries.begin(), entries.end());
  Eigen::VectorXd f_g(n3);
  for (int i = 0; i < m.node_count(); ++i) f_g.segment<3>(3 * i) = m.mass_kg[i] * m.gravity;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(K);
  ASSERT_EQ(ldlt.info(), Eigen::Success);
  const Eigen::VectorXd u_linear = ldlt.solve(f_g);
  const Eigen::VectorXd u = rec.frames.back().x_W - scene.initial.x_W;
  const double u_max = u_linear.cwiseAbs().maxCoeff();
  ASSERT_GT(u_max, 1e-6);  // the skin does sag
  EXPECT_LT(u_max, 5e-3);  // by millimetres at most
  // Geometric nonlinearity (sag / skin depth ~ 0.15) allows a few per cent.
  EXPECT_LT((u - u_linear).cwiseAbs().maxCoeff(), 0.1 * u_max);
  EXPECT_LT(u.cwiseAbs().maxCoeff(), 1.1 * u_max);
}

// Signed distance to the parting line, > 0 on the lower face.
double signed_parting_distance(const FaceSkin& face, int i) {
  return (face.mandible_weight[i] >= 0.5 ? 1.0 : -1.0) * face.parting_distance_m[i];
}

struct Opened {
  Scene scene;
  SkinState state;
  Iso3 X_WM;
};

// The mandible rotated 20 degrees about the hinge, the skin relaxed to rest there
// (five frames of rest mode on the way), computed once for the tests that use it.
Opened compute_opened(const json& face_keys) {
  const double angle = 20.0 * M_PI / 180.0;
  json j = kinematic_face(0.5 * angle, 9.81, 1.0);
  for (const auto& [key, value] : face_keys.items()) j["skin"]["face"][key] = value;
  j["fps"] = 4;
  Scene scene = parse_scene(j.dump(), "open.json");
  scene.rest.enabled = true;
  scene.rest.relax.force_tol_N = 1e-6;
  scene.rest.relax.speed_tol_mps = 1e-6;
  scene.rest.relax.max_steps = 100000;
  Recorder rec;
  const SimulationResult r = simulate(scene, &rec);
  EXPECT_EQ(r.rest_not_converged, 0);
  AllBodyKinematics k;
  SinusoidalMotion(*scene.kinematic_motion).kinematics(1.0, k);
  return {scene, rec.frames.back(), k[static_cast<int>(BodyId::kMandible)].X_WB};
}

// eat.json's face keys as they are (the harmonic field).
const Opened& open_quasi_statically() {
  static const Opened opened = compute_opened(json::object());
  return opened;
}

// The band field with eat.json's former corner region, for the band's own checks.
const Opened& open_band_quasi_statically() {
  static const Opened opened = compute_opened({{"blend_field", "band"},
                                               {"anchor_ks", 4},
                                               {"corner_radius_m", 0.04},
                                               {"modiolus_radius_m", 0.0}});
  return opened;
}

TEST(FaceScene, OpeningKeepsNodesNearAnchorsWithoutInversionOrTearing) {
  const Opened& o = open_quasi_statically();
  const FaceSkin& face = *o.scene.face;
  const SkinState& s0 = o.scene.initial;
  // Each node stays within 15 mm of where the blend frame of its weight carries it (the
  // fraction w of the rotation about the hinge; the chin moves about 35 mm).
  double worst_anchor = 0.0;
  for (int i = 0; i < face.model.node_count(); ++i) {
    const double w = face.mandible_weight[i];
    const Vec3 target = blend_pose(o.X_WM, w, Vec3::Zero()) * s0.x(i);
    worst_anchor = std::max(worst_anchor, (o.state.x(i) - target).norm());
  }
  EXPECT_LT(worst_anchor, 15e-3);
  // No triangle flips: each normal keeps a positive component along the normal it
  // would have if its region moved rigidly.
  int inverted = 0;
  for (const auto& t : face.triangles) {
    auto normal = [&](const SkinState& s) {
      return (s.x(t[1]) - s.x(t[0])).cross(s.x(t[2]) - s.x(t[0]));
    };
    const double w =
        (face.mandible_weight[t[0]] + face.mandible_weight[t[1]] + face.mandible_weight[t[2]]) /
        3.0;
    const Vec3 n0 = normal(s0);
    const Vec3 expected = w > 0.5 ? Vec3(o.X_WM.linear() * n0) : n0;
    if (normal(o.state).dot(expected) <= 0.0) ++inverted;
  }
  EXPECT_EQ(inverted, 0);
  // Largest edge strain |l / l0 - 1| stays below 80 % (at the mouth corners, where the
  // two pieces part fastest).
  double strain = 0.0;
  for (int k = 0; k < face.edge_springs; ++k) {
    const Spring& sp = face.model.springs[k];
    const double l = (o.state.x(sp.a) - o.state.x(sp.b)).norm();
    strain = std::max(strain, std::abs(l / sp.rest_m - 1.0));
  }
  EXPECT_LT(strain, 0.8);
  std::printf("opening 20 deg: worst node-to-blended-anchor %.2f mm, largest edge strain %.1f%%\n",
              worst_anchor * 1e3, strain * 100);
  EXPECT_GT(strain, 0.01);  // the gap really was spanned by stretching
}

// In the band around the parting line the skin moves a fraction of the mandible's
// displacement there, falling smoothly from about 1 on the lower face to about 0 above.
TEST(FaceScene, TheGapIsSpannedSmoothlyFromLowerToUpperFace) {
  const Opened& o = open_band_quasi_statically();
  const FaceSkin& face = *o.scene.face;
  const double band = 2.0 * 0.015;
  std::map<int, std::pair<double, int>> bins;  // signed distance bin (5 mm) -> sum, count
  for (int i = 0; i < face.model.node_count(); ++i) {
    const Vec3 p0 = o.scene.initial.x(i);
    const double jaw_moves = (o.X_WM * p0 - p0).norm();
    if (jaw_moves < 2e-3) continue;  // near the hinge nothing moves much
    const double s = signed_parting_distance(face, i);
    if (std::abs(s) > band) continue;
    const double fraction = (o.state.x(i) - p0).dot(o.X_WM * p0 - p0) / (jaw_moves * jaw_moves);
    auto& b = bins[static_cast<int>(std::floor(s / 0.005))];
    b.first += fraction;
    b.second += 1;
  }
  ASSERT_GE(bins.size(), 8u);
  double previous = -1.0;
  for (const auto& [bin, acc] : bins) {  // from upper (s < 0) to lower (s > 0)
    const double mean = acc.first / acc.second;
    EXPECT_GT(mean, previous - 0.05) << "bin " << bin;  // non-decreasing toward the jaw
    EXPECT_GT(mean, -0.1);
    EXPECT_LT(mean, 1.1);
    previous = mean;
  }
  EXPECT_LT(bins.begin()->second.first / bins.begin()->second.second, 0.25);
  EXPECT_GT(bins.rbegin()->second.first / bins.rbegin()->second.second, 0.75);
}

// chew.json (on the coarse head): the lip seal keeps the lips together while the teeth
// part by up to ~11 degrees of opening.
TEST(FaceScene, ChewingWithTheMouthClosedKeepsTheLipsTogether) {
  json j = load_json(kAssets + "/scenes/chew.json");
  for (const char* key : {"skull", "mandible", "upper_teeth", "lower_teeth"}) {
    j["jaw"]["meshes"][key] = kAssets + "/meshes/" + key + ".obj";
  }
  j["duration_s"] = 1.2;  // the first chewing cycles
  const Scene scene = parse_scene(j.dump(), kAssets + "/scenes/chew_test.json");
  ASSERT_FALSE(scene.face->lip_pairs.empty());
  Recorder rec;
  run(scene, rec);
  double gap = 0.0, opening = 0.0;
  for (const SkinState& s : rec.frames) {
    for (const auto& [u, l] : scene.face->lip_pairs) gap = std::max(gap, (s.x(u) - s.x(l)).norm());
  }
  for (const JawFrame& f : rec.jaw) opening = std::max(opening, f.q.rot_x_rad);
  EXPECT_GT(opening, 5.0 * M_PI / 180.0);  // the jaw did open
  EXPECT_LT(gap, 3e-3);                    // the lips stayed within 3 mm
  std::printf("chewing: opening up to %.1f deg, largest lip gap %.2f mm\n", opening * 180 / M_PI,
              gap * 1e3);
}

// Sleeping skin on eat.json (fixed steps, so both runs take the same steps): the final
// skin differs by less than the documented bound sleep_force / k_t + sleep_speed / omega,
// k_t the smallest tangential anchor stiffness of any node, and the saving is real.
TEST(FaceScene, SleepingSkinStaysWithinItsBoundAndSavesNodeSteps) {
  json j = load_json(kAssets + "/scenes/eat.json");
  j["skin"]["face"] = testing::former_eat_face();  // the face's keys, not the head's
  j["skin"]["face"]["mesh"] = kAssets + "/meshes/face_coarse.glb";
  for (const char* key : {"skull", "mandible", "upper_teeth", "lower_teeth"}) {
    j["jaw"]["meshes"][key] = kAssets + "/meshes/" + key + ".obj";
  }
  j["duration_s"] = 1.8;  // open, hold, start closing
  // Sleeping is for the explicit methods (eat.json itself runs BDF2, which integrates
  // every node): RK4 at eat.json's former fixed step, with its former sleeping settings.
  j["integrator"] = testing::former_eat_integrator();
  Scene lazy = parse_scene(j.dump(), kAssets + "/scenes/eat_test.json");
  ASSERT_TRUE(lazy.integrator.activity.enabled);
  Scene full = lazy;
  full.integrator.activity.enabled = false;
  Recorder a, b;
  const SimulationResult ra = run(lazy, a);
  const SimulationResult rb = run(full, b);
  EXPECT_LT(ra.stats.node_steps, 0.8 * ra.stats.node_steps_full);
  EXPECT_EQ(rb.stats.node_steps, rb.stats.node_steps_full);
  EXPECT_EQ(ra.stats.node_steps_full, rb.stats.node_steps_full);
  // Smallest eigenvalue of each node's anchor stiffness sum k u u^T, and its frequency.
  const SkinModel& m = *lazy.skin;
  std::vector<Eigen::Matrix3d> K(m.node_count(), Eigen::Matrix3d::Zero());
  for (const Anchor& an : m.anchors) {
    const Vec3 u = (lazy.initial.x(an.node) - an.p_BQ).normalized();
    K[an.node] += an.ks * u * u.transpose();
  }
  double k_t = 1e300, omega = 1e300;
  for (int i = 0; i < m.node_count(); ++i) {
    const double k = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(K[i]).eigenvalues()[0];
    k_t = std::min(k_t, k);
    omega = std::min(omega, std::sqrt(k / m.mass_kg[i]));
  }
  const ActivityConfig& ac = lazy.integrator.activity;
  const double bound = ac.sleep_force_N / k_t + ac.sleep_speed_mps / omega;
  const double err = max_displacement(a.frames.back(), b.frames.back());
  EXPECT_LT(err, bound);
  std::printf("sleeping: %.1f%% of node-steps saved, final difference %.3g m (bound %.3g m)\n",
              100.0 * (1.0 - double(ra.stats.node_steps) / double(ra.stats.node_steps_full)), err,
              bound);
}

// A copy of face.obj whose midline column is written twice (a UV seam) welds back to
// the same lattice: same nodes, masses and springs (compared by position).
TEST(FaceScene, DuplicateSeamVerticesGiveTheSameLatticeAsTheWeldedMesh) {
  FaceMeshSource welded, seamed;
  welded.mesh_file = kAssets + "/meshes/face.obj";
  seamed.mesh_file = kAssets + "/meshes/face_seams.obj";
  const FaceSkin a = build_face_skin(load_face_mesh(welded, "t", "mesh"), FaceSkinParams{});
  const FaceSkin b = build_face_skin(load_face_mesh(seamed, "t", "mesh"), FaceSkinParams{});
  ASSERT_EQ(a.model.node_count(), b.model.node_count());
  ASSERT_EQ(a.model.spring_count(), b.model.spring_count());
  ASSERT_EQ(a.model.anchor_count(), b.model.anchor_count());
  auto key = [](const Vec3& p) {
    return std::make_tuple(std::llround(p.x() * 1e7), std::llround(p.y() * 1e7),
                           std::llround(p.z() * 1e7));
  };
  auto signature = [&](const FaceSkin& f) {
    std::vector<std::tuple<decltype(key(Vec3())), decltype(key(Vec3())), long long>> s;
    for (const Spring& sp : f.model.springs) {
      auto ka = key(f.initial.x(sp.a)), kb = key(f.initial.x(sp.b));
      if (kb < ka) std::swap(ka, kb);
      s.emplace_back(ka, kb, std::llround(sp.ks * 1e6));
    }
    std::sort(s.begin(), s.end());
    return s;
  };
  EXPECT_TRUE(signature(a) == signature(b));
  std::map<decltype(key(Vec3())), double> mass_a;
  for (int i = 0; i < a.model.node_count(); ++i) mass_a[key(a.initial.x(i))] = a.model.mass_kg[i];
  for (int i = 0; i < b.model.node_count(); ++i) {
    EXPECT_NEAR(mass_a.at(key(b.initial.x(i))), b.model.mass_kg[i], 1e-15);
  }
}

}  // namespace
}  // namespace jawsim
