// The scene's "food" keys (an exact message for each refusal, the key named) and the
// bundled food scenes end to end: carrot loses mass at every breaking stroke, gum keeps
// it, bread flattens, the feeding path brings food in, the jaw is held up by hard food
// until it breaks, and teeth never go through food by more than 0.5 mm.

#include "cli_support.hpp"
#include "food_test_support.hpp"

#include "jawsim/base/errors.hpp"
#include "jawsim/render/png_io.hpp"
#include "jawsim/rig/jaw_joint.hpp"
#include "jawsim/run/runner.hpp"
#include "jawsim/run/simulation.hpp"
#include "jawsim/scene/scene.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <unistd.h>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>

namespace jawsim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace jawsim::testing;

const std::string kSceneDir = std::string(JAWSIM_SOURCE_ASSETS) + "/scenes/";
const std::string kMeshDir = std::string(JAWSIM_SOURCE_ASSETS) + "/meshes/";

bool bundled_meshes_exist() {
  return fs::exists(kMeshDir + "lower_teeth.obj");
}

// The plate press's meshes on disk: plates 12 mm apart at rest, left of the midline.
const fs::path& plate_dir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("jawsim_food_" + std::to_string(::getpid()));
    fs::create_directories(d);
    const JawRigSpec press = plate_press(0.012, 5.0, 0.05, {key(0.0, kVertical, 0.0)});
    const JawGeometry& g = *press.geometry;
    write_obj(d / "skull.obj", {box_mesh("skull", Vec3(0.0, 0.05, 0.0), Vec3::Constant(0.05))});
    write_obj(d / "mandible.obj", g.mandible);
    write_obj(d / "upper_teeth.obj", g.upper_teeth);
    write_obj(d / "lower_teeth.obj", g.lower_teeth);
    write_obj(d / "bean.obj", {box_mesh("bean", Vec3(0.1, 0.1, 0.1), Vec3(0.004, 0.003, 0.004))});
    return d;
  }();
  return dir;
}

struct PlateCleanup {
  ~PlateCleanup() {
    std::error_code ec;
    fs::remove_all(fs::temp_directory_path() / ("jawsim_food_" + std::to_string(::getpid())), ec);
  }
} plate_cleanup;

json food_scene() {
  const fs::path& d = plate_dir();
  return {{"duration_s", 0.1},
          {"fps", 30},
          {"jaw",
           {{"meshes",
             {{"skull", (d / "skull.obj").string()},
              {"mandible", (d / "mandible.obj").string()},
              {"upper_teeth", (d / "upper_teeth.obj").string()},
              {"lower_teeth", (d / "lower_teeth.obj").string()}}}}},
          {"food", {{"shape", "box"}, {"size_m", {0.01, 0.01, 0.01}}}}};
}

std::string error_of(const json& scene) {
  try {
    parse_scene(scene.dump(), "s.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// Every food key's refusal, with the key path and the problem in the message.
TEST(FoodScene, EveryKeyIsValidatedWithItsKeyNamed) {
  const json base = food_scene();
  EXPECT_EQ(error_of(base), "(no error)");
  auto with = [&](const char* key, const json& value) {
    json s = base;
    s["food"][key] = value;
    return error_of(s);
  };
  EXPECT_EQ(with("shape", "cone"),
            "s.json: food.shape: unknown food shape 'cone' (expected sphere, box or mesh)");
  EXPECT_EQ(with("radius_m", 0.004), "s.json: food.radius_m: does not apply to this food shape");
  EXPECT_EQ(with("size_m", json::array({0.01, 0.05, 0.01})),
            "s.json: food.size_m: every edge must be in (0, 0.03] m, got 0.05");
  EXPECT_EQ(with("start", "tongue"),
            "s.json: food.start: unknown food start 'tongue' (expected left_molars, right_molars "
            "or feed)");
  EXPECT_EQ(with("density_kg_m3", 0), "s.json: food.density_kg_m3: must be > 0, got 0");
  EXPECT_EQ(with("density_kg_m3", 8000), "s.json: food.density_kg_m3: must be <= 5000, got 8000");
  EXPECT_EQ(with("young_modulus_Pa", -1), "s.json: food.young_modulus_Pa: must be > 0, got -1");
  EXPECT_EQ(with("poisson_ratio", 0.5), "s.json: food.poisson_ratio: must be < 0.5");
  EXPECT_EQ(with("viscosity_Pa_s", -2), "s.json: food.viscosity_Pa_s: must be >= 0, got -2");
  EXPECT_EQ(with("adhesion_Pa", -1), "s.json: food.adhesion_Pa: must be >= 0, got -1");
  EXPECT_EQ(with("strength_Pa", 0), "s.json: food.strength_Pa: must be > 0, got 0");
  EXPECT_EQ(with("strength_Pa", 1e13), "s.json: food.strength_Pa: must be < 1e12");
  EXPECT_EQ(with("swallow_size_m", 0.015),
            "s.json: food.swallow_size_m: 15 mm is not below the food's size (12.41 mm "
            "equivalent diameter): it would be swallowed unchewed");
  EXPECT_EQ(with("swallow_mass_kg", 0.002),
            "s.json: food.swallow_mass_kg: is not below the food's mass (0.001 kg): nothing "
            "to chew");
  EXPECT_EQ(with("damping_s", 0.5), "s.json: food.damping_s: must be <= 0.1, got 0.5");
  EXPECT_EQ(with("columns", 1), "s.json: food.columns: must be in [2, 16], got 1");
  EXPECT_EQ(with("friction", 3.0), "s.json: food.friction: must be <= 2, got 3");
  EXPECT_EQ(with("tongue_cheek_Pa_per_m", -1),
            "s.json: food.tongue_cheek_Pa_per_m: must be >= 0, got -1");
  EXPECT_EQ(with("tongue_cheek_Pa_per_m", 2e9),
            "s.json: food.tongue_cheek_Pa_per_m: must be <= 1e+09, got 2e+09");
  EXPECT_EQ(with("offset_m", json::array({0.0, 0.0, 0.03})),
            "s.json: food.offset_m: must be within 20 mm of the chewing site");
  EXPECT_EQ(with("feed", json::object()), "s.json: food.feed: applies only to start 'feed'");
  EXPECT_NE(with("colour", "red").find("s.json: food.colour:"), std::string::npos);
  EXPECT_EQ(with("comminution", json{{"class_ratio", 1.0}}),
            "s.json: food.comminution.class_ratio: must be in [0.1, 1)");
  EXPECT_EQ(with("comminution", json{{"selection_fraction", 1.5}}),
            "s.json: food.comminution.selection_fraction: must be <= 1, got 1.5");
  json sphere = base;
  sphere["food"] = {{"shape", "sphere"}, {"radius_m", -0.002}};
  EXPECT_EQ(error_of(sphere), "s.json: food.radius_m: must be > 0, got -0.002");
  json no_jaw = base;
  no_jaw.erase("jaw");
  no_jaw["skin"] = {{"lattice", {{"nodes", json::array({{{"x", {0, 0, 0}}}})}}}};
  EXPECT_EQ(error_of(no_jaw), "s.json: food: food needs a 'jaw': the teeth are what chew it");
}

TEST(FoodScene, FoodOutsideTheMouthOrInsideAToothIsRefused) {
  json s = food_scene();
  s["food"]["offset_m"] = {0.019, 0.0, 0.0};  // centre beyond the plates' edge
  EXPECT_EQ(error_of(s),
            "s.json: food.offset_m: the food's chewing position (39 mm, 60 mm in x, z) is not "
            "between the upper and lower teeth: it is outside the mouth");
  s = food_scene();
  s["food"]["size_m"] = {0.01, 0.013, 0.01};  // thicker than the 12 mm gap
  EXPECT_EQ(error_of(s),
            "s.json: food.size_m: the food starts inside a tooth: it is 13 mm thick where the "
            "teeth are 12 mm apart at t = 0 (open the mouth at t = 0, or make the food smaller)");
  s = food_scene();
  s["food"] = {{"shape", "sphere"}, {"radius_m", 0.0065}};
  EXPECT_NE(error_of(s).find("s.json: food.radius_m: the food starts inside a tooth"),
            std::string::npos);
  s = food_scene();
  s["food"]["start"] = "feed";
  s["food"]["feed"] = {{"path",
                        {{{"t_s", 0.0}, {"offset_m", {0.0, 0.0, 0.1}}},
                         {{"t_s", 0.5}, {"offset_m", {0.0, 0.0, 0.05}}}}}};
  EXPECT_EQ(error_of(s),
            "s.json: food.feed.path: the food's chewing position (20 mm, 110 mm in x, z) is not "
            "between the upper and lower teeth: it is outside the mouth");
  s["food"]["feed"]["path"][1]["t_s"] = 0.0;
  EXPECT_EQ(error_of(s),
            "s.json: food.feed.path[1].t_s: must be greater than the previous key's t_s");
  s["food"]["feed"] = {{"path", {{{"t_s", 0.0}, {"offset_m", {0.0, 0.0, 0.1}}}}}};
  EXPECT_EQ(error_of(s), "s.json: food.feed.path: needs at least 2 keys, got 1");
  s["food"].erase("feed");
  EXPECT_EQ(error_of(s), "s.json: food.feed: required key is missing");
  s = food_scene();
  s["food"]["start"] = "right_molars";  // the plates are left of the midline
  EXPECT_EQ(error_of(s), "s.json: food.start: no lower teeth on the right side to chew on");
}

TEST(FoodScene, AMeshFoodIsImportedThroughTheMeshLoader) {
  json s = food_scene();
  s["food"] = {{"shape", "mesh"}, {"mesh", (plate_dir() / "bean.obj").string()}};
  const Scene scene = parse_scene(s.dump(), "s.json");
  ASSERT_TRUE(scene.food);
  const FoodBody body(*scene.food, *scene.jaw);
  // The bean is an 8 x 6 x 8 mm box: its tetrahedra hold exactly its volume.
  EXPECT_NEAR(body.rest_volume_m3(), 0.008 * 0.006 * 0.008, 1e-13);
  EXPECT_GT(body.tetra_count(), 6);
  s["food"]["mesh"] = (plate_dir() / "missing.obj").string();
  EXPECT_NE(error_of(s).find("s.json: food.mesh:"), std::string::npos);
}

// --- a food that blows up ends the run "diverged" ------------------------------------

TEST(FoodHealth, EachRuleNamesTheNodeAndItsLimit) {
  std::vector<Vec3> x(4, Vec3(0.02, 0.0, 0.06)), v(4, Vec3(0.0, -0.2, 0.0));
  const Vec3 site(0.02, 0.0, 0.06);
  EXPECT_FALSE(check_food_health(x, v, 4e-3, site, 0.5));  // fast chewing, deep: still sound
  std::vector<Vec3> bad = x;
  bad[2].y() = std::numeric_limits<double>::quiet_NaN();
  auto d = check_food_health(bad, v, 0.0, site, 0.5);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->reason, "food node 2 is not finite at t = 0.5 s");
  EXPECT_EQ(d->node, 2);
  std::vector<Vec3> fast = v;
  fast[1] = Vec3(0.0, 0.0, -12.5);
  d = check_food_health(x, fast, 0.0, site, 0.25);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->reason,
            "food node 1 moves at 12.5 m/s at t = 0.25 s (limit 10 m/s: the food's explicit update "
            "blew up)");
  std::vector<Vec3> gone = x;
  gone[3] += Vec3(0.0, -0.25, 0.0);
  d = check_food_health(gone, v, 0.0, site, 1.0);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->reason, "food node 3 is 0.25 m from the chewing site at t = 1 s (limit 0.2 m)");
  d = check_food_health(x, v, 6e-3, site, 2.0);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->reason, "food is 6 mm inside a tooth at t = 2 s (limit 5 mm)");
  EXPECT_EQ(d->node, -1);
}

class FoodDivergenceCli : public jawsim::testing::CliTest {};

// A gravity of 10^6 g (validation gives gravity no range) flings the food's nodes
// through the lower plate within a millisecond: the run ends "diverged" (exit 3) with
// the food's reason in summary.json, not a crash or a run that goes on with NaNs.
TEST_F(FoodDivergenceCli, ABlownUpFoodEndsTheRunDivergedWithItsReason) {
  json j = food_scene();
  j["gravity"] = {0.0, -1e7, 0.0};
  const fs::path scene = write_scene("scene.json", j);
  const jawsim::testing::Outcome r =
      jawsim("run '" + scene.string() + "' --out '" + (dir_ / "out").string() + "' --no-render");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  const json s = jawsim::testing::load_json(dir_ / "out" / "summary.json");
  EXPECT_EQ(s["status"], "diverged");
  const std::string reason = s["reason"];
  EXPECT_EQ(reason.rfind("food node ", 0), 0u) << reason;
  EXPECT_LT(s["diverged_at_s"].get<double>(), 0.01);
  EXPECT_TRUE(s.contains("food"));
  EXPECT_NE((r.out + r.err).find("diverged at t = "), std::string::npos) << r.out << r.err;
  // The same scene at 1 g runs to its end.
  j["gravity"] = {0.0, -9.81, 0.0};
  write_scene("scene.json", j);
  EXPECT_EQ(
      jawsim("run '" + scene.string() + "' --out '" + (dir_ / "out").string() + "' --no-render")
          .exit_code,
      0);
}

// --- the bundled scenes on the bundled teeth ---------------------------------------
// Shortened to 1-3 chewing cycles; each runs in a few seconds (the scenes step Bullet at
// 0.1 ms on a coarse tetrahedral mesh, README food section).

struct Recorder final : FrameSink {
  std::vector<JawFrame> jaw;
  std::vector<FoodFrame> food;
  void on_frame(int, const SkinState&) override {}
  void on_jaw(int, const JawFrame& f) override { jaw.push_back(f); }
  void on_food(int, const FoodFrame& f, const FoodBody&) override { food.push_back(f); }
};

Scene bundled(const char* file, int cycles, double torque_Nm = -1.0, int fps = 0) {
  std::ifstream in(kSceneDir + file);
  json j = json::parse(in);
  if (fps > 0) j["fps"] = fps;
  auto& chew = j["jaw"]["motion"]["chew"];
  chew["cycles"] = cycles;
  j["duration_s"] = chew["start_s"].get<double>() + cycles / chew["frequency_hz"].get<double>();
  if (torque_Nm > 0.0) j["jaw"]["servo"]["max_torque_Nm"] = torque_Nm;
  return parse_scene(j.dump(), kSceneDir + file);
}

Vec3 centroid_W(const FoodFrame& f) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : f.surface_W) c += p;
  return c / static_cast<double>(std::max<std::size_t>(1, f.surface_W.size()));
}

// The tongue and the cheek keep the food on the chewing side's occlusal table: at the
// closest approach of every chewing cycle (the frame the jaw is least open in), the
// food touches the upper and the lower teeth, and its centroid, taken into the
// mandible's frame at t = 0, lies within the first
// molar crown's box (FoodBody::table(), from the lower teeth's mesh) from lingual to
// buccal (X) and distal to mesial (Z), and above the crown's lowest point (it has not
// dropped beside the teeth). Returns the cycles checked.
int expect_between_the_molars(const Scene& scene, const Recorder& rec) {
  const ChewSpec& chew = scene.jaw->motion.chew;
  const FoodBody probe(*scene.food, *scene.jaw);
  const Eigen::AlignedBox3d& crown = probe.table().crown_S;
  const Iso3 X_SM0 = scene.jaw->initial_mandible_pose();
  int checked = 0;
  for (int k = 0; k < chew.cycles; ++k) {
    const double t0 = chew.start_s + k / chew.frequency_hz, t1 = t0 + 1.0 / chew.frequency_hz;
    std::size_t best = rec.jaw.size();
    for (std::size_t i = 0; i < rec.jaw.size(); ++i) {
      if (rec.jaw[i].t_s < t0 || rec.jaw[i].t_s >= t1) continue;
      if (best == rec.jaw.size() || rec.jaw[i].q.rot_x_rad < rec.jaw[best].q.rot_x_rad) best = i;
    }
    if (best == rec.jaw.size()) continue;
    ++checked;
    const Iso3 X_SM = mandible_pose_in_skull(scene.jaw->joint, rec.jaw[best].q);
    const Vec3 c = X_SM0 * (X_SM.inverse() * centroid_W(rec.food[best]));
    const double t = rec.jaw[best].t_s;
    EXPECT_GE(c.x(), crown.min().x()) << "cycle " << k << " at " << t << " s: lingual of the molar";
    EXPECT_LE(c.x(), crown.max().x()) << "cycle " << k << " at " << t << " s: buccal of the molar";
    EXPECT_GE(c.z(), crown.min().z()) << "cycle " << k << " at " << t << " s: behind the molar";
    EXPECT_LE(c.z(), crown.max().z()) << "cycle " << k << " at " << t << " s: before the molar";
    EXPECT_GE(c.y(), crown.min().y()) << "cycle " << k << " at " << t << " s: below the crown";
    // Chewed: pressed between the arches, touching the upper and the lower teeth.
    EXPECT_GT(rec.food[best].upper_contact_nodes, 0) << "cycle " << k << " at " << t << " s";
    EXPECT_GT(rec.food[best].lower_contact_nodes, 0) << "cycle " << k << " at " << t << " s";
    std::printf(
        "[ food ] %s cycle %d, closest at %.3f s: centroid %.1f, %.1f mm from the crown's "
        "centre (x, z; half sizes %.1f, %.1f)\n",
        scene.name.c_str(), k, t, 1e3 * (c.x() - crown.center().x()),
        1e3 * (c.z() - crown.center().z()), 0.5e3 * crown.sizes().x(), 0.5e3 * crown.sizes().z());
  }
  return checked;
}

TEST(FoodScenes, CarrotLosesMassAtEveryBreakingStrokeAndBreaksIntoMorePieces) {
  if (!bundled_meshes_exist()) GTEST_SKIP() << "assets/meshes not generated";
  constexpr int kChews = 3;
  const Scene scene = bundled("chew_carrot.json", kChews);
  Recorder rec;
  const SimulationResult r = simulate(scene, &rec);
  ASSERT_TRUE(r.outcome.ok());
  ASSERT_TRUE(r.food);
  ASSERT_EQ(static_cast<int>(rec.food.size()), scene.frame_count());
  const FoodStats& s = *r.food;
  EXPECT_EQ(s.chews, kChews);
  EXPECT_EQ(s.breaking_strokes, kChews);
  EXPECT_NEAR(s.final_mass_kg + s.swallowed_mass_kg, s.initial_mass_kg, 1e-15);
  // Mass only falls, and falls once per breaking stroke; pieces only grow.
  int drops = 0;
  for (std::size_t k = 1; k < rec.food.size(); ++k) {
    EXPECT_LE(rec.food[k].mass_kg, rec.food[k - 1].mass_kg);
    EXPECT_GE(rec.food[k].pieces, rec.food[k - 1].pieces);
    if (rec.food[k].mass_kg < rec.food[k - 1].mass_kg) ++drops;
    EXPECT_LT(rec.food[k].max_penetration_m, 0.5e-3);
  }
  EXPECT_EQ(drops, kChews);
  EXPECT_GT(rec.food.back().pieces, 5);
  // The run's deepest penetration is over every step: at least every frame's.
  double deepest_frame = 0.0;
  for (const FoodFrame& f : rec.food) deepest_frame = std::max(deepest_frame, f.max_penetration_m);
  EXPECT_GT(deepest_frame, 0.0);
  EXPECT_GE(s.max_penetration_m, deepest_frame);
  EXPECT_LT(s.max_penetration_m, 0.5e-3);
  // Wherever the teeth bite, the food has a contact area (area from every touching
  // node's surface around it, not only from whole touching triangles).
  for (const FoodFrame& f : rec.food) {
    if (f.bite_force_N > 1.0) {
      EXPECT_GT(f.contact_area_m2, 0.0) << f.t_s;
    }
  }
  // Not sticky: it separates from the upper teeth as the jaw opens. At each widest
  // opening after a stroke (a local maximum of the opening, past the first closing)
  // no node touches the upper teeth.
  int gapes = 0;
  for (std::size_t k = 1; k + 1 < rec.jaw.size(); ++k) {
    const double q = rec.jaw[k].q.rot_x_rad;
    if (rec.jaw[k].t_s < 0.6 || q < rec.jaw[k - 1].q.rot_x_rad || q < rec.jaw[k + 1].q.rot_x_rad ||
        q < 0.1)
      continue;
    ++gapes;
    EXPECT_EQ(rec.food[k].upper_contact_nodes, 0) << rec.jaw[k].t_s;
    EXPECT_EQ(rec.food[k].stuck_upper_nodes, 0) << rec.jaw[k].t_s;
  }
  EXPECT_GE(gapes, kChews - 1);
  // Chewed on the molars at every stroke.
  EXPECT_EQ(expect_between_the_molars(scene, rec), kChews);
  // Crushing loads within the chewing range of the literature (50-150 N).
  EXPECT_GT(s.peak_bite_force_N, 30.0);
  EXPECT_LT(s.peak_bite_force_N, 200.0);
  std::printf(
      "[ food ] carrot, 3 chews: %.3f g -> %.3f g, %d pieces, peak %.1f N, X50 %.2f mm, "
      "%.2f s wall\n",
      1e3 * s.initial_mass_kg, 1e3 * s.final_mass_kg, s.pieces, s.peak_bite_force_N,
      1e3 * s.median_particle_size_m, r.wall_time_s);
}

TEST(FoodScenes, HardFoodHoldsTheJawUpUntilItBreaks) {
  if (!bundled_meshes_exist()) GTEST_SKIP() << "assets/meshes not generated";
  // Servos too weak to crush the carrot: the teeth never come closer than the food allows.
  Recorder weak;
  ASSERT_TRUE(simulate(bundled("chew_carrot.json", 2, 0.5), &weak).outcome.ok());
  double weak_gap = 1.0;
  for (std::size_t k = 0; k < weak.jaw.size(); ++k) {
    weak_gap = std::min(weak_gap, weak.jaw[k].teeth_gap_m);
    EXPECT_LT(weak.food[k].max_penetration_m, 0.5e-3);
    EXPECT_EQ(weak.food[k].mass_kg, weak.food[0].mass_kg);
  }
  // Strong servos crush it: the teeth close past where the intact food held them.
  Recorder strong;
  ASSERT_TRUE(simulate(bundled("chew_carrot.json", 2), &strong).outcome.ok());
  double strong_gap = 1.0;
  for (const JawFrame& f : strong.jaw) strong_gap = std::min(strong_gap, f.teeth_gap_m);
  EXPECT_GT(weak_gap, 2e-3);
  EXPECT_LT(strong_gap, weak_gap - 1e-3);
  std::printf(
      "[ food ] smallest teeth gap: %.2f mm held by the carrot (0.5 N m), %.2f mm crushing "
      "it (8 N m)\n",
      1e3 * weak_gap, 1e3 * strong_gap);
}

// Gum never breaks: its mass stays within 1 % (exactly constant), chewed twice, never
// penetrated. It is sticky (15 kPa): as the jaw opens after a stroke the gum, stuck to
// the upper and the lower teeth at once, is stretched between them and pulls the jaw
// (a tensile, negative, bite force), then peels off.
TEST(FoodScenes, GumKeepsItsMassSticksToBothArchesAndPullsAsTheJawOpens) {
  if (!bundled_meshes_exist()) GTEST_SKIP() << "assets/meshes not generated";
  // Frames at 200 /s (a Bullet step of 0.1 ms still divides them): the gum peels off
  // within tens of milliseconds as the teeth part.
  const Scene scene = bundled("chew_gum.json", 2, -1.0, 200);
  Recorder rec;
  const SimulationResult r = simulate(scene, &rec);
  ASSERT_TRUE(r.outcome.ok());
  const double weight_N = rec.food[0].mass_kg * 9.81;
  double most_tensile = 0.0;
  int stretched = 0;  // opening frames with the gum stuck to both arches, pulling
  for (std::size_t k = 0; k < rec.food.size(); ++k) {
    const FoodFrame& f = rec.food[k];
    EXPECT_NEAR(f.mass_kg, rec.food[0].mass_kg, 0.01 * rec.food[0].mass_kg);
    EXPECT_LT(f.max_penetration_m, 0.5e-3);
    if (f.bite_force_N > 1.0) {
      EXPECT_GT(f.contact_area_m2, 0.0) << f.t_s;
    }
    most_tensile = std::min(most_tensile, f.bite_force_N);
    const bool opening = k > 0 && rec.jaw[k].teeth_gap_m > rec.jaw[k - 1].teeth_gap_m + 1e-5;
    if (opening && f.stuck_upper_nodes > 0 && f.stuck_lower_nodes > 0 &&
        f.bite_force_N < -4.0 * weight_N)
      ++stretched;
  }
  EXPECT_EQ(r.food->breaking_strokes, 0);
  EXPECT_EQ(r.food->chews, 2);
  EXPECT_EQ(expect_between_the_molars(scene, rec), 2);
  // The pull: at least four times the gum's weight (gravity alone cannot give it), and
  // seen in every step's bite force (summary's peak_pull_N) as in the frames.
  EXPECT_GE(stretched, 2);
  EXPECT_GT(r.food->peak_pull_N, 4.0 * weight_N);
  EXPECT_GE(r.food->peak_pull_N, -most_tensile);
  std::printf(
      "[ food ] gum, 2 chews: peak %.1f N, most tensile frame %.3f N, peak pull %.3f N "
      "(weight %.4f N), %d stretched frames\n",
      r.food->peak_bite_force_N, most_tensile, r.food->peak_pull_N, weight_N, stretched);
}

// Bread (soft, viscous), 2 cycles: chewed on the molars at both strokes, broken a
// little at each (it is pressed past its 14 kPa), never penetrated by more than 0.5 mm.
// On 3 cubes along its edge instead of the scene's 4: 3.3 s instead of 9.4 s, with the
// same chews, breaking strokes and mass after 2 cycles (0.175 g -> 0.161 g, measured
// with both).
TEST(FoodScenes, BreadIsChewedOnTheMolarsAtEveryStroke) {
  if (!bundled_meshes_exist()) GTEST_SKIP() << "assets/meshes not generated";
  std::ifstream in(kSceneDir + std::string("chew_bread.json"));
  json j = json::parse(in);
  j["food"]["columns"] = 3;
  auto& chew = j["jaw"]["motion"]["chew"];
  chew["cycles"] = 2;
  j["duration_s"] = chew["start_s"].get<double>() + 2 / chew["frequency_hz"].get<double>();
  const Scene scene = parse_scene(j.dump(), kSceneDir + "chew_bread.json");
  Recorder rec;
  const SimulationResult r = simulate(scene, &rec);
  ASSERT_TRUE(r.outcome.ok());
  EXPECT_EQ(expect_between_the_molars(scene, rec), 2);
  EXPECT_EQ(r.food->chews, 2);
  EXPECT_EQ(r.food->breaking_strokes, 2);
  EXPECT_LT(r.food->final_mass_kg, r.food->initial_mass_kg);
  EXPECT_LT(r.food->max_penetration_m, 0.5e-3);
  EXPECT_NEAR(r.food->final_mass_kg + r.food->swallowed_mass_kg, r.food->initial_mass_kg, 1e-15);
}

// A bolus gathered after a breaking stroke is laid on the lower teeth, clear of the
// upper ones, once it fits between them. eat_and_chew_face.json starts with the mouth
// closed, so the food's starting centre (mid-gap at t = 0) is in the closed teeth's
// gap: a bolus gathered there (the rule before) went 2.8 mm into the lower molar at
// each gather (1.85 s, 3.47 s, 5.06 s), and the contact took 14 ms to push it out. Rig
// only (the face does not touch the food), through the first gather: every step's
// deepest penetration (the summary's) and every frame's stays below 0.5 mm.
TEST(FoodScenes, AGatheredBolusIsLaidOnTheLowerTeethNotInThem) {
  if (!bundled_meshes_exist()) GTEST_SKIP() << "assets/meshes not generated";
  std::ifstream in(kSceneDir + "eat_and_chew_face.json");
  json j = json::parse(in);
  for (const char* key : {"skin", "integrator", "output"}) j.erase(key);
  j["duration_s"] = 2.1;
  const Scene scene = parse_scene(j.dump(), kSceneDir + "eat_and_chew_face.json");
  Recorder rec;
  const SimulationResult r = simulate(scene, &rec);
  ASSERT_TRUE(r.outcome.ok());
  ASSERT_TRUE(r.food);
  EXPECT_EQ(r.food->breaking_strokes, 1);  // broken once, so gathered once (at 1.85 s)
  EXPECT_TRUE(rec.food.back().present);
  for (const FoodFrame& f : rec.food) EXPECT_LT(f.max_penetration_m, 0.5e-3) << f.t_s;
  EXPECT_LT(r.food->max_penetration_m, 0.5e-3);
  std::printf("[ food ] face scene through its first gather: deepest %.4f mm over the steps\n",
              1e3 * r.food->max_penetration_m);
}

// eat_and_chew_face.json whole, with its skin (head_coarse.glb, BDF2 at a fixed 1/30 s):
// every frame, and the food broken at every one of its 4 chews. Its fixed implicit step
// is the bundled scene most sensitive to the head's geometry (session 14: stopped at
// 0.35 s by the broad landmark pads; session 15: at 6.3 s by an ear placed 15 mm
// lower), and no other test runs its skin past 0.7 s.
TEST(FoodScenes, TheFaceSceneRunsToItsEnd) {
  if (!bundled_meshes_exist()) GTEST_SKIP() << "assets/meshes not generated";
  std::ifstream in(kSceneDir + "eat_and_chew_face.json");
  json j = json::parse(in);
  j["output"] = json::object();
  const Scene scene = parse_scene(j.dump(), kSceneDir + "eat_and_chew_face.json");
  Recorder rec;
  const SimulationResult r = simulate(scene, &rec);
  ASSERT_TRUE(r.outcome.ok()) << r.outcome.reason;
  EXPECT_EQ(static_cast<int>(rec.jaw.size()), scene.frame_count());
  ASSERT_TRUE(r.food);
  EXPECT_EQ(r.food->breaking_strokes, 4);
  EXPECT_LT(r.food->final_mass_kg, r.food->initial_mass_kg);
  std::printf("[ food ] face scene whole: %lld Newton iterations, %lld factorizations\n",
              r.stats.newton_iterations, r.stats.factorizations);
}

// --- the food drawn under the face ---------------------------------------------------

struct FoodPixels {
  int count = 0;
  double x = 0.0, y = 0.0;  // their centroid over the picture's width and height, [0, 1]
};

// Pixels of the food's orange (kFoodRgb, shaded): red, green 35-75 % of red, blue below
// 35 % of it. Skin (blue ~ 0.7 red), lips (~ 0.55), teeth, bone and the dark background
// are none of them.
FoodPixels food_pixels(const render::Image& im) {
  FoodPixels p;
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) {
      const std::uint8_t* c = im.pixel(x, y);
      const double r = c[0], g = c[1], b = c[2];
      if (r > 120 && g > 0.35 * r && g < 0.75 * r && b < 0.35 * r) {
        ++p.count;
        p.x += (x + 0.5) / im.width;
        p.y += (y + 0.5) / im.height;
      }
    }
  }
  if (p.count > 0) p.x /= p.count, p.y /= p.count;
  return p;
}

// eat_and_chew_face.json at 0.7 s: the lips are apart (25 deg gape) and the carrot,
// carried in, is between the arches on its way to the molars. The picture shows it
// through the open mouth (drawn with the teeth, before the skin); the same frame without
// the food has no food-coloured pixel.
TEST(FoodScenes, TheFoodShowsThroughTheOpenMouthOfTheFace) {
  if (!bundled_meshes_exist()) GTEST_SKIP() << "assets/meshes not generated";
  std::ifstream in(kSceneDir + "eat_and_chew_face.json");
  json j = json::parse(in);
  j["duration_s"] = 0.7;
  j["output"]["render_every"] = 21;  // frames 0 and 21 (t = 0.7 s)
  j["output"]["render_width"] = 240;
  j["output"]["render_height"] = 180;
  j["output"].erase("key_frame_s");
  const fs::path out =
      fs::temp_directory_path() / ("jawsim_food_face_" + std::to_string(::getpid()));
  fs::create_directories(out);
  auto frame_at_0_7 = [&](const json& scene, const char* tag) {
    const fs::path dir = out / tag;
    run_scene(parse_scene(scene.dump(), kSceneDir + "eat_and_chew_face.json"), dir);
    return render::read_png(dir / "frames" / "frame_00001.png");
  };
  const FoodPixels with = food_pixels(frame_at_0_7(j, "food"));
  json no_food = j;
  no_food.erase("food");
  const FoodPixels without = food_pixels(frame_at_0_7(no_food, "none"));
  std::error_code ec;
  fs::remove_all(out, ec);
  std::printf("[ food ] under the face at 0.7 s: %d food pixels at (%.2f, %.2f), %d without food\n",
              with.count, with.x, with.y, without.count);
  EXPECT_GE(with.count, 8);  // the 6 x 8 mm piece, about 4 x 4 px at this size
  EXPECT_EQ(without.count, 0);
  // In the mouth: the middle of the picture across, its lower half down.
  EXPECT_GT(with.x, 0.35);
  EXPECT_LT(with.x, 0.65);
  EXPECT_GT(with.y, 0.55);
  EXPECT_LT(with.y, 0.9);
}

TEST(FoodScenes, EatAndChewFeedsTheFoodInAndChewsItDown) {
  if (!bundled_meshes_exist()) GTEST_SKIP() << "assets/meshes not generated";
  const Scene scene = bundled("eat_and_chew.json", 2);
  Recorder rec;
  const SimulationResult r = simulate(scene, &rec);
  ASSERT_TRUE(r.outcome.ok());
  // Carried in: no bite force while the food is on its way (t < 0.9 s).
  for (const FoodFrame& f : rec.food) {
    if (f.t_s < 0.9) {
      EXPECT_EQ(f.bite_force_N, 0.0) << f.t_s;
    }
  }
  // In front of the lips at t = 0 (the path's first key is 70 mm ahead of the site),
  // over the molars (the chewing site) at the end.
  auto centroid = [](const FoodFrame& f) {
    Vec3 c = Vec3::Zero();
    for (const Vec3& p : f.surface_W) c += p;
    return Vec3(c / static_cast<double>(f.surface_W.size()));
  };
  ASSERT_FALSE(rec.food.front().surface_W.empty());
  ASSERT_FALSE(rec.food.back().surface_W.empty());
  const FoodBody probe(*scene.food, *scene.jaw);
  EXPECT_GT(centroid(rec.food.front()).z(), probe.site_S().z() + 0.05);
  EXPECT_NEAR(centroid(rec.food.back()).z(), probe.site_S().z(), 0.005);
  EXPECT_NEAR(centroid(rec.food.back()).x(), probe.site_S().x(), 0.005);
  EXPECT_EQ(r.food->chews, 2);
  EXPECT_LT(r.food->final_mass_kg, r.food->initial_mass_kg);
}

// Swallowed whole after the first breaking stroke (swallow_mass_kg just below the
// carrot's mass): from then on the food is gone, and its frames report no contact
// (they kept the last step's bite force and area, 0.8 N to the end of
// eat_and_chew.json), while the mass bookkeeping holds.
TEST(FoodScenes, ASwallowedBolusTouchesNothing) {
  if (!bundled_meshes_exist()) GTEST_SKIP() << "assets/meshes not generated";
  std::ifstream in(kSceneDir + "eat_and_chew.json");
  json j = json::parse(in);
  j["food"]["swallow_mass_kg"] = 0.39e-3;  // the carrot is 0.3955 g
  j["jaw"]["motion"]["chew"]["cycles"] = 2;
  j["duration_s"] = 1.0 + 2 / 1.57;
  const Scene scene = parse_scene(j.dump(), kSceneDir + "eat_and_chew.json");
  Recorder rec;
  const SimulationResult r = simulate(scene, &rec);
  ASSERT_TRUE(r.outcome.ok());
  EXPECT_EQ(r.food->breaking_strokes, 1);
  EXPECT_EQ(r.food->final_mass_kg, 0.0);
  EXPECT_NEAR(r.food->swallowed_mass_kg, r.food->initial_mass_kg, 1e-15);
  int gone = 0;
  for (const FoodFrame& f : rec.food) {
    if (f.present) continue;
    ++gone;
    EXPECT_EQ(f.bite_force_N, 0.0) << f.t_s;
    EXPECT_EQ(f.contact_area_m2, 0.0) << f.t_s;
    EXPECT_EQ(f.max_penetration_m, 0.0) << f.t_s;
    EXPECT_EQ(f.lower_contact_nodes + f.upper_contact_nodes, 0) << f.t_s;
    EXPECT_EQ(f.mass_kg, 0.0) << f.t_s;
  }
  EXPECT_GT(gone, 10);
}

}  // namespace
}  // namespace jawsim
