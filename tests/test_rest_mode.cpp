// Rest mode (the seed's "until springs come to rest") against static equilibria
// that can be written down: a hanging chain, a node following its anchor.

#include "hanging_chain.hpp"
#include "jawsim/run/simulation.hpp"
#include "jawsim/scene/scene.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fstream>
#include <string>
#include <vector>

namespace jawsim {
namespace {

using testing::Recorder;

// The hanging chain (hanging_chain.hpp) in rest mode, relaxed in pseudo-time (the static
// Newton solve has its tests in test_implicit).
nlohmann::json hanging_chain(int n, double mass, double ks, double ka, double rest, double g) {
  nlohmann::json j = testing::hanging_chain_scene(n, mass, ks, ka, rest, g);
  j["rest"] = {{"solver", "relax"},
               {"speed_tol_mps", 1e-10},
               {"force_tol_N", 1e-10},
               {"max_steps_per_frame", 200000}};
  return j;
}

TEST(RestMode, HangingChainReachesItsStaticEquilibrium) {
  const int n = 8;
  const double m = 0.01, k = 20.0, ka = 30.0, L = 0.01, g = 9.81;
  const Scene scene = parse_scene(hanging_chain(n, m, k, ka, L, g).dump(), "chain.json");
  ASSERT_TRUE(scene.rest.enabled);
  Recorder rec;
  const SimulationResult r = simulate(scene, &rec);
  ASSERT_TRUE(r.outcome.ok()) << r.outcome.reason;
  ASSERT_EQ(rec.frames.size(), 2u);
  ASSERT_EQ(rec.rests.size(), 2u);
  EXPECT_TRUE(rec.rests[0].converged);
  EXPECT_GT(rec.rests[0].steps, 10);  // it had to sag into place
  EXPECT_LT(rec.rests[1].steps, 5);   // and was already at rest next frame
  EXPECT_EQ(r.rest_not_converged, 0);
  // Spring i..i+1 carries the weight of the n-1-i nodes below it; the anchor all n.
  double y = -n * m * g / ka;
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(rec.frames[0].x(i).y(), y, 1e-9) << "node " << i;
    EXPECT_NEAR(rec.frames[0].x(i).x(), 0.0, 1e-12);
    y -= L + (n - 1 - i) * m * g / k;
  }
}

// The hanging chain (n nodes, as in HangingChainReachesItsStaticEquilibrium) swung
// `swing_m` sideways at its lowest node, relaxed on the implicit `integrator` at
// tolerances of `tol` (speed and force); returns the run and its frames.
struct SwungChain {
  static constexpr int n = 6;
  static constexpr double m = 0.01, k = 20.0, ka = 30.0, L = 0.01, g = 9.81;
  Recorder rec;
  SimulationResult run(const nlohmann::json& integrator, double swing_m, double tol) {
    nlohmann::json j = hanging_chain(n, m, k, ka, L, g);
    j["integrator"] = integrator;
    j["rest"]["speed_tol_mps"] = tol;
    j["rest"]["force_tol_N"] = tol;
    j["rest"]["max_steps_per_frame"] = 5000;
    for (int i = 1; i < n; ++i) j["skin"]["lattice"]["nodes"][i]["x"][0] = swing_m * i / (n - 1);
    return simulate(parse_scene(j.dump(), "chain.json"), &rec);
  }
};

// Relaxation in pseudo-time with an implicit method keeps the scene's Newton tolerance
// from setting the speed it can reach: a step's Newton iteration that stops within
// newton_tol_m leaves a velocity error of up to newton_tol_m / h, so with the scene's 2 cm
// at 0.05 s the chain, swung 30 mm off the vertical, would crawl at about 2 cm/s forever;
// it must reach its static equilibrium at tolerances of 1e-9.
TEST(RestMode, ImplicitRelaxationReachesEquilibriumWhateverTheNewtonTolerance) {
  SwungChain chain;
  const SimulationResult r =
      chain.run({{"method", "bdf2"}, {"dt_s", 0.05}, {"newton_tol_m", 0.02}}, 0.03, 1e-9);
  ASSERT_TRUE(r.outcome.ok()) << r.outcome.reason;
  ASSERT_FALSE(chain.rec.rests.empty());
  const RelaxResult& first = chain.rec.rests[0];
  EXPECT_TRUE(first.converged) << first.steps << " steps, " << first.max_speed_mps << " m/s";
  EXPECT_EQ(r.rest_not_converged, 0);
  const int n = SwungChain::n;
  double y = -n * SwungChain::m * SwungChain::g / SwungChain::ka;
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(chain.rec.frames[0].x(i).y(), y, 1e-8) << "node " << i;
    EXPECT_NEAR(chain.rec.frames[0].x(i).x(), 0.0, 1e-8) << "node " << i;
    y -= SwungChain::L + (n - 1 - i) * SwungChain::m * SwungChain::g / SwungChain::k;
  }
}

// Only the end point of a relaxation matters, so a pseudo-time step whose Newton
// iteration fails is retried at a smaller step instead of ending the run: with two Newton
// iterations allowed, a step of 0.05 s from a chain swung 60 mm sideways cannot converge,
// smaller ones can.
TEST(RestMode, ImplicitRelaxationRetriesAFailedStepSmaller) {
  SwungChain chain;
  const SimulationResult r = chain.run(
      {{"method", "backward_euler"}, {"dt_s", 0.05}, {"newton_max_iterations", 2}}, 0.06, 1e-8);
  ASSERT_TRUE(r.outcome.ok()) << r.outcome.reason;
  EXPECT_EQ(r.rest_not_converged, 0);
  EXPECT_NEAR(chain.rec.frames[0].x(SwungChain::n - 1).x(), 0.0, 1e-7);
}

TEST(RestMode, ReportsFramesThatDidNotConverge) {
  nlohmann::json j = hanging_chain(5, 0.01, 20.0, 30.0, 0.01, 9.81);
  j["rest"]["max_steps_per_frame"] = 5;
  const Scene scene = parse_scene(j.dump(), "chain.json");
  Recorder rec;
  const SimulationResult r = simulate(scene, &rec);
  ASSERT_TRUE(r.outcome.ok());
  EXPECT_EQ(r.rest_not_converged, scene.frame_count());
  for (const RelaxResult& rr : rec.rests) {
    EXPECT_FALSE(rr.converged);
    EXPECT_EQ(rr.steps, 5);
    EXPECT_GT(rr.max_force_N, 1e-10);
  }
}

TEST(RestMode, NodeFollowsItsMovingAnchorFrameByFrame) {
  const double m = 0.02, ka = 40.0, g = 9.81, A = 0.005, f = 2.0;
  const nlohmann::json j = {
      {"duration_s", 0.5},
      {"fps", 20},
      {"gravity", {0.0, -g, 0.0}},
      {"integrator", {{"method", "rk4"}, {"adaptive", true}, {"rtol", 1e-8}, {"atol_m", 1e-12}}},
      {"rest", {{"speed_tol_mps", 1e-9}, {"force_tol_N", 1e-9}}},
      {"kinematic_motion",
       {{"body", "mandible"}, {"translation_m", {0.0, 0.0, A}}, {"frequency_hz", f}}},
      {"skin",
       {{"lattice",
         {{"nodes", {{{"x", {0.0, 0.0, 0.0}}, {"mass_kg", m}}}},
          {"anchors", {{{"node", 0}, {"body", "mandible"}, {"point", {0, 0, 0}}, {"ks", ka}}}},
          {"node_damping", 0.5}}}}}};
  const Scene scene = parse_scene(j.dump(), "follow.json");
  Recorder rec;
  ASSERT_TRUE(simulate(scene, &rec).outcome.ok());
  ASSERT_EQ(static_cast<int>(rec.frames.size()), scene.frame_count());
  for (const SkinState& s : rec.frames) {
    EXPECT_NEAR(s.x(0).z(), A * std::sin(2 * M_PI * f * s.t_s), 1e-10) << "t " << s.t_s;
    EXPECT_NEAR(s.x(0).y(), -m * g / ka, 1e-10);
  }
}

// The static Newton solve on eat.json's closed head (skin-bone contact, neck frames)
// through the opening, to 0.75 s: every frame reaches the force tolerance within the
// iteration limit. It failed at 0.7 s while an old factorization's full step that lowered
// the force but raised the energy was dropped and then recomputed, unchanged, until the
// limit (27 of the frame's 50 iterations).
//
// And it does so on few factorizations. Through the opening the neck's edge and the
// lower lip lie in flat valleys of the energy near buckling, where every positive
// definite K gives a step that lowers the energy while the largest force stays flat:
// an old K's such steps are taken (slow descent, solve_static), one solve each. Before
// that, each was dropped for a new K: 97 factorizations to 0.75 s (46 after; 51 on session
// 15's final head, eyes and ears changed).
TEST(RestMode, NewtonConvergesEveryFrameOfEatJsonsOpening) {
  std::ifstream in(std::string(JAWSIM_SOURCE_ASSETS) + "/scenes/eat.json");
  nlohmann::json j = nlohmann::json::parse(in);
  j["duration_s"] = 0.75;
  j["rest"] = {{"solver", "newton"}, {"force_tol_N", 1e-4}};
  j["output"] = nlohmann::json::object();
  const Scene scene =
      parse_scene(j.dump(), std::string(JAWSIM_SOURCE_ASSETS) + "/scenes/eat_rest.json");
  Recorder rec;
  const SimulationResult r = simulate(scene, &rec);
  ASSERT_TRUE(r.outcome.ok()) << r.outcome.reason;
  ASSERT_EQ(static_cast<int>(rec.rests.size()), scene.frame_count());
  EXPECT_EQ(r.rest_not_converged, 0);
  for (std::size_t k = 0; k < rec.rests.size(); ++k) {
    EXPECT_TRUE(rec.rests[k].converged) << "frame " << k << ": " << rec.rests[k].steps
                                        << " iterations, " << rec.rests[k].max_force_N << " N";
  }
  EXPECT_LE(r.stats.factorizations, 70) << r.stats.newton_iterations << " iterations";
}

}  // namespace
}  // namespace jawsim
