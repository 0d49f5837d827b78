// `jawsim compare`: on a small lattice on a swinging mandible, the files and columns of
// the contract, distances that make sense (zero at t = 0, the Bullet side shrinking
// toward ours at first order as its step halves, our RK4 closer to the reference), and
// the command line (`compare`, `run --skin bullet`) with its exit codes.

#include "jawsim/base/errors.hpp"
#include "jawsim/run/compare.hpp"
#include "jawsim/scene/scene.hpp"

#include "former_eat_integrator.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace jawsim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A 4 x 4 sheet, lower half on the mandible, which swings 0.2 rad at 2 Hz; gravity,
// spring and anchor dampers, node damping. Fixed-step RK4 at 1 ms: the lattice side is
// 1e-9 m from the truth, Bullet's first-order error is what the distances show.
json sheet_scene() {
  return json::parse(R"({
    "name": "compare sheet", "duration_s": 0.5, "fps": 20, "gravity": [0, -9.81, 0],
    "integrator": {"method": "rk4", "adaptive": false, "dt_s": 0.001, "dt_max_s": 0.002},
    "skin": {"grid": {"nx": 4, "ny": 4, "spacing_m": 0.01, "origin_m": [-0.015, -0.03, 0.1],
                      "mass_kg": 0.002, "ks": 20.0, "kd": 0.002, "diagonals": true,
                      "anchor_ks": 5.0, "anchor_kd": 0.001, "anchor_depth_m": 0.008,
                      "split_y_m": -0.015, "lower_body": "mandible", "upper_body": "skull",
                      "node_damping": 0.01}},
    "kinematic_motion": {"body": "mandible", "pivot_m": [0, 0, 0], "axis": [1, 0, 0],
                         "amplitude_rad": 0.2, "frequency_hz": 2.0}})");
}

// eat.json (the default face through its 38 deg opening) with the explicit skin it ran
// before BDF2 became its method: RK4 at 0.5 ms with sleeping, the setting these tests
// are about (sleeping and the Bullet skin at an explicit step). Mesh paths made absolute,
// so the scene can be written anywhere.
json eat_with_sleeping_rk4() {
  const fs::path assets = JAWSIM_SOURCE_ASSETS;
  json j = json::parse(read_file(assets / "scenes" / "eat.json"));
  j["integrator"] = testing::former_eat_integrator();
  j["skin"]["face"] = testing::former_eat_face();  // the default face, not the head
  for (auto& [key, path] : j["jaw"]["meshes"].items()) {
    path = (assets / "meshes" / fs::path(path.get<std::string>()).filename()).string();
  }
  j["skin"]["face"]["mesh"] =
      (assets / "meshes" / fs::path(j["skin"]["face"]["mesh"].get<std::string>()).filename())
          .string();
  return j;
}

class Compare : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("jawsim_compare_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  int jawsim(const std::string& args, std::string* err = nullptr) {
    const fs::path e = dir_ / "stderr.txt";
    const std::string cmd = std::string("'") + JAWSIM_BINARY + "' " + args + " >/dev/null 2>'" +
                            e.string() + "' </dev/null";
    const int status = std::system(cmd.c_str());
    if (err) *err = read_file(e);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  fs::path write_scene(const json& j) {
    const fs::path p = dir_ / "scene.json";
    std::ofstream(p) << j.dump(2);
    return p;
  }

  fs::path dir_;
};

TEST_F(Compare, WritesCompareJsonAndCsvWithTheContractColumns) {
  const Scene scene = parse_scene(sheet_scene().dump(), "sheet.json");
  const CompareResult r = compare_scene(scene, {}, dir_ / "out");
  ASSERT_FALSE(r.diverged());
  ASSERT_EQ(r.t_s.size(), 11u);

  const json j = json::parse(read_file(dir_ / "out" / "compare.json"));
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["frames"], 11);
  EXPECT_EQ(j["per_frame"].size(), 11u);
  for (const char* side : {"lattice", "bullet", "reference"}) {
    for (const char* key : {"status", "method", "adaptive", "skin", "nodes", "springs", "anchors",
                            "frames", "sim_time_s", "wall_time_s", "steps_accepted",
                            "steps_rejected", "force_evals", "dt_min_s", "dt_max_s"}) {
      EXPECT_TRUE(j[side].contains(key)) << side << "." << key;
    }
    EXPECT_EQ(j[side]["nodes"], 16) << side;
    EXPECT_GT(j[side]["wall_time_s"].get<double>(), 0.0) << side;
  }
  EXPECT_EQ(j["lattice"]["skin"], "lattice");
  EXPECT_EQ(j["lattice"]["method"], "rk4");
  EXPECT_EQ(j["bullet"]["skin"], "bullet");
  EXPECT_EQ(j["bullet"]["method"], "bullet_symplectic_euler");
  EXPECT_EQ(j["bullet"]["steps_accepted"], 500);  // the scene's fixed 1 ms step
  EXPECT_EQ(j["reference"]["adaptive"], true);
  EXPECT_EQ(j["reference"]["rtol"], 1e-9);
  EXPECT_EQ(j["rms_m"].get<double>(), r.lattice_bullet_total.rms_m);
  EXPECT_EQ(j["max_m"].get<double>(), r.lattice_bullet_total.max_m);

  std::istringstream csv(read_file(dir_ / "out" / "compare.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("t,rms_m,max_m", 0), 0u) << line;  // the contract's columns first
  EXPECT_EQ(line,
            "t,rms_m,max_m,lattice_ref_rms_m,lattice_ref_max_m,bullet_ref_rms_m,bullet_ref_max_m");
  int rows = 0;
  while (std::getline(csv, line)) {
    EXPECT_EQ(std::strtod(line.c_str(), nullptr), rows / 20.0) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 11);

  // Sensible numbers: identical at t = 0, apart afterwards, RMS <= max, and our RK4 at
  // 1 ms far closer to the reference than Bullet's first-order scheme.
  EXPECT_EQ(r.lattice_bullet[0].max_m, 0.0);
  EXPECT_GT(r.lattice_bullet.back().rms_m, 0.0);
  EXPECT_LE(r.lattice_bullet_total.rms_m, r.lattice_bullet_total.max_m);
  EXPECT_LT(r.lattice_reference_total.max_m, 1e-7);
  EXPECT_GT(r.bullet_reference_total.rms_m, 100.0 * r.lattice_reference_total.rms_m);
  EXPECT_EQ(j["closer_to_reference"], "lattice");
  // Lattice vs Bullet is Bullet's error, as far as the reference can tell.
  EXPECT_NEAR(r.lattice_bullet_total.rms_m, r.bullet_reference_total.rms_m,
              2.0 * r.lattice_reference_total.max_m);
}

// Bullet's distance to our RK4 is its first-order error: halving its step halves it.
TEST_F(Compare, RmsDistanceShrinksAtFirstOrderAsTheBulletStepHalves) {
  const Scene scene = parse_scene(sheet_scene().dump(), "sheet.json");
  CompareOptions options;
  options.reference = false;
  std::vector<double> rms;
  for (double h : {1e-3, 5e-4, 2.5e-4}) {
    options.bullet_dt_s = h;
    const CompareResult r = compare_scene(scene, options, dir_ / "out");
    ASSERT_FALSE(r.diverged());
    rms.push_back(r.lattice_bullet_total.rms_m);
  }
  for (std::size_t i = 1; i < rms.size(); ++i) {
    EXPECT_NEAR(std::log2(rms[i - 1] / rms[i]), 1.0, 0.15) << "level " << i;
  }
  // The csv then has only the contract's columns.
  std::istringstream csv(read_file(dir_ / "out" / "compare.csv"));
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "t,rms_m,max_m");
}

// An adaptive scene: Bullet steps at min(dt_max_s, 1 / omega_max) and the rule is named.
TEST_F(Compare, AdaptiveScenesGiveBulletHalfItsStabilityLimit) {
  json j = sheet_scene();
  j["integrator"]["adaptive"] = true;
  const Scene scene = parse_scene(j.dump(), "sheet.json");
  const double omega = gershgorin_omega_max(*scene.skin);
  EXPECT_DOUBLE_EQ(bullet_step_s(scene, {}), std::min(0.002, 1.0 / omega));
  EXPECT_NE(bullet_step_rule(scene, {}).find("Gershgorin"), std::string::npos);
  const Scene b = bullet_side(scene, {});
  EXPECT_FALSE(b.integrator.adaptive);
  EXPECT_EQ(b.skin_backend, SkinBackend::kBullet);
}

TEST_F(Compare, ASceneWithoutSkinIsRefusedAndNothingIsWritten) {
  Scene scene;  // a rig-only scene has an empty skin
  scene.file = "rig.json";
  scene.skin = std::make_shared<const SkinModel>();
  try {
    compare_scene(scene, {}, dir_ / "out");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "rig.json: skin: compare needs a skin: the scene has none");
  }
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(Compare, CommandLineWritesTheFilesAndExits0) {
  const fs::path scene = write_scene(sheet_scene());
  std::string err;
  ASSERT_EQ(jawsim("compare '" + scene.string() + "' --out '" + (dir_ / "cmp").string() +
                       "' --duration 0.2",
                   &err),
            0)
      << err;
  EXPECT_TRUE(fs::exists(dir_ / "cmp" / "compare.json"));
  EXPECT_TRUE(fs::exists(dir_ / "cmp" / "compare.csv"));
  EXPECT_EQ(json::parse(read_file(dir_ / "cmp" / "compare.json"))["frames"], 5);
}

TEST_F(Compare, CommandLineRefusesSkinAndExits2) {
  const fs::path scene = write_scene(sheet_scene());
  std::string err;
  EXPECT_EQ(jawsim("compare '" + scene.string() + "' --out '" + (dir_ / "cmp").string() +
                       "' --skin bullet",
                   &err),
            2);
  EXPECT_EQ(err, "jawsim: command line: --skin: compare runs both skins; drop --skin\n");
  EXPECT_FALSE(fs::exists(dir_ / "cmp"));
}

// Bullet beyond its stability limit: the files are still written, status "diverged",
// exit 3 (the contract's code for a diverged simulation).
TEST_F(Compare, ADivergingBulletSideExits3WithTheFilesWritten) {
  const fs::path scene = write_scene(sheet_scene());
  const Scene s = parse_scene(sheet_scene().dump(), "sheet.json");
  const double h = 2.5 / gershgorin_omega_max(*s.skin) * 2.0;  // far beyond 2 / omega
  std::string err;
  EXPECT_EQ(jawsim("compare '" + scene.string() + "' --out '" + (dir_ / "cmp").string() +
                       "' --bullet-dt " + std::to_string(h),
                   &err),
            3)
      << err;
  const json j = json::parse(read_file(dir_ / "cmp" / "compare.json"));
  EXPECT_EQ(j["status"], "diverged");
  EXPECT_EQ(j["bullet"]["status"], "diverged");
  EXPECT_EQ(j["lattice"]["status"], "ok");
}

// `run --skin bullet` writes the same files as our skin does.
TEST_F(Compare, RunWithTheBulletSkinWritesSummaryAndTrace) {
  json j = sheet_scene();
  j["output"] = {{"trace", true}};
  const fs::path scene = write_scene(j);
  std::string err;
  ASSERT_EQ(
      jawsim("run '" + scene.string() + "' --out '" + (dir_ / "run").string() + "' --skin bullet",
             &err),
      0)
      << err;
  const json s = json::parse(read_file(dir_ / "run" / "summary.json"));
  EXPECT_EQ(s["status"], "ok");
  EXPECT_EQ(s["skin"], "bullet");
  EXPECT_EQ(s["nodes"], 16);
  EXPECT_EQ(s["frames"], 11);
  EXPECT_EQ(s["steps_accepted"], 500);
  EXPECT_EQ(s["force_evals"], 500);
  std::istringstream trace(read_file(dir_ / "run" / "trace.csv"));
  std::string line;
  std::getline(trace, line);
  EXPECT_EQ(line, "t,node,x,y,z");
  int rows = 0;
  while (std::getline(trace, line)) ++rows;
  EXPECT_EQ(rows, 16 * 11);
}

TEST_F(Compare, RunWithTheBulletSkinRefusesAdaptiveAndExits2) {
  json j = sheet_scene();
  j["integrator"]["adaptive"] = true;
  const fs::path scene = write_scene(j);
  std::string err;
  EXPECT_EQ(
      jawsim("run '" + scene.string() + "' --out '" + (dir_ / "run").string() + "' --skin bullet",
             &err),
      2);
  EXPECT_EQ(err, "jawsim: " + scene.string() +
                     ": integrator.adaptive: the Bullet skin (skin 'bullet') steps at the fixed "
                     "dt_s; Bullet's deformable solver has no step-size control: set "
                     "\"adaptive\": false or run with --fixed\n");
  EXPECT_FALSE(fs::exists(dir_ / "run"));
}

// --no-sleep reaches the integrator's config and touches nothing else.
TEST_F(Compare, NoSleepOverrideTurnsSleepingOff) {
  json j = sheet_scene();
  j["integrator"]["sleeping"] = {{"enabled", true}, {"speed_mps", 2e-4}};
  Scene scene = parse_scene(j.dump(), "sheet.json");
  ASSERT_TRUE(scene.integrator.activity.enabled);
  const IntegratorConfig before = scene.integrator;
  Overrides o;
  apply_overrides(scene, o);
  EXPECT_TRUE(scene.integrator.activity.enabled);  // not given: the scene's
  o.no_sleep = true;
  apply_overrides(scene, o);
  EXPECT_FALSE(scene.integrator.activity.enabled);
  EXPECT_EQ(scene.integrator.activity.sleep_speed_mps, 2e-4);
  EXPECT_EQ(scene.integrator.dt_s, before.dt_s);
  EXPECT_EQ(scene.integrator.method, before.method);
  // On a scene that does not sleep it changes nothing.
  Scene plain = parse_scene(sheet_scene().dump(), "sheet.json");
  apply_overrides(plain, o);
  EXPECT_FALSE(plain.integrator.activity.enabled);
}

// A face scene that sleeps its skin, which the Bullet skin cannot express: `run --skin
// bullet` exits 2 naming the key and the flag; with --no-sleep it runs (exit 0) and the
// summary says so. A short --duration keeps it cheap (3095 nodes).
TEST_F(Compare, RunWithTheBulletSkinOnAFaceSceneNeedsNoSleep) {
  const std::string eat = write_scene(eat_with_sleeping_rk4()).string();
  const std::string out = (dir_ / "run").string();
  std::string err;
  EXPECT_EQ(jawsim("run '" + eat + "' --out '" + out + "' --skin bullet --duration 0.05", &err), 2);
  EXPECT_EQ(err, "jawsim: " + eat +
                     ": integrator.sleeping: the Bullet skin (skin 'bullet') integrates every "
                     "node; Bullet's deformable solver cannot let single nodes sleep: remove "
                     "\"sleeping\", set its \"enabled\" to false or run with --no-sleep\n");
  EXPECT_FALSE(fs::exists(out));
  ASSERT_EQ(jawsim("run '" + eat + "' --out '" + out +
                       "' --skin bullet --no-sleep --duration 0.05 --fps 20",
                   &err),
            0)
      << err;
  const json s = json::parse(read_file(dir_ / "run" / "summary.json"));
  EXPECT_EQ(s["status"], "ok");
  EXPECT_EQ(s["skin"], "bullet");
  EXPECT_EQ(s["sleeping"], false);
  EXPECT_EQ(s["nodes"], 3095);
  EXPECT_EQ(s["frames"], 2);
}

// compare --no-sleep: the lattice side integrates every node too.
TEST_F(Compare, CompareWithNoSleepRunsTheLatticeSideAwake) {
  json j = sheet_scene();
  j["integrator"]["sleeping"] = {{"enabled", true}};
  const fs::path scene = write_scene(j);
  const std::string out = (dir_ / "cmp").string();
  std::string err;
  ASSERT_EQ(jawsim("compare '" + scene.string() + "' --out '" + out + "' --duration 0.1", &err), 0)
      << err;
  EXPECT_EQ(json::parse(read_file(dir_ / "cmp" / "compare.json"))["lattice"]["sleeping"], true);
  ASSERT_EQ(jawsim("compare '" + scene.string() + "' --out '" + out + "' --duration 0.1 --no-sleep",
                   &err),
            0)
      << err;
  const json c = json::parse(read_file(dir_ / "cmp" / "compare.json"));
  EXPECT_EQ(c["lattice"]["sleeping"], false);
  EXPECT_EQ(c["bullet"]["sleeping"], false);
}

// The default face (eat.json's face.glb, 3095 nodes, RK4 with sleeping as
// eat_with_sleeping_rk4 sets it) through its opening motion, made short for the test: the 38 deg
// gape opened from 0.05 s to 0.4 s instead of 0.3 s to 1.0 s. Our RK4 (with the scene's sleeping)
// and the Bullet soft body (every node, the same 0.5 ms step) agree to a stated RMS distance of 5
// um at every frame and overall, and 25 um at any node, while the skin moves by centimetres. The
// bounds come from the measurements, with a margin of 2 to 4 for other machines and loads: here
// RMS 1.2 to 2.4 um per frame, max 7.4 um (motion 27 mm RMS at 0.4 s); the whole eat.json run
// (`jawsim compare`, 3 s) RMS 1.34 um, max 5.9 um. About 7 s in Release.
// The face keys are eat.json's before issue 15's harmonic setting (the band field), which
// the bounds were measured on: on the harmonic setting the modiolus' stiffer edges (6 x)
// bring Bullet's symplectic Euler at 0.5 ms near its stability limit (omega dt = 2, RK4's
// is 2.8) and the two skins differ by up to 7 mm near the corners (49 um without the
// modiolus); `jawsim compare` on it wants a smaller --bullet-dt (README).
TEST_F(Compare, DefaultFaceSkinsAgreeAfterTheOpeningMotion) {
  const fs::path eat = fs::path(JAWSIM_SOURCE_ASSETS) / "scenes" / "eat.json";
  json j = eat_with_sleeping_rk4();
  const json band = {{"blend_field", "band"},
                     {"anchor_ks", 4},
                     {"corner_radius_m", 0.04},
                     {"modiolus_radius_m", 0.0}};
  for (const auto& [key, value] : band.items()) j["skin"]["face"][key] = value;
  j["duration_s"] = 0.4;
  j["fps"] = 10;
  j["jaw"]["motion"]["open_close"]["start_s"] = 0.05;
  j["jaw"]["motion"]["open_close"]["open_s"] = 0.35;
  const Scene scene = parse_scene(j.dump(), eat.string());
  ASSERT_EQ(scene.face->model.node_count(), 3095);  // the default face, not a coarse one
  CompareOptions options;
  options.reference = false;
  const CompareResult r = compare_scene(scene, options, dir_ / "face");
  ASSERT_FALSE(r.diverged()) << r.bullet.result.outcome.reason;
  ASSERT_EQ(r.t_s.size(), 5u);
  EXPECT_EQ(r.bullet.scene.integrator.dt_s, scene.integrator.dt_s);
  for (std::size_t k = 0; k < r.t_s.size(); ++k) {
    std::printf(
        "t = %.2f s: lattice vs Bullet RMS %.3g um, max %.3g um; motion RMS %.3g mm, max %.3g "
        "mm\n",
        r.t_s[k], r.lattice_bullet[k].rms_m * 1e6, r.lattice_bullet[k].max_m * 1e6,
        r.lattice_motion[k].rms_m * 1e3, r.lattice_motion[k].max_m * 1e3);
    EXPECT_LT(r.lattice_bullet[k].rms_m, 5e-6) << "t = " << r.t_s[k];
    EXPECT_LT(r.lattice_bullet[k].max_m, 25e-6) << "t = " << r.t_s[k];
  }
  EXPECT_LT(r.lattice_bullet_total.rms_m, 5e-6);
  EXPECT_LT(r.lattice_bullet_total.max_m, 25e-6);
  // ... while the skin moved: the opened mouth has carried the chin down by centimetres.
  EXPECT_GT(r.lattice_motion.back().max_m, 0.01);
  EXPECT_GT(r.lattice_motion.back().rms_m, 1e-3);
  const json c = json::parse(read_file(dir_ / "face" / "compare.json"));
  EXPECT_EQ(c["bullet"]["status"], "ok");
  EXPECT_EQ(c["lattice"]["sleeping"], true);
  EXPECT_EQ(c["bullet"]["sleeping"], false);
}

}  // namespace
}  // namespace jawsim
