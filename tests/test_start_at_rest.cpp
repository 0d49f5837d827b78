// `start_at_rest`: a run that starts from rest (the jaw settled on its t = 0 targets,
// the skin in its static equilibrium) instead of from the meshes' pose. Checked against
// what rest means: the analytic sag of a hanging chain, a state that then does not move,
// a jaw that does not snap shut in its first frame, and a failure that is reported.

#include "hanging_chain.hpp"
#include "jawsim/base/errors.hpp"
#include "jawsim/run/simulation.hpp"
#include "jawsim/scene/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace jawsim {
namespace {

using testing::Recorder;

// The hanging chain laid out at its rest lengths (hanging_chain.hpp), 0.2 s on RK4 at
// 1 ms, no rest mode: only start_at_rest can make it start sagged.
nlohmann::json hanging_chain(int n, double m, double ks, double ka, double L, double g) {
  nlohmann::json j = testing::hanging_chain_scene(n, m, ks, ka, L, g);
  j["duration_s"] = 0.2;
  j["integrator"]["dt_s"] = 1e-3;
  j["start_at_rest"] = true;
  return j;
}

constexpr int kN = 6;
constexpr double kM = 0.01, kKs = 20.0, kKa = 30.0, kL = 0.01, kG = 9.81;

TEST(StartAtRest, TheChainStartsAtItsAnalyticSag) {
  const Scene scene = parse_scene(hanging_chain(kN, kM, kKs, kKa, kL, kG).dump(), "chain.json");
  ASSERT_TRUE(scene.start_at_rest);
  Recorder rec;
  const SimulationResult r = simulate(scene, &rec);
  ASSERT_TRUE(r.outcome.ok()) << r.outcome.reason;
  ASSERT_TRUE(r.start_rest && r.start_rest->converged);
  ASSERT_FALSE(rec.frames.empty());
  // Spring i..i+1 carries the weight of the n-1-i nodes below it, the anchor all n.
  // The static solve stops below kStartForceTolN per node: within that over ks per node.
  const double tol = kStartForceTolN / kKs * kN;
  double y = -kN * kM * kG / kKa;
  for (int i = 0; i < kN; ++i) {
    EXPECT_NEAR(rec.frames[0].x(i).y(), y, tol) << "node " << i;
    EXPECT_EQ(rec.frames[0].v(i).norm(), 0.0) << "node " << i;
    y -= kL + (kN - 1 - i) * kM * kG / kKs;
  }
}

TEST(StartAtRest, AChainStartedAtRestStaysThere) {
  nlohmann::json j = hanging_chain(kN, kM, kKs, kKa, kL, kG);
  double moved_at_rest = 0.0, moved_from_mesh = 0.0;
  for (bool at_rest : {true, false}) {
    j["start_at_rest"] = at_rest;
    Recorder rec;
    const SimulationResult r = simulate(parse_scene(j.dump(), "chain.json"), &rec);
    ASSERT_TRUE(r.outcome.ok()) << r.outcome.reason;
    EXPECT_EQ(r.start_rest.has_value(), at_rest);
    double moved = 0.0;
    for (const SkinState& s : rec.frames) {
      for (int i = 0; i < kN; ++i) moved = std::max(moved, (s.x(i) - rec.frames[0].x(i)).norm());
    }
    (at_rest ? moved_at_rest : moved_from_mesh) = moved;
  }
  // From the meshes' layout the chain falls into its sag (centimetres); from rest it
  // moves only by what the static solve's force tolerance leaves over the softest
  // spring, per node at most.
  EXPECT_GT(moved_from_mesh, 1e-2);
  EXPECT_LT(moved_at_rest, kStartForceTolN / kKs * kN);
}

TEST(StartAtRest, AChainWithoutAnEquilibriumIsReportedNotRun) {
  nlohmann::json j = hanging_chain(2, kM, kKs, kKa, kL, kG);
  j["skin"]["lattice"]["anchors"] = nlohmann::json::array();  // nothing holds it up
  Recorder rec;
  const SimulationResult r = simulate(parse_scene(j.dump(), "chain.json"), &rec);
  EXPECT_EQ(r.outcome.status, RunStatus::kDiverged);
  EXPECT_NE(r.outcome.reason.find("start_at_rest: the skin's static solve at t = 0 did not "
                                  "converge"),
            std::string::npos)
      << r.outcome.reason;
  EXPECT_TRUE(rec.frames.empty());
}

TEST(StartAtRest, RefusesAValueThatIsNotABoolean) {
  nlohmann::json j = hanging_chain(2, kM, kKs, kKa, kL, kG);
  j["start_at_rest"] = 1;
  try {
    parse_scene(j.dump(), "chain.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "chain.json: start_at_rest: expected true or false, got a number");
  }
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The bundled rig: at its meshes' pose the teeth stand 0.25 mm apart and the servos'
// closing target (closed_deg -1) shuts them within a few ms. Settled, frame 0 is the
// closed jaw and nothing moves before the chewing starts at 0.3 s.
TEST(StartAtRest, TheJawIsClosedAtTimeZeroAndDoesNotSnapShut) {
  const std::string dir = std::string(JAWSIM_SOURCE_ASSETS) + "/scenes/";
  nlohmann::json j = nlohmann::json::parse(read_file(dir + "jaw_chew.json"));
  j["duration_s"] = 0.25;
  double first_frame_turn[2] = {0, 0}, gap0[2] = {0, 0};
  for (bool at_rest : {true, false}) {
    j["start_at_rest"] = at_rest;
    const Scene scene = parse_scene(j.dump(), dir + "jaw_chew_rest.json");
    EXPECT_EQ(scene.jaw->settle_s, at_rest ? kStartSettleS : 0.0);
    Recorder rec;
    const SimulationResult r = simulate(scene, &rec);
    ASSERT_TRUE(r.outcome.ok()) << r.outcome.reason;
    ASSERT_GE(rec.jaw.size(), 10u);
    double turn = 0.0;
    for (const JawFrame& f : rec.jaw)
      turn = std::max(turn, std::abs(f.q.rot_x_rad - rec.jaw[0].q.rot_x_rad));
    first_frame_turn[at_rest] = turn;
    gap0[at_rest] = rec.jaw[0].teeth_gap_m;
  }
  EXPECT_GT(first_frame_turn[false], 1e-3);  // the snap: about 0.2 degrees
  EXPECT_LT(first_frame_turn[true], 1e-4);   // settled: the servo holds the teeth
  EXPECT_GT(gap0[false], 1e-4);              // 0.25 mm apart at the meshes' pose
  EXPECT_LT(std::abs(gap0[true]), 1e-5);     // in contact once settled
}

// The default face's start at rest: from its unloaded mesh under gravity and its
// anchors, the exact K stays strongly indefinite along a long path, where the static
// solve's trust region alone ran out of its 50 iterations at 2e-3 N (found by the study's
// scaling part, which then skipped the face as diverged); its line-searched fallback
// must bring it to the force tolerance within them.
TEST(StartAtRest, TheDefaultFaceReachesItsEquilibrium) {
  const std::string dir = std::string(JAWSIM_SOURCE_ASSETS) + "/scenes/";
  nlohmann::json j = nlohmann::json::parse(read_file(dir + "chew.json"));
  j["skin"]["face"]["mesh"] = "../meshes/face.glb";
  j["duration_s"] = 1.0 / 30.0;
  const Scene scene = parse_scene(j.dump(), dir + "chew_face_rest.json");
  Recorder rec;
  const SimulationResult r = simulate(scene, &rec);
  ASSERT_TRUE(r.outcome.ok()) << r.outcome.reason;
}

}  // namespace
}  // namespace jawsim
