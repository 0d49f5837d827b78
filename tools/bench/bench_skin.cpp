// Throughput of the lattice core: spring forces (springs per second) and one step of
// each method, on grid lattices of about 1k, 10k and 100k nodes (the same builder
// the scenes and tests use). Run: build/tools/bench/bench_skin
//   --benchmark_counters_tabular=true

#include "jawsim/lattice/forces.hpp"
#include "jawsim/lattice/integrator.hpp"
#include "jawsim/lattice/lattice_builders.hpp"
#include "jawsim/lattice/newton_matrix.hpp"

#include <benchmark/benchmark.h>

#include <cmath>

namespace {

using namespace jawsim;

// A skin-like sheet: neighbour and shear springs (about 4 per node), every node
// anchored to the skull or mandible, slightly stretched so no spring sits at rest.
struct Sheet {
  explicit Sheet(int nodes) {
    GridLatticeSpec g;
    g.nx = g.ny = static_cast<int>(std::lround(std::sqrt(static_cast<double>(nodes))));
    g.spacing_m = 0.003;
    g.mass_kg = 1e-4;
    g.ks = 20.0;
    g.kd = 1e-3;
    g.anchor_ks = 5.0;
    g.anchor_kd = 1e-3;
    g.anchor_depth_m = 0.006;
    g.split_y_m = 0.5 * g.ny * g.spacing_m;
    g.node_damping = 0.01;
    model = make_grid_lattice(g, &state);
    for (int i = 0; i < state.node_count(); ++i) {
      state.x(i) *= 1.01;
      state.v(i) = Eigen::Vector3d(0.01, -0.02, 0.005);
    }
  }
  SkinModel model;
  SkinState state;
};

using SpringLoop = void (*)(const SkinModel&, const double*, const double*, double*);

// Times one pass of `loop` over a sheet's springs: springs per second and ns per spring.
void time_spring_loop(benchmark::State& st, SpringLoop loop) {
  const Sheet sheet(static_cast<int>(st.range(0)));
  Eigen::VectorXd f = Eigen::VectorXd::Zero(sheet.state.x_W.size());
  for (auto _ : st) {
    loop(sheet.model, sheet.state.x_W.data(), sheet.state.v_W.data(), f.data());
    benchmark::DoNotOptimize(f.data());
    benchmark::ClobberMemory();
  }
  const double springs = sheet.model.spring_count();
  st.counters["nodes"] = sheet.model.node_count();
  st.counters["springs"] = springs;
  st.counters["springs_per_s"] =
      benchmark::Counter(springs, benchmark::Counter::kIsIterationInvariantRate);
  st.counters["ns_per_spring"] = benchmark::Counter(
      springs * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// The yardstick of shared/reference/numerics.md: a plain scalar loop over the same
// springs (Hookean force plus dashpot, scatter to both nodes), written out here so that
// add_spring_forces can be compared with it in one run on one machine.
void plain_scalar_spring_loop(const SkinModel& m, const double* x, const double* v, double* f) {
  for (const Spring& s : m.springs) {
    double l[3], w[3];
    for (int d = 0; d < 3; ++d) {
      l[d] = x[3 * s.a + d] - x[3 * s.b + d];
      w[d] = v[3 * s.a + d] - v[3 * s.b + d];
    }
    const double len = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
    if (!(len > 0.0)) continue;
    const double along = (l[0] * w[0] + l[1] * w[1] + l[2] * w[2]) / len;
    const double c = -(s.ks * (len - s.rest_m) + s.kd * along) / len;
    for (int d = 0; d < 3; ++d) {
      f[3 * s.a + d] += c * l[d];
      f[3 * s.b + d] -= c * l[d];
    }
  }
}

void BM_SpringForces(benchmark::State& st) {
  time_spring_loop(st, add_spring_forces);
}

void BM_PlainScalarSpringLoop(benchmark::State& st) {
  time_spring_loop(st, plain_scalar_spring_loop);
}

void BM_NetForces(benchmark::State& st) {
  const Sheet sheet(static_cast<int>(st.range(0)));
  Eigen::VectorXd f(sheet.state.x_W.size());
  AllBodyKinematics bodies;
  SinusoidalMotionSpec spec;
  spec.amplitude_rad = 0.2;
  SinusoidalMotion(spec).kinematics(0.1, bodies);
  for (auto _ : st) {
    compute_net_forces(sheet.model, bodies, sheet.state.x_W.data(), sheet.state.v_W.data(),
                       f.data());
    benchmark::DoNotOptimize(f.data());
    benchmark::ClobberMemory();
  }
  st.counters["nodes"] = sheet.model.node_count();
  st.counters["springs+anchors"] = sheet.model.spring_count() + sheet.model.anchor_count();
}

// One fixed step of a method (range 1: 0 Euler, 1 midpoint, 2 RK4).
void BM_Step(benchmark::State& st) {
  Sheet sheet(static_cast<int>(st.range(0)));
  IntegratorConfig c;
  c.method = static_cast<Method>(st.range(1));
  c.dt_s = 1e-5;
  Integrator integ(sheet.model, c);
  integ.reset(sheet.state);
  SinusoidalMotionSpec spec;
  spec.amplitude_rad = 0.2;
  const SinusoidalMotion motion(spec);
  for (auto _ : st) {
    integ.advance_to(sheet.state, motion, sheet.state.t_s + c.dt_s);
    benchmark::DoNotOptimize(sheet.state.x_W.data());
  }
  st.SetLabel(method_name(c.method));
  st.counters["nodes"] = sheet.model.node_count();
  st.counters["node_steps_per_s"] =
      benchmark::Counter(sheet.model.node_count(), benchmark::Counter::kIsIterationInvariantRate);
}

// The parts of one implicit step's Newton iteration at h = 1/30 s (range 1: 0 ldlt,
// 1 cholmod, 2 cg): assembling A = M + h D + h^2 K, factorizing it, one solve.
void BM_NewtonAssemble(benchmark::State& st) {
  const Sheet sheet(static_cast<int>(st.range(0)));
  NewtonMatrix A(sheet.model, LinearSolverKind::kLdlt);
  const AllBodyKinematics bodies{};
  const double h = 1.0 / 30.0;
  for (auto _ : st) {
    A.assemble(bodies, sheet.state.x_W.data(), sheet.state.v_W.data(), 1.0, h, h * h);
    benchmark::ClobberMemory();
  }
  st.counters["nodes"] = sheet.model.node_count();
}

void BM_NewtonFactorize(benchmark::State& st) {
  const Sheet sheet(static_cast<int>(st.range(0)));
  const auto kind = static_cast<LinearSolverKind>(st.range(1));
  NewtonMatrix A(sheet.model, kind);
  const AllBodyKinematics bodies{};
  const double h = 1.0 / 30.0;
  A.assemble(bodies, sheet.state.x_W.data(), sheet.state.v_W.data(), 1.0, h, h * h);
  for (auto _ : st) benchmark::DoNotOptimize(A.factorize());
  st.SetLabel(linear_solver_name(kind));
  st.counters["nodes"] = sheet.model.node_count();
}

void BM_NewtonSolve(benchmark::State& st) {
  const Sheet sheet(static_cast<int>(st.range(0)));
  const auto kind = static_cast<LinearSolverKind>(st.range(1));
  NewtonMatrix A(sheet.model, kind);
  const AllBodyKinematics bodies{};
  const double h = 1.0 / 30.0;
  A.assemble(bodies, sheet.state.x_W.data(), sheet.state.v_W.data(), 1.0, h, h * h);
  A.factorize();
  Eigen::VectorXd b = sheet.state.v_W, y = Eigen::VectorXd::Zero(b.size());
  double cg = 0.0;
  for (auto _ : st) {
    b[0] += 1e-9;  // a new right side each time, so CG's warm start is not the answer
    A.solve(b, y);
    cg += A.last_cg_iterations();
    benchmark::DoNotOptimize(y.data());
  }
  st.SetLabel(linear_solver_name(kind));
  st.counters["nodes"] = sheet.model.node_count();
  st.counters["cg_iterations"] = benchmark::Counter(cg, benchmark::Counter::kAvgIterations);
}

// One whole backward Euler step of h = 1/30 s on the moving sheet: Newton iterations to
// newton_tol_m, with assembly and factorization when the reuse rule asks for them
// (factor_per_step says how often). The lower half swings 0.05 rad about the sheet's
// edge: the sheet has no blended parting band, so a larger swing tears it at the split
// (at 0.2 rad the springs across it stretch threefold and Newton fails within a second).
void BM_ImplicitStep(benchmark::State& st) {
  Sheet sheet(static_cast<int>(st.range(0)));
  IntegratorConfig c;
  c.method = Method::kBackwardEuler;
  c.linear_solver = static_cast<LinearSolverKind>(st.range(1));
  c.dt_s = 1.0 / 30.0;
  c.newton_tol_m = 3e-5;  // chew.json's and eat.json's Newton settings
  c.newton_max_iterations = 30;
  Integrator integ(sheet.model, c);
  integ.reset(sheet.state);
  SinusoidalMotionSpec spec;
  spec.amplitude_rad = 0.05;
  const SinusoidalMotion motion(spec);
  integ.advance_to(sheet.state, motion, c.dt_s);  // first step: workspace sized
  const StepStats before = integ.stats();
  for (auto _ : st) {
    const AdvanceResult r = integ.advance_to(sheet.state, motion, sheet.state.t_s + c.dt_s);
    if (!r.ok()) {
      st.SkipWithError(("the implicit step failed: " + r.reason).c_str());
      break;
    }
    benchmark::DoNotOptimize(sheet.state.x_W.data());
  }
  const StepStats& after = integ.stats();
  const double steps = static_cast<double>(after.steps_accepted - before.steps_accepted);
  st.SetLabel(linear_solver_name(c.linear_solver));
  st.counters["nodes"] = sheet.model.node_count();
  st.counters["newton_per_step"] = (after.newton_iterations - before.newton_iterations) / steps;
  st.counters["factor_per_step"] = (after.factorizations - before.factorizations) / steps;
}

BENCHMARK(BM_NewtonAssemble)->Arg(1024)->Arg(10000)->Arg(100489)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NewtonFactorize)
    ->ArgsProduct({{1024, 10000, 100489}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NewtonSolve)
    ->ArgsProduct({{1024, 10000, 100489}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ImplicitStep)
    ->ArgsProduct({{1024, 10000, 100489}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SpringForces)->Arg(1024)->Arg(10000)->Arg(100489)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PlainScalarSpringLoop)
    ->Arg(1024)
    ->Arg(10000)
    ->Arg(100489)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NetForces)->Arg(1024)->Arg(10000)->Arg(100489)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Step)->ArgsProduct({{1024, 10000, 100489}, {0, 1, 2}})->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
