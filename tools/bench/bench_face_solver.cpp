// The implicit solvers' linear algebra on the bundled faces (coarse, default, fine, and
// the closed head, range 0 = 3) as chew.json builds them: assembling A = M + gamma D + gamma^2 K at
// gamma = BDF2's for one frame step (2/3 of 1/30 s), factorizing it and one solve, for each linear
// solver (range 1: 0 ldlt, 1 cholmod, 2 cg). Counters: nodes, unknowns, entries of L. Run:
// build/bin/bench_face_solver --benchmark_counters_tabular=true. BM_FaceForces: one net-force
// evaluation of the same faces; BM_FaceAssembleStatic: rest mode's assembly of the exact K.

#include "jawsim/base/install_paths.hpp"
#include "jawsim/lattice/forces.hpp"
#include "jawsim/lattice/newton_matrix.hpp"
#include "jawsim/scene/scene.hpp"

#include <benchmark/benchmark.h>

#include <nlohmann/json.hpp>

#include <fstream>
#include <map>
#include <memory>

namespace {

using namespace jawsim;

const char* const kFaces[] = {"face_coarse.glb", "face.glb", "face_fine.glb", "head.glb"};

// chew.json with its face mesh replaced (loaded once per face and kept).
const Scene& face_scene(int face) {
  static std::map<int, std::unique_ptr<Scene>> cache;
  auto& slot = cache[face];
  if (!slot) {
    const auto path = asset_dir() / "scenes" / "chew.json";
    std::ifstream in(path);
    nlohmann::json doc = nlohmann::json::parse(in);
    doc["skin"]["face"]["mesh"] = std::string("../meshes/") + kFaces[face];
    slot = std::make_unique<Scene>(parse_scene(doc.dump(), path.string()));
  }
  return *slot;
}

struct Fixture {
  Fixture(int face, LinearSolverKind kind)
      : scene(face_scene(face)), A(*scene.skin, kind), bodies{} {
    const double gamma = 2.0 / 3.0 / 30.0;
    A.assemble(bodies, scene.initial.x_W.data(), scene.initial.v_W.data(), 1.0, gamma,
               gamma * gamma);
  }
  void label(benchmark::State& st) {
    st.SetLabel(std::string(kFaces[st.range(0)]) + " " + linear_solver_name(A.kind()));
    st.counters["nodes"] = scene.skin->node_count();
    st.counters["L_entries"] = static_cast<double>(A.factor_nonzeros());
  }
  const Scene& scene;
  NewtonMatrix A;
  AllBodyKinematics bodies;
};

void BM_FaceFactorize(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)), static_cast<LinearSolverKind>(st.range(1)));
  for (auto _ : st) benchmark::DoNotOptimize(f.A.factorize());
  f.label(st);
}

void BM_FaceSolve(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)), static_cast<LinearSolverKind>(st.range(1)));
  f.A.factorize();
  Eigen::VectorXd b = Eigen::VectorXd::Ones(f.A.unknowns()), y = b;
  double cg = 0.0;
  for (auto _ : st) {
    b[0] += 1e-9;  // a new right side each time, so CG's warm start is not the answer
    f.A.solve(b, y);
    cg += f.A.last_cg_iterations();
    benchmark::DoNotOptimize(y.data());
  }
  f.label(st);
  st.counters["cg_iterations"] = benchmark::Counter(cg, benchmark::Counter::kAvgIterations);
}

void BM_FaceAssemble(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)), LinearSolverKind::kCg);
  const double gamma = 2.0 / 3.0 / 30.0;
  for (auto _ : st) {
    f.A.assemble(f.bodies, f.scene.initial.x_W.data(), f.scene.initial.v_W.data(), 1.0, gamma,
                 gamma * gamma);
    benchmark::ClobberMemory();
  }
  f.label(st);
}

// Rest mode's assembly: the exact elastic K alone (A = K, set_clamp(false)) into the
// direct solver's compressed columns, as the static solve does at every iteration.
void BM_FaceAssembleStatic(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)), LinearSolverKind::kCholmod);
  f.A.set_clamp(false);
  for (auto _ : st) {
    f.A.assemble(f.bodies, f.scene.initial.x_W.data(), f.scene.initial.v_W.data(), 0.0, 0.0, 1.0);
    benchmark::ClobberMemory();
  }
  f.label(st);
}

// One iteration of the static solve's trust-region CG (NewtonMatrix::
// minimize_in_trust_region): with P = A factorized here, CG converges in its first
// iteration, so a call is one solve with the factor, one product with A and CG's vector
// updates. Against BM_FaceSolve: what CG adds to the factor's solve.
void BM_FaceTrustRegionIteration(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)), static_cast<LinearSolverKind>(st.range(1)));
  f.A.factorize();
  Eigen::VectorXd b = Eigen::VectorXd::Ones(f.A.unknowns()), p = b;
  TrustRegionRequest request;
  request.radius = 1e30;
  request.max_iterations = 1;
  for (auto _ : st) {
    f.A.minimize_in_trust_region(b, request, p);
    benchmark::DoNotOptimize(p.data());
  }
  f.label(st);
}

// One net-force evaluation (springs, anchors, node damping, gravity): what each Newton
// iteration adds to its solve. The bodies at rest, with chew.json's velocities (zero).
void BM_FaceForces(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)), LinearSolverKind::kCg);
  Eigen::VectorXd force(f.A.unknowns());
  for (auto _ : st) {
    compute_net_forces(*f.scene.skin, f.bodies, f.scene.initial.x_W.data(),
                       f.scene.initial.v_W.data(), force.data());
    benchmark::DoNotOptimize(force.data());
  }
  f.label(st);
  st.counters["anchors"] = static_cast<double>(f.scene.skin->anchors.size());
}

BENCHMARK(BM_FaceAssemble)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FaceAssembleStatic)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FaceForces)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FaceFactorize)->ArgsProduct({{0, 1, 2, 3}, {0, 1, 2}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FaceSolve)->ArgsProduct({{0, 1, 2, 3}, {0, 1, 2}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FaceTrustRegionIteration)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
