// The jaw rig's cost on chew.json's motion (assets/scenes/chew.json, its skin left out):
//   BM_RigBuild       building the rig from imported meshes: Bullet's world and collision
//                     configuration, the 28 tooth hulls, bodies and joint;
//   BM_RigToothHulls  the tooth hulls alone (shrunk_convex_hull on every tooth);
//   BM_RigChew        the rig's 3.2 s of chewing (960 Bullet steps at chew.json's 3.33 ms;
//                     1632 at its former 2 ms), the build excluded;
//   BM_RigTeethGap    one teeth_gap_m() query (once per output frame) at the widest
//                     closing contact.
// CPU time per iteration (this process only: nothing here forks). The README's jaw rig
// section gives the command and the figures.

#include "jawsim/base/install_paths.hpp"
#include "jawsim/rig/convex_support_map.hpp"
#include "jawsim/rig/jaw_rig.hpp"
#include "jawsim/scene/scene.hpp"

#include <benchmark/benchmark.h>

#include <memory>

namespace {

const jawsim::Scene& chew_scene() {
  static const jawsim::Scene scene = [] {
    jawsim::Scene s = jawsim::load_scene(jawsim::asset_dir() / "scenes" / "chew.json");
    return s;
  }();
  return scene;
}

double frame_period_s() {
  return 1.0 / chew_scene().fps;
}

void BM_RigBuild(benchmark::State& state) {
  const jawsim::JawRigSpec& spec = *chew_scene().jaw;
  for (auto _ : state) {
    jawsim::JawRig rig(spec, frame_period_s());
    benchmark::DoNotOptimize(rig.time_s());
  }
}
BENCHMARK(BM_RigBuild)->Unit(benchmark::kMillisecond);

void BM_RigToothHulls(benchmark::State& state) {
  const jawsim::JawGeometry& g = *chew_scene().jaw->geometry;
  const double margin_mm = chew_scene().jaw->bullet.margin_m * 1e3;
  for (auto _ : state) {
    for (const auto* arch : {&g.upper_teeth, &g.lower_teeth}) {
      for (const jawsim::TriangleMesh& tooth : *arch) {
        std::vector<jawsim::Vec3> p_mm(tooth.vertices.size());
        for (std::size_t i = 0; i < p_mm.size(); ++i) p_mm[i] = tooth.vertices[i] * 1e3;
        benchmark::DoNotOptimize(jawsim::shrunk_convex_hull(p_mm, margin_mm).vertices().size());
      }
    }
  }
}
BENCHMARK(BM_RigToothHulls)->Unit(benchmark::kMillisecond);

void BM_RigChew(benchmark::State& state) {
  const jawsim::Scene& scene = chew_scene();
  long long steps = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto rig = std::make_unique<jawsim::JawRig>(*scene.jaw, frame_period_s());
    state.ResumeTiming();
    rig->prepare(scene.duration_s);
    steps = rig->steps();
    state.PauseTiming();
    rig.reset();
    state.ResumeTiming();
  }
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["us_per_step"] = benchmark::Counter(
      static_cast<double>(steps) * static_cast<double>(state.iterations()) * 1e-6,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_RigChew)->Unit(benchmark::kMillisecond);

void BM_RigTeethGap(benchmark::State& state) {
  const jawsim::Scene& scene = chew_scene();
  jawsim::JawRig rig(*scene.jaw, frame_period_s());
  rig.prepare(0.3 + 0.95 / scene.jaw->motion.chew.frequency_hz);  // late in the first cycle
  for (auto _ : state) benchmark::DoNotOptimize(rig.teeth_gap_m());
}
BENCHMARK(BM_RigTeethGap)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
