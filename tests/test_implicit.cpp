// The implicit methods (backward Euler, BDF2), their Newton matrix and the static
// Newton solve, each against an independent truth: the damped oscillator's analytic
// solution, the methods' stability functions, finite differences of the force law,
// a hanging chain's analytic extension.

#include "jawsim/lattice/anchor_transport.hpp"
#include "jawsim/lattice/forces.hpp"
#include "jawsim/lattice/integrator.hpp"
#include "jawsim/lattice/lattice_builders.hpp"
#include "jawsim/lattice/newton_matrix.hpp"
#include "jawsim/lattice/secant_history.hpp"
#include "jawsim/lattice/spring_jacobian.hpp"

#include "test_support.hpp"

#include <gtest/gtest.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <filesystem>
#include <random>

namespace jawsim {
namespace {

// L-BFGS pairs on top of a factorization (secant_history.hpp), against BFGS's defining
// properties on a random SPD matrix A with pairs y = A s: no pairs leaves H0; the model
// maps the newest y to its s (the secant condition); it stays SPD; a pair without
// positive curvature is refused; the oldest pair goes beyond capacity.
TEST(SecantHistory, MeetsTheSecantConditionAndStaysPositiveDefinite) {
  const int n = 12;
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd G(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) G(i, j) = normal(rng);
  const Eigen::MatrixXd A = G * G.transpose() + n * Eigen::MatrixXd::Identity(n, n);
  const Eigen::VectorXd h0_diag = A.diagonal().cwiseInverse();  // H0: Jacobi
  int h0_solves = 0;
  auto solve_h0 = [&](const Eigen::VectorXd& in, Eigen::VectorXd& out) {
    ++h0_solves;
    out = h0_diag.cwiseProduct(in);
    return true;
  };
  auto random_vector = [&]() {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = normal(rng);
    return v;
  };
  SecantHistory history(4, n);
  Eigen::VectorXd work(n);
  Eigen::VectorXd q = random_vector();
  Eigen::VectorXd hq = q;
  ASSERT_TRUE(history.apply(hq, work, solve_h0));
  EXPECT_LT((hq - h0_diag.cwiseProduct(q)).norm(), 1e-14 * q.norm());  // no pairs: H0
  for (int k = 1; k <= 6; ++k) {
    const Eigen::VectorXd s = random_vector();
    const Eigen::VectorXd y = A * s;
    ASSERT_TRUE(history.push(s, y));
    EXPECT_EQ(history.size(), std::min(k, 4));
    Eigen::VectorXd hy = y;
    ASSERT_TRUE(history.apply(hy, work, solve_h0));
    EXPECT_LT((hy - s).norm(), 1e-10 * s.norm()) << "secant condition, pair " << k;
    // SPD: the model's quadratic form is positive on random vectors.
    Eigen::MatrixXd H(n, n);
    for (int j = 0; j < n; ++j) {
      Eigen::VectorXd e = Eigen::VectorXd::Unit(n, j);
      ASSERT_TRUE(history.apply(e, work, solve_h0));
      H.col(j) = e;
    }
    EXPECT_LT((H - H.transpose()).norm(), 1e-10 * H.norm());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (H + H.transpose()))
                  .eigenvalues()
                  .minCoeff(),
              0.0);
  }
  const Eigen::VectorXd s = random_vector();
  EXPECT_FALSE(history.push(s, -A * s));  // negative curvature: refused
  EXPECT_EQ(history.size(), 4);
  history.clear();
  EXPECT_EQ(history.size(), 0);
  EXPECT_GT(h0_solves, 0);
}

// One node of mass m on a zero-rest anchor of stiffness ks at the origin, node damping c.
SkinModel oscillator(double m, double ks, double c) {
  SkinModel model;
  model.mass_kg = {m};
  Anchor a;
  a.node = 0;
  a.ks = ks;
  model.anchors = {a};
  model.node_damping = c;
  finalize_skin_model(model);
  return model;
}

SkinState state_at(double x0, double v0) {
  SkinState s;
  s.x_W = Eigen::Vector3d(x0, 0, 0);
  s.v_W = Eigen::Vector3d(v0, 0, 0);
  return s;
}

// x(t) of m x'' + c x' + k x = 0, x(0) = x0, x'(0) = 0 (underdamped).
double damped_exact(double m, double k, double c, double x0, double t) {
  const double zeta_w = c / (2 * m);
  const double wd = std::sqrt(k / m - zeta_w * zeta_w);
  return x0 * std::exp(-zeta_w * t) * (std::cos(wd * t) + zeta_w / wd * std::sin(wd * t));
}

IntegratorConfig implicit_config(Method method, double dt, bool adaptive = false) {
  IntegratorConfig c;
  c.method = method;
  c.dt_s = dt;
  c.adaptive = adaptive;
  c.newton_tol_m = 1e-15;
  c.dt_max_s = 0.1;
  return c;
}

double oscillator_error(Method method, double h) {
  const double m = 1.0, k = 100.0, c = 0.5, x0 = 0.01;
  const SkinModel model = oscillator(m, k, c);
  Integrator integ(model, implicit_config(method, h));
  SkinState s = state_at(x0, 0.0);
  integ.reset(s);
  const StaticBodies bodies;
  EXPECT_TRUE(integ.advance_to(s, bodies, 1.0).ok());
  return std::abs(s.x_W[0] - damped_exact(m, k, c, x0, 1.0));
}

double fitted_order(Method method) {
  std::vector<double> lh, le;
  for (double h : {1e-3, 2e-3, 4e-3, 8e-3}) {
    lh.push_back(std::log(h));
    le.push_back(std::log(oscillator_error(method, h)));
  }
  // Least-squares slope.
  const double n = static_cast<double>(lh.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < lh.size(); ++i) {
    sx += lh[i];
    sy += le[i];
    sxx += lh[i] * lh[i];
    sxy += lh[i] * le[i];
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

TEST(Implicit, OrdersOnTheDampedOscillator) {
  EXPECT_NEAR(fitted_order(Method::kBackwardEuler), 1.0, 0.25);
  EXPECT_NEAR(fitted_order(Method::kBdf2), 2.0, 0.25);
}

// With error-per-step control the global error scales as tol^(p / (p + 1)): 1/2 per
// decade for backward Euler, 2/3 for BDF2 (as for the explicit methods, README).
TEST(Implicit, AdaptiveErrorFollowsTheTolerance) {
  const double m = 1.0, k = 100.0, c = 0.5, x0 = 0.01;
  const SkinModel model = oscillator(m, k, c);
  const StaticBodies bodies;
  for (Method method : {Method::kBackwardEuler, Method::kBdf2}) {
    std::vector<double> log_err;
    for (double atol : {1e-6, 1e-7, 1e-8, 1e-9}) {
      IntegratorConfig cfg = implicit_config(method, 1e-3, true);
      cfg.rtol = 0.0;
      cfg.atol_m = atol;
      Integrator integ(model, cfg);
      SkinState s = state_at(x0, 0.0);
      integ.reset(s);
      double worst = 0.0;
      for (int f = 1; f <= 20; ++f) {  // frames of 50 ms
        ASSERT_TRUE(integ.advance_to(s, bodies, 0.05 * f).ok());
        worst = std::max(worst, std::abs(s.x_W[0] - damped_exact(m, k, c, x0, 0.05 * f)));
      }
      EXPECT_LT(worst, 0.1 * x0) << method_name(method) << " atol " << atol;
      log_err.push_back(std::log10(worst));
    }
    const double p = method_order(method);
    const double slope = (log_err.front() - log_err.back()) / 3.0;  // per decade of atol
    EXPECT_NEAR(slope, p / (p + 1), 0.2) << method_name(method);
  }
}

// sqrt(x^2 + (v / omega)^2): the undamped oscillator's amplitude.
double amplitude(const SkinState& s, double omega) {
  return std::hypot(s.x_W[0], s.v_W[0] / omega);
}

TEST(Implicit, LStableAtHOmegaOfAThousand) {
  const double h = 1e-3, omega = 1000.0 / h;
  const SkinModel model = oscillator(1.0, omega * omega, 0.0);
  const StaticBodies bodies;
  {  // one backward Euler step: |R(i h omega)| = 1 / sqrt(1 + (h omega)^2)
    Integrator integ(model, implicit_config(Method::kBackwardEuler, h));
    SkinState s = state_at(1e-3, 0.0);
    integ.reset(s);
    ASSERT_TRUE(integ.advance_to(s, bodies, h).ok());
    EXPECT_LE(amplitude(s, omega), 1e-3 / std::sqrt(1 + 1e6) * (1 + 1e-6));
  }
  for (Method method : {Method::kBackwardEuler, Method::kBdf2}) {
    for (double h_omega : {0.1, 1.0, 10.0, 100.0, 1000.0, 1e4}) {
      Integrator integ(model, implicit_config(method, h_omega / omega));
      SkinState s = state_at(1e-3, 0.0);
      integ.reset(s);
      const double a0 = amplitude(s, omega);
      for (int k = 1; k <= 40; ++k) {
        ASSERT_TRUE(integ.advance_to(s, bodies, k * h_omega / omega).ok());
        EXPECT_LE(amplitude(s, omega), a0 * (1 + 1e-9))
            << method_name(method) << " h omega " << h_omega << " step " << k;
      }
    }
  }
  // RK4 on the same diverges (its limit is h omega = 2.83).
  IntegratorConfig rk4;
  rk4.method = Method::kRk4;
  rk4.dt_s = h;
  Integrator integ(model, rk4);
  SkinState s = state_at(1e-3, 0.0);
  integ.reset(s);
  EXPECT_FALSE(integ.advance_to(s, bodies, 200 * h).ok());
}

// A small lattice with stretched, compressed and zero-length springs and anchors on
// moving bodies; positions and velocities arbitrary.
struct Fixture {
  SkinModel model;
  SkinState state;
  AllBodyKinematics bodies{};
};

Fixture awkward_lattice() {
  Fixture f;
  f.model.mass_kg = {0.01, 0.02, 0.015, 0.01, 0.03};
  f.model.node_damping = 0.05;
  auto spring = [&](int a, int b, double rest, double ks, double kd) {
    Spring s;
    s.a = a;
    s.b = b;
    s.rest_m = rest;
    s.ks = ks;
    s.kd = kd;
    f.model.springs.push_back(s);
  };
  f.state.x_W.resize(15);
  f.state.x_W << 0, 0, 0, 0.011, 0.002, -0.001, 0.004, 0.013, 0.002, 0.004, 0.013, 0.002, 0.02,
      0.01, 0.005;
  f.state.v_W.resize(15);
  f.state.v_W << 0.01, -0.02, 0.005, 0.0, 0.03, 0.01, -0.01, 0.0, 0.02, 0.005, 0.001, -0.003, 0.02,
      0.01, 0.0;
  spring(0, 1, 0.005, 40, 0.0);  // stretched
  spring(1, 2, 0.03, 60, 0.0);   // compressed
  spring(2, 3, 0.0, 30, 0.0);    // zero rest and zero length (coincident nodes)
  spring(0, 4, 0.018, 50, 0.0);  // nearly at rest
  spring(3, 4, 0.03, 20, 0.0);   // compressed
  Anchor a;
  a.node = 1;
  a.body = BodyId::kMandible;
  a.p_BQ = Vec3(0.012, -0.003, 0.004);
  a.ks = 25;
  a.kd = 0.01;
  f.model.anchors.push_back(a);
  a.node = 4;
  a.p_BQ = Vec3(0.018, 0.02, 0.0);
  a.rest_m = 0.004;
  a.ks = 10;
  f.model.anchors.push_back(a);
  finalize_skin_model(f.model);
  BodyKinematics& jaw = f.bodies[static_cast<int>(BodyId::kMandible)];
  jaw.X_WB = Iso3(Eigen::AngleAxisd(0.2, Vec3(1, 0.3, 0).normalized()));
  jaw.X_WB.translation() = Vec3(0.001, -0.002, 0.003);
  jaw.w_WB = Vec3(2.0, -1.0, 0.5);
  jaw.v_WBo = Vec3(0.01, 0.02, -0.01);
  return f;
}

// -df/dx (which = 0) or -df/dv (which = 1) by central differences.
Eigen::MatrixXd finite_difference(const Fixture& f, int which) {
  const int n3 = 3 * f.model.node_count();
  Eigen::MatrixXd J(n3, n3);
  Eigen::VectorXd fp(n3), fm(n3);
  for (int j = 0; j < n3; ++j) {
    Eigen::VectorXd x = f.state.x_W, v = f.state.v_W;
    Eigen::VectorXd& y = which == 0 ? x : v;
    const double e = 1e-7;
    const double y0 = y[j];
    y[j] = y0 + e;
    compute_net_forces(f.model, f.bodies, x.data(), v.data(), fp.data());
    y[j] = y0 - e;
    compute_net_forces(f.model, f.bodies, x.data(), v.data(), fm.data());
    J.col(j) = -(fp - fm) / (2 * e);
  }
  return J;
}

double relative_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

TEST(NewtonMatrix, StiffnessAndDampingMatchFiniteDifferences) {
  const Fixture f = awkward_lattice();
  {  // -df/dv: exact in the Newton matrix, anchor dashpots on the moving jaw included
    NewtonMatrix A(f.model, LinearSolverKind::kLdlt);
    A.assemble(f.bodies, f.state.x_W.data(), f.state.v_W.data(), 0.0, 1.0, 0.0);
    EXPECT_LT(relative_difference(A.dense(), finite_difference(f, 1)), 1e-6);
  }
  // -df/dx: the Newton matrix drops the dashpots' position term by design (the exact
  // block function is checked with it below), so compare without dashpots; the clamp
  // is switched off to get the exact elastic derivative of the compressed springs.
  Fixture undamped = f;
  for (Anchor& an : undamped.model.anchors) an.kd = 0.0;
  NewtonMatrix A(undamped.model, LinearSolverKind::kLdlt);
  A.set_clamp(false);
  A.assemble(undamped.bodies, undamped.state.x_W.data(), undamped.state.v_W.data(), 0.0, 0.0, 1.0);
  EXPECT_LT(relative_difference(A.dense(), finite_difference(undamped, 0)), 1e-6);
}

TEST(NewtonMatrix, ExactSpringBlockMatchesFiniteDifferences) {
  // One spring, both dashpot and elastic terms, stretched and compressed.
  for (double rest : {0.0, 0.004, 0.02}) {
    const Eigen::Vector3d l(0.006, -0.002, 0.003), w(0.3, 0.1, -0.2);
    const double ks = 40, kd = 0.2;
    auto force = [&](const Eigen::Vector3d& ll, const Eigen::Vector3d& ww) {
      SkinModel m;
      m.mass_kg = {1, 1};
      Spring s;
      s.a = 0;
      s.b = 1;
      s.rest_m = rest;
      s.ks = ks;
      s.kd = kd;
      m.springs = {s};
      finalize_skin_model(m);
      double x[6] = {ll[0], ll[1], ll[2], 0, 0, 0}, v[6] = {ww[0], ww[1], ww[2], 0, 0, 0}, fo[6];
      AllBodyKinematics b{};
      compute_net_forces(m, b, x, v, fo);
      return Eigen::Vector3d(fo[0], fo[1], fo[2]);
    };
    Eigen::Matrix3d K_fd, D_fd;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d e = 1e-8 * Eigen::Vector3d::Unit(j);
      K_fd.col(j) = -(force(l + e, w) - force(l - e, w)) / 2e-8;
      D_fd.col(j) = -(force(l, w + 1e5 * e) - force(l, w - 1e5 * e)) / 2e-3;
    }
    const SpringJacobian J = spring_jacobian(l, w, rest, ks, kd, StiffnessMode::kExact);
    EXPECT_LT(relative_difference(J.K, K_fd), 1e-6) << "rest " << rest;
    EXPECT_LT(relative_difference(J.D, D_fd), 1e-6) << "rest " << rest;
  }
  // Zero rest, zero length: -df/dl = ks I exactly.
  const SpringJacobian Z = spring_jacobian(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0,
                                           7.0, 0.0, StiffnessMode::kNewton);
  EXPECT_EQ(Z.K, 7.0 * Eigen::Matrix3d::Identity());
}

// A grid crumpled to 40 % of its size: most springs compressed.
SkinModel crumpled_grid(SkinState& s) {
  GridLatticeSpec g;
  g.nx = 8;
  g.ny = 8;
  g.anchor_ks = 0.5;
  g.anchor_depth_m = 0.005;
  g.bending = true;
  SkinModel m = make_grid_lattice(g, &s);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-5e-4, 5e-4);
  for (int i = 0; i < s.x_W.size(); ++i) s.x_W[i] = 0.4 * s.x_W[i] + jitter(rng);
  return m;
}

TEST(NewtonMatrix, ClampKeepsACrumpledLatticeDefinite) {
  SkinState s;
  const SkinModel m = crumpled_grid(s);
  const AllBodyKinematics bodies{};
  NewtonMatrix A(m, LinearSolverKind::kLdlt);
  A.assemble(bodies, s.x_W.data(), s.v_W.data(), 0.0, 0.0, 1.0);
  EXPECT_TRUE(A.factorize());
  const double clamped_min =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A.dense()).eigenvalues().minCoeff();
  EXPECT_GT(clamped_min, 0.0);
  A.set_clamp(false);
  A.assemble(bodies, s.x_W.data(), s.v_W.data(), 0.0, 0.0, 1.0);
  const double exact_min =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A.dense()).eigenvalues().minCoeff();
  EXPECT_LT(exact_min, 0.0);  // without the clamp the matrix is indefinite
  EXPECT_FALSE(A.factorize());
}

TEST(NewtonMatrix, SolversAgree) {
  SkinState s;
  const SkinModel m = crumpled_grid(s);
  const AllBodyKinematics bodies{};
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(s.x_W.size(), -1.0, 2.0);
  Eigen::VectorXd y_ldlt(b.size()), y_cg(b.size()), y_cholmod(b.size());
  for (LinearSolverKind kind :
       {LinearSolverKind::kLdlt, LinearSolverKind::kCholmod, LinearSolverKind::kCg}) {
    NewtonMatrix A(m, kind);
    A.assemble(bodies, s.x_W.data(), s.v_W.data(), 1.0, 1e-3, 1e-6);
    ASSERT_TRUE(A.factorize());
    Eigen::VectorXd& y = kind == LinearSolverKind::kLdlt ? y_ldlt
                         : kind == LinearSolverKind::kCg ? y_cg
                                                         : y_cholmod;
    ASSERT_TRUE(A.solve(b, y));
    EXPECT_LT((A.dense() * y - b).norm(), 1e-8 * b.norm()) << linear_solver_name(kind);
  }
  EXPECT_LT((y_ldlt - y_cg).norm(), 1e-7 * y_ldlt.norm());
  EXPECT_LT((y_ldlt - y_cholmod).norm(), 1e-10 * y_ldlt.norm());
}

// CG's error stop (set_cg_error_stop, and its bound relative to the solution): on a stretched,
// anchored 60 x 60 sheet with a backward Euler step's coefficients at 1/30 s (the stiffness
// dominating the masses 500-fold, as on the faces), CG stopped by its estimate of the remaining
// error must be within that error of the exact solution (CHOLMOD's), RMS over nodes, and must take
// fewer iterations than a solve to a relative residual of 1e-10. Its estimate is the
// updates' geometric tail; the last update alone underestimates the error, and this
// sheet's slow smooth modes would show it.
TEST(NewtonMatrix, CgErrorStopMeetsItsBound) {
  const GridLatticeSpec g = testing::anchored_sheet_spec(60);
  SkinState s;
  const SkinModel m = make_grid_lattice(g, &s);
  for (int i = 0; i < s.x_W.size(); i += 3) s.x_W[i] *= 1.05;  // stretched along X
  const AllBodyKinematics bodies{};
  const double h = 1.0 / 30.0;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::VectorXd b(s.x_W.size());
  for (Eigen::Index i = 0; i < b.size(); ++i) b[i] = 1e-4 * (1.0 + unit(rng));  // mostly smooth
  auto rms = [&](const Eigen::VectorXd& v) { return v.norm() / std::sqrt(m.node_count()); };

  NewtonMatrix exact(m, LinearSolverKind::kCholmod);
  exact.assemble(bodies, s.x_W.data(), s.v_W.data(), 1.0, h, h * h);
  ASSERT_TRUE(exact.factorize());
  Eigen::VectorXd y_exact(b.size());
  ASSERT_TRUE(exact.solve(b, y_exact));

  auto cg_solve = [&](double relative, double error_stop, Eigen::VectorXd& y, int& iterations) {
    NewtonMatrix cg(m, LinearSolverKind::kCg);
    cg.assemble(bodies, s.x_W.data(), s.v_W.data(), 1.0, h, h * h);
    ASSERT_TRUE(cg.factorize());
    cg.set_cg_tolerance(relative);
    cg.set_cg_error_stop(error_stop);
    ASSERT_TRUE(cg.solve(b, y));
    iterations = cg.last_cg_iterations();
  };
  Eigen::VectorXd y_tight(b.size()), y_stopped(b.size());
  int tight_iterations = 0, stopped_iterations = 0;
  cg_solve(1e-10, 0.0, y_tight, tight_iterations);
  // At share 10 the stop asks nothing: the bound relative to the solution decides.
  for (const double share : {10.0, 1e-2, 1e-3}) {
    const double error_stop = share * rms(y_exact);
    const double bound = std::min(error_stop, NewtonMatrix::kCgErrorOfSolution * rms(y_exact));
    cg_solve(1e-14, error_stop, y_stopped, stopped_iterations);
    EXPECT_LE(rms(y_stopped - y_exact), bound) << share;
    EXPECT_LT(stopped_iterations, tight_iterations) << share;
    EXPECT_GT(stopped_iterations, 4) << share;  // the estimate needs its window of updates
  }
  EXPECT_LT(rms(y_tight - y_exact), 1e-6 * rms(y_exact));
}

// Threads of this process, from /proc/self/task (Linux).
int thread_count() {
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task")) {
    (void)entry;
    ++n;
  }
  return n;
}

// Debian's CHOLMOD runs its supernodal loops on a team of four OpenMP threads once a
// supernode is large; on a face-sized matrix that cost a quarter of a chew run in futex
// wake-ups. A jawsim run is one thread: factorizing and solving a 60 x 60 lattice (whose
// separators make supernodes far above CHOLMOD's threshold) must start no thread.
TEST(NewtonMatrix, CholmodStaysOnTheCallingThread) {
  GridLatticeSpec g;
  g.nx = 60;
  g.ny = 60;
  g.anchor_ks = 0.5;
  g.bending = true;
  SkinState s;
  const SkinModel m = make_grid_lattice(g, &s);
  const int before = thread_count();
  NewtonMatrix A(m, LinearSolverKind::kCholmod);
  A.assemble(AllBodyKinematics{}, s.x_W.data(), s.v_W.data(), 1.0, 1e-3, 1e-6);
  ASSERT_TRUE(A.factorize());
  Eigen::VectorXd b = Eigen::VectorXd::Ones(s.x_W.size()), y(b.size());
  ASSERT_TRUE(A.solve(b, y));
  EXPECT_EQ(thread_count(), before);
}

// Springs k - 1 -> k, k = 1 .. n - 1, of rest length `rest` (m) and stiffness ks (N/m).
void add_chain_springs(SkinModel& model, int n, double rest, double ks) {
  for (int k = 1; k < n; ++k) {
    Spring sp;
    sp.a = k - 1;
    sp.b = k;
    sp.rest_m = rest;
    sp.ks = ks;
    model.springs.push_back(sp);
  }
}

// A vertical chain of N nodes below a zero-rest anchor at the origin, under gravity: the
// spring above node k carries the weight of the N - k nodes from k down, so it is longer
// than its rest length by that weight over ks.
TEST(StaticNewton, HangingChainMatchesItsAnalyticExtension) {
  const int n = 12;
  const double m = 0.01, ks = 5.0, rest = 0.01, g = 9.81;
  SkinModel model;
  model.mass_kg.assign(n, m);
  model.gravity = Vec3(0, -g, 0);
  Anchor a;
  a.node = 0;
  a.ks = ks;
  model.anchors = {a};
  add_chain_springs(model, n, rest, ks);
  finalize_skin_model(model);
  SkinState s;
  s.x_W = Eigen::VectorXd::Zero(3 * n);
  s.v_W = Eigen::VectorXd::Zero(3 * n);
  for (int k = 0; k < n; ++k) s.x_W[3 * k + 1] = -rest * k;  // at rest length, unloaded
  s.x_W[0] = 1e-3;                                           // a little off the vertical
  IntegratorConfig c;
  Integrator integ(model, c);
  integ.reset(s);
  RelaxConfig rc;
  rc.solver = RestSolver::kNewton;
  rc.force_tol_N = 1e-10;
  const StaticBodies bodies;
  const RelaxResult r = integ.relax(s, bodies, rc);
  ASSERT_TRUE(r.converged);
  EXPECT_LE(r.steps, 10);
  EXPECT_EQ(r.newton_iterations, r.steps);
  double y = 0.0;
  for (int k = 0; k < n; ++k) {
    // Anchor (zero rest) above node 0 carries n m g; spring above k carries (n - k) m g.
    y -= (k == 0 ? 0.0 : rest) + (n - k) * m * g / ks;
    EXPECT_NEAR(s.x_W[3 * k + 1], y, 1e-9) << "node " << k;
    EXPECT_NEAR(s.x_W[3 * k], 0.0, 1e-9) << "node " << k;
  }
}

// A strut under compression, held sideways by a soft anchor: one node between two
// fixed points 10 mm away on either side, tied to each by an anchor spring of rest
// length 12 mm (20 % compressed, ks), and hanging on a zero-rest anchor of ka under
// gravity across the strut. Its sideways stiffness at height y is
// k(y) = ka + 2 ks (1 - L / sqrt(d^2 + y^2)), and its equilibria solve k(y) y = -m g.
struct Strut {
  double d = 0.01, L = 0.012, ks = 10.0, ka = 5.0, m = 2e-5, g = 9.81;

  SkinModel model() const {
    SkinModel model;
    model.mass_kg = {m};
    model.gravity = Vec3(0, -g, 0);
    auto anchor = [](const Vec3& p_W, double rest, double k) {
      Anchor a;
      a.p_BQ = p_W;
      a.rest_m = rest;
      a.ks = k;
      return a;
    };
    model.anchors = {anchor(Vec3(-d, 0, 0), L, ks), anchor(Vec3::Zero(), 0.0, ka),
                     anchor(Vec3(d, 0, 0), L, ks)};
    finalize_skin_model(model);
    return model;
  }
  double stiffness(double y) const { return ka + 2.0 * ks * (1.0 - L / std::hypot(d, y)); }
  // Net upward force on the node at height y.
  double residual(double y) const { return -stiffness(y) * y - m * g; }
  // The equilibrium in [lo, hi], by bisection (residual(lo) > 0 > residual(hi)).
  double equilibrium(double lo, double hi) const {
    EXPECT_GT(residual(lo), 0.0);
    EXPECT_LT(residual(hi), 0.0);
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (residual(mid) > 0.0 ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
  // The static Newton solve from height y0 to force_tol_N; s holds the result.
  RelaxResult solve(double y0, double force_tol_N, int max_iterations, SkinState& s) const {
    const SkinModel skin = model();
    s.x_W = Eigen::VectorXd::Zero(3);
    s.x_W[1] = y0;
    s.v_W = Eigen::VectorXd::Zero(3);
    Integrator integ(skin, IntegratorConfig{});
    integ.reset(s);
    RelaxConfig rc;
    rc.solver = RestSolver::kNewton;
    rc.force_tol_N = force_tol_N;
    rc.newton_max_iterations = max_iterations;
    return integ.relax(s, StaticBodies{}, rc);
  }
};

// With ka = 5 N/m the straight strut is stable: k(0) = 5 - 4 = 1 N/m. The clamped matrix
// (transverse factor max(0, 1 - L/r)) sees 5 N/m, so modified Newton on it would shrink the
// force by only 1 - 1/5 per iteration (about 90 iterations to the tolerance). At the
// stable equilibrium the exact Hessian is positive definite and Newton on it converges
// fast (quadratically, or at a small linear rate on a reused factorization): the solve
// must switch to it.
TEST(StaticNewton, CompressedStrutConvergesFastOnTheExactHessian) {
  const Strut strut;
  SkinState s;
  const RelaxResult r = strut.solve(0.0, 1e-14, 40, s);
  ASSERT_TRUE(r.converged) << r.max_force_N << " after " << r.steps;
  EXPECT_LE(r.newton_iterations, 10);
  const double y_sag = strut.equilibrium(-1e-2, 0.0);
  EXPECT_LT(y_sag, -1e-4);  // a real sag, five times the clamped matrix's guess of m g / 5
  EXPECT_NEAR(s.x_W[1], y_sag, 1e-13);
  EXPECT_NEAR(s.x_W[0], 0.0, 1e-15);
}

// With a softer side anchor (ka = 3 N/m) the straight strut is unstable, k(0) = -1 N/m,
// so the exact Hessian is indefinite where the solve starts, and gravity buckles it
// downward to the one stable equilibrium, where k(y) > 0 (beyond y = -2.97 mm, where the
// springs' compression has eased to 15 %). The solve must get there from the unstable
// start (shifted exact or clamped matrices), not stop on the unstable equilibrium 0.2 mm
// above the line, and agree with the scalar equilibrium on that branch.
TEST(StaticNewton, BuckledStrutReachesItsStableBranch) {
  Strut strut;
  strut.ka = 3.0;
  SkinState s;
  // Off the unstable straight state, as round-off would put it.
  const RelaxResult r = strut.solve(-1e-5, 1e-13, 60, s);
  ASSERT_TRUE(r.converged) << r.max_force_N << " after " << r.steps;
  const double y_buckled = strut.equilibrium(-1e-2, -2.97e-3);
  EXPECT_GT(strut.stiffness(y_buckled), 0.0);  // the stable branch
  EXPECT_NEAR(s.x_W[1], y_buckled, 1e-10);
  EXPECT_NEAR(s.x_W[0], 0.0, 1e-12);
}

// A node on one body moves rigidly with it; a node shared by two moves by the blend of
// their motions weighted by its anchor stiffness on each; world anchors add nothing.
TEST(AnchorTransport, CarriesNodesWithTheirBodiesBlendedByStiffness) {
  SkinModel model;
  model.mass_kg = {1e-3, 1e-3, 1e-3};
  auto anchor = [](int node, BodyId body, double ks) {
    Anchor a;
    a.node = node;
    a.body = body;
    a.ks = ks;
    return a;
  };
  model.anchors = {anchor(0, BodyId::kMandible, 2.0), anchor(1, BodyId::kSkull, 1.0),
                   anchor(1, BodyId::kMandible, 3.0), anchor(2, BodyId::kWorld, 1.0),
                   anchor(2, BodyId::kMandible, 1.0)};
  finalize_skin_model(model);
  AllBodyKinematics from{}, to{};
  from[2].X_WB = Eigen::Translation3d(0.0, 0.01, 0.0) * Eigen::AngleAxisd(0.1, Vec3::UnitY());
  to[2].X_WB = Eigen::Translation3d(0.002, -0.004, 0.03) * Eigen::AngleAxisd(-0.4, Vec3::UnitX());
  to[1].X_WB = Eigen::Translation3d(0.0, 0.0, 0.001);  // the skull moved too
  Eigen::VectorXd x(9);
  x << 0.01, -0.05, 0.09, -0.03, -0.02, 0.08, 0.0, 0.01, 0.1;
  const Eigen::VectorXd x0 = x;
  const AnchorTransport transport(model);
  EXPECT_EQ(transport.share_count(), 4u);
  transport.apply(from, to, x.data());
  const Iso3 T_M = to[2].X_WB * from[2].X_WB.inverse();
  const Iso3 T_S = to[1].X_WB * from[1].X_WB.inverse();
  const Vec3 p0 = x0.segment<3>(0), p1 = x0.segment<3>(3), p2 = x0.segment<3>(6);
  EXPECT_LT((x.segment<3>(0) - T_M * p0).norm(), 1e-15);
  EXPECT_LT((x.segment<3>(3) - (p1 + 0.25 * (T_S * p1 - p1) + 0.75 * (T_M * p1 - p1))).norm(),
            1e-15);
  EXPECT_LT((x.segment<3>(6) - (p2 + 0.5 * (T_M * p2 - p2))).norm(), 1e-15);
}

// Rigid motion maps an equilibrium without gravity to an equilibrium: a sheet hanging on
// the mandible alone, solved at one pose and then at a rotated one, needs no Newton
// iteration at the second, because the solve starts from the carried skin; and the
// equilibrium it reports is the carried one.
TEST(StaticNewton, CarriedEquilibriumNeedsNoIterationAtANewPose) {
  GridLatticeSpec g;
  g.nx = 6;
  g.ny = 5;
  g.anchor_ks = 0.8;
  g.anchor_depth_m = 0.004;
  g.bending = true;
  g.upper_body = BodyId::kMandible;  // every node on the mandible
  SkinState s;
  const SkinModel model = make_grid_lattice(g, &s);
  for (int i = 0; i < s.x_W.size(); ++i) s.x_W[i] += 2e-4 * std::sin(7.0 * i);  // off rest
  IntegratorConfig c;
  Integrator integ(model, c);
  integ.reset(s);
  RelaxConfig rc;
  rc.solver = RestSolver::kNewton;
  rc.force_tol_N = 1e-9;
  SinusoidalMotionSpec spec;
  spec.body = BodyId::kMandible;
  spec.amplitude_rad = 0.3;
  spec.pivot_W = Vec3(0.0, 0.05, -0.08);
  spec.translation_W = Vec3(0.0, -0.004, 0.002);
  const SinusoidalMotion motion(spec);
  s.t_s = 0.0;
  const RelaxResult first = integ.relax(s, motion, rc);
  ASSERT_TRUE(first.converged);
  EXPECT_GT(first.newton_iterations, 0);  // it did start off equilibrium
  AllBodyKinematics at0, at1;
  motion.kinematics(0.0, at0);
  motion.kinematics(0.2, at1);
  const Iso3 T = at1[2].X_WB * at0[2].X_WB.inverse();
  Eigen::VectorXd carried = s.x_W;
  for (int i = 0; i < model.node_count(); ++i) carried.segment<3>(3 * i) = T * s.x(i);
  EXPECT_GT((carried - s.x_W).cwiseAbs().maxCoeff(), 1e-3);  // the pose did move the skin
  s.t_s = 0.2;
  const RelaxResult second = integ.relax(s, motion, rc);
  ASSERT_TRUE(second.converged);
  EXPECT_EQ(second.newton_iterations, 0);
  EXPECT_LT((s.x_W - carried).cwiseAbs().maxCoeff(), 1e-12);
}

// The mandible drawing a chain out at constant speed: its equilibrium is affine in time
// (collinear springs, no gravity), so the start extrapolated from the last two frames'
// equilibria is the next one, where the carried skin alone is not (the transport moves
// the end node with the mandible and leaves the others).
class TranslatingMandible final : public BodyMotion {
 public:
  explicit TranslatingMandible(double speed_mps) : speed_mps_(speed_mps) {}

 protected:
  void rigid_kinematics(double t_s, AllBodyKinematics& out) const override {
    out = AllBodyKinematics{};
    out[static_cast<int>(BodyId::kMandible)].X_WB = Eigen::Translation3d(speed_mps_ * t_s, 0, 0);
    out[static_cast<int>(BodyId::kMandible)].v_WBo = Vec3(speed_mps_, 0, 0);
  }

 private:
  double speed_mps_;
};

TEST(StaticNewton, StartExtrapolatedFromTwoFramesNeedsNoIterationOnASteadyPull) {
  const int n = 8;
  const double ks = 4.0, ka = 6.0, rest = 0.01, speed = 0.02;
  SkinModel model;
  model.mass_kg.assign(n, 1e-3);
  model.gravity = Vec3::Zero();
  Anchor world;
  world.node = 0;
  world.ks = ka;
  Anchor jaw;
  jaw.node = n - 1;
  jaw.body = BodyId::kMandible;
  jaw.ks = ka;
  jaw.p_BQ = Vec3((n - 1) * rest, 0, 0);
  model.anchors = {world, jaw};
  add_chain_springs(model, n, rest, ks);
  finalize_skin_model(model);
  SkinState s;
  s.x_W = Eigen::VectorXd::Zero(3 * n);
  s.v_W = Eigen::VectorXd::Zero(3 * n);
  for (int k = 0; k < n; ++k) s.x_W[3 * k] = rest * k;  // at rest: the pull starts at t = 0
  Integrator integ(model, IntegratorConfig{});
  integ.reset(s);
  RelaxConfig rc;
  rc.solver = RestSolver::kNewton;
  rc.force_tol_N = 1e-10;
  const TranslatingMandible motion(speed);
  std::vector<int> iterations;
  for (int frame = 0; frame <= 3; ++frame) {
    s.t_s = 0.1 * frame;
    const RelaxResult r = integ.relax(s, motion, rc);
    ASSERT_TRUE(r.converged) << "frame " << frame;
    iterations.push_back(r.newton_iterations);
    // In series: the tension T stretches both anchors by T / ka and each spring by T / ks
    // over the span D from the world point to the mandible's.
    const double span = (n - 1) * rest + speed * s.t_s;
    const double tension = (span - (n - 1) * rest) / (2.0 / ka + (n - 1) / ks);
    for (int k = 0; k < n; ++k) {
      EXPECT_NEAR(s.x_W[3 * k], tension / ka + k * (rest + tension / ks), 1e-9)
          << "frame " << frame << ", node " << k;
    }
  }
  EXPECT_EQ(iterations[0], 0);  // the rest state is frame 0's equilibrium
  EXPECT_GT(iterations[1], 0);  // frame 1 starts from the carried skin: off equilibrium
  EXPECT_EQ(iterations[2], 0);  // frames 2 and 3 from the extrapolation: on it
  EXPECT_EQ(iterations[3], 0);
}

TEST(StaticNewton, CrumpledLatticeReachesEquilibrium) {
  SkinState s;
  const SkinModel m = crumpled_grid(s);
  Integrator integ(m, IntegratorConfig{});
  integ.reset(s);
  RelaxConfig rc;
  rc.force_tol_N = 1e-8;
  rc.newton_max_iterations = 200;
  const RelaxResult r = integ.relax(s, StaticBodies{}, rc);
  EXPECT_TRUE(r.converged) << r.max_force_N;
  Eigen::VectorXd f(s.x_W.size());
  compute_net_forces(m, AllBodyKinematics{}, s.x_W.data(), s.v_W.data(), f.data());
  EXPECT_LT(f.cwiseAbs().maxCoeff(), 1e-8);
}

TEST(StaticNewton, NoEquilibriumIsReportedNotLoopedOn) {
  // Free lattice (no anchors) under gravity: it falls, no static equilibrium exists.
  GridLatticeSpec g;
  g.nx = 4;
  g.ny = 4;
  g.gravity = Vec3(0, -9.81, 0);
  SkinState s;
  const SkinModel m = make_grid_lattice(g, &s);
  Integrator integ(m, IntegratorConfig{});
  integ.reset(s);
  RelaxConfig rc;
  rc.newton_max_iterations = 25;
  const RelaxResult r = integ.relax(s, StaticBodies{}, rc);
  EXPECT_FALSE(r.converged);
  EXPECT_LE(r.steps, 25);
  EXPECT_GT(r.max_force_N, rc.force_tol_N);
}

// A stiff triangle hung on the mandible by stiff zero-rest anchors moves with it: its
// motion relative to the body is nil up to the lag m a / k. The fixed step's predictor
// carries the last two states with their anchor bodies and extrapolates only that
// relative motion, so every step after the second converges in its first Newton
// iteration, for both methods, even with the jaw turning 0.3 rad at 2 Hz in steps of
// 1/30 s (a polynomial extrapolation of the positions takes two iterations a step here).
TEST(Implicit, SkinCarriedByItsBodyIsPredictedExactly) {
  SkinModel m;
  const Vec3 p[3] = {Vec3(0, -0.05, 0.08), Vec3(0.01, -0.05, 0.08), Vec3(0, -0.06, 0.08)};
  for (int i = 0; i < 3; ++i) {
    m.mass_kg.push_back(1e-4);
    m.anchors.push_back(Anchor{i, BodyId::kMandible, p[i], 0.0, 500.0, 0.0});
  }
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    m.springs.push_back(Spring{i, j, (p[i] - p[j]).norm(), 20.0, 0.0});
  }
  m.node_damping = 0.002;
  finalize_skin_model(m);
  SinusoidalMotionSpec spec;
  spec.amplitude_rad = 0.3;
  spec.frequency_hz = 2.0;
  SinusoidalMotion jaw(spec);
  for (Method method : {Method::kBackwardEuler, Method::kBdf2}) {
    IntegratorConfig c = implicit_config(method, 1.0 / 30.0);
    c.newton_tol_m = 1e-6;
    Integrator integ(m, c);
    SkinState s;
    s.x_W.resize(9);
    s.v_W = Eigen::VectorXd::Zero(9);
    for (int i = 0; i < 3; ++i) s.x(i) = p[i];
    integ.reset(s);
    for (int k = 1; k <= 60; ++k) {
      jaw.prepare(k / 30.0);
      const AdvanceResult r = integ.advance_to(s, jaw, k / 30.0);
      ASSERT_TRUE(r.ok()) << r.reason;
    }
    EXPECT_EQ(integ.stats().steps_accepted, 60) << method_name(method);
    EXPECT_LE(integ.stats().newton_iterations, 60 + 2) << method_name(method);
    // Steps that converge on a full step within the tolerance end without the residual
    // at that step's end: one force evaluation per step, the predictor's, and a few more
    // while the first steps' predictor has no history (measured 64 and 65; 122 when every
    // converged step evaluated its end).
    EXPECT_LE(integ.stats().force_evals, 60 + 6) << method_name(method);
  }
}

// A node on a zero-rest anchor (k) to a jaw that starts translating at t = 0, node
// damping c: the system is linear, so one step has a closed form. From a past at rest
// (begin_at_rest: x_prev = x_0, v_prev = 0) BDF2's first step of h uses its own weights,
// x_hat = x_0, v_hat = 0, gamma = 2h/3:
//   m (x_1 - x_0) / gamma = -gamma k (x_1 - p_1) - c (x_1 - x_0),
// where without that past it would be a backward Euler step (gamma = h).
TEST(Implicit, Bdf2FromARestThatHasLastedTakesItsOwnFirstStep) {
  const double mass = 1e-3, k = 50.0, c = 0.01, h = 0.02;
  SkinModel m;
  m.mass_kg.push_back(mass);
  m.anchors.push_back(Anchor{0, BodyId::kMandible, Vec3::Zero(), 0.0, k, 0.0});
  m.node_damping = c;
  finalize_skin_model(m);
  SinusoidalMotionSpec spec;
  spec.translation_W = Vec3(0.0, 0.01, 0.0);
  spec.frequency_hz = 1.0;
  SinusoidalMotion jaw(spec);
  for (bool at_rest : {true, false}) {
    IntegratorConfig cfg = implicit_config(Method::kBdf2, h);
    Integrator integ(m, cfg);
    SkinState s = state_at(0.0, 0.0);
    integ.reset(s);
    if (at_rest) integ.begin_at_rest(s);
    jaw.prepare(h);
    ASSERT_TRUE(integ.advance_to(s, jaw, h).ok());
    const double p1 = 0.01 * std::sin(2.0 * M_PI * h);
    const double gamma = at_rest ? 2.0 * h / 3.0 : h;
    const double x1 = gamma * k * p1 / (mass / gamma + gamma * k + c);
    EXPECT_NEAR(s.x(0).y(), x1, 1e-12 * std::abs(x1) + 1e-15) << (at_rest ? "at rest" : "BE");
  }
}

TEST(Implicit, FixedStepNewtonFailureEndsTheRunWithItsReason) {
  SkinState s;
  const SkinModel m = crumpled_grid(s);
  IntegratorConfig c = implicit_config(Method::kBackwardEuler, 0.05);
  c.newton_max_iterations = 1;
  c.newton_tol_m = 1e-15;
  Integrator integ(m, c);
  integ.reset(s);
  const AdvanceResult r = integ.advance_to(s, StaticBodies{}, 0.1);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.reason.find("Newton iteration did not converge"), std::string::npos) << r.reason;
}

TEST(Implicit, AdaptiveRetriesAFailedNewtonWithASmallerStep) {
  SkinState s;
  const SkinModel m = crumpled_grid(s);
  IntegratorConfig c = implicit_config(Method::kBdf2, 0.05, true);
  c.newton_max_iterations = 4;
  c.rtol = 1e-4;
  c.atol_m = 1e-6;
  Integrator integ(m, c);
  integ.reset(s);
  const AdvanceResult r = integ.advance_to(s, StaticBodies{}, 0.1);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_GT(integ.stats().steps_rejected, 0);
  EXPECT_GT(integ.stats().factorizations, 0);
  EXPECT_GE(integ.stats().linear_solves, integ.stats().newton_iterations);
}

// One backward Euler step of the compressed strut (StaticNewton's fixture) from rest on
// the line: its velocity solves m v = h F(h v), F the net upward force. The clamped matrix
// sees the strut's side stiffness as ka = 5 N/m where the exact one has 1 N/m, so modified
// Newton on even a new clamped matrix contracts at 1 - (m + h^2 1) / (m + h^2 5) = 0.80 per
// iteration and needs about 150 iterations to 1e-15 m. After the first slow rate the step
// must switch to the exact matrix (positive definite here: m + h^2 1 > 0) and converge
// in a few, to the root of the scalar equation.
TEST(Implicit, SlowClampedContractionSwitchesToTheExactMatrix) {
  const Strut strut;
  const double h = 0.05;
  const SkinModel model = strut.model();
  SkinState s;
  s.x_W = Eigen::VectorXd::Zero(3);
  s.v_W = Eigen::VectorXd::Zero(3);
  IntegratorConfig c = implicit_config(Method::kBackwardEuler, h);
  c.newton_max_iterations = 12;
  Integrator integ(model, c);
  integ.reset(s);
  const AdvanceResult r = integ.advance_to(s, StaticBodies{}, h);
  ASSERT_TRUE(r.ok()) << r.reason;
  // 8 here (2 clamped, then the exact matrix at the third iterate); clamped only, the
  // step fails its 12.
  EXPECT_LE(integ.stats().newton_iterations, 10);
  EXPECT_LE(integ.stats().factorizations, 4);
  // The step's end height y = h v: the root of m y / h^2 - F(y), by bisection.
  double lo = -1e-2, hi = 0.0;
  auto g = [&](double y) { return strut.m * y / (h * h) - strut.residual(y); };
  ASSERT_LT(g(lo), 0.0);
  ASSERT_GT(g(hi), 0.0);
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) < 0.0 ? lo : hi) = mid;
  }
  const double y1 = 0.5 * (lo + hi);
  EXPECT_LT(y1, -1e-4);
  EXPECT_NEAR(s.x_W[1], y1, 1e-13);
  EXPECT_NEAR(s.v_W[1], y1 / h, 1e-11);
  EXPECT_NEAR(s.x_W[0], 0.0, 1e-15);
}

}  // namespace
}  // namespace jawsim
