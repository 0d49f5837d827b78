#pragma once
// A hanging chain, the static equilibrium tests' analytic case, and a sink that keeps
// what a run hands it (test_rest_mode, test_start_at_rest).

#include "jawsim/run/simulation.hpp"

#include <nlohmann/json.hpp>
#include <vector>

namespace jawsim::testing {

/// Keeps every frame, rest-mode result and jaw frame of a run.
struct Recorder final : FrameSink {
  std::vector<SkinState> frames;
  std::vector<RelaxResult> rests;
  std::vector<JawFrame> jaw;
  void on_frame(int, const SkinState& s) override { frames.push_back(s); }
  void on_rest(int, const RelaxResult& r) override { rests.push_back(r); }
  void on_jaw(int, const JawFrame& f) override { jaw.push_back(f); }
};

/// The `skin.lattice` of a vertical chain of n nodes of mass m (kg), springs ks (N/m)
/// of rest length L (m), laid out at its rest lengths (not sagged), hanging from a
/// zero-rest anchor ka (N/m) on the world at the origin; node damping 0.05 N s/m.
/// Spring i..i+1 carries the weight of the n-1-i nodes below it, the anchor all n.
inline nlohmann::json hanging_chain_lattice(int n, double m, double ks, double ka, double L) {
  nlohmann::json nodes = nlohmann::json::array(), springs = nlohmann::json::array();
  for (int i = 0; i < n; ++i) {
    nodes.push_back({{"x", {0.0, -L * i, 0.0}}, {"mass_kg", m}});
    if (i + 1 < n) springs.push_back({{"a", i}, {"b", i + 1}, {"ks", ks}, {"rest_m", L}});
  }
  return {{"nodes", nodes},
          {"springs", springs},
          {"anchors",
           {{{"node", 0}, {"body", "world"}, {"point", {0, 0, 0}}, {"ks", ka}, {"rest_m", 0.0}}}},
          {"node_damping", 0.05}};
}

/// A scene of that chain under gravity g (m/s^2), 0.1 s at 10 frames per second on RK4
/// at 2 ms.
inline nlohmann::json hanging_chain_scene(int n, double m, double ks, double ka, double L,
                                          double g) {
  return {{"duration_s", 0.1},
          {"fps", 10},
          {"gravity", {0.0, -g, 0.0}},
          {"integrator", {{"method", "rk4"}, {"dt_s", 2e-3}}},
          {"skin", {{"lattice", hanging_chain_lattice(n, m, ks, ka, L)}}}};
}

}  // namespace jawsim::testing
