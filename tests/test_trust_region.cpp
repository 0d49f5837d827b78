// Steihaug's truncated CG in a trust region (NewtonMatrix::minimize_in_trust_region),
// against truths of its own: the direct solution where the region does not bind, the
// edge of the region in the preconditioner's norm measured by an independent product
// with P, the model's value recomputed from A, and the Cauchy point's decrease, which
// every Steihaug step must reach (Nocedal & Wright, sect. 7.1).

#include "jawsim/lattice/lattice_builders.hpp"
#include "jawsim/lattice/newton_matrix.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace jawsim {
namespace {

// An anchored 20 x 20 sheet scaled in its plane by `scale` (< 1: compressed, where the
// exact K is indefinite across the sheet; > 1: stretched), and a smooth right side.
struct Sheet {
  explicit Sheet(double scale) {
    model = make_grid_lattice(testing::anchored_sheet_spec(20), &state);
    for (Eigen::Index i = 0; i < state.x_W.size(); i += 3) {
      state.x_W[i] *= scale;
      state.x_W[i + 1] *= scale;
    }
    // A small out-of-plane ripple, so that compressed springs are not exactly in plane.
    for (int k = 0; k < model.node_count(); ++k) state.x_W[3 * k + 2] += 1e-5 * std::sin(0.7 * k);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    b = Eigen::VectorXd(state.x_W.size());
    for (Eigen::Index i = 0; i < b.size(); ++i) b[i] = 1e-3 * (1.0 + 0.5 * unit(rng));
  }
  // A holds K (exact or clamped) at the sheet's positions; P the clamped K's factor
  // made at positions scaled once more by `p_scale` (1: at the same point).
  void prepare(NewtonMatrix& m, bool exact, double p_scale) const {
    Eigen::VectorXd x_p = state.x_W;
    for (Eigen::Index i = 0; i < x_p.size(); i += 3) x_p[i] *= p_scale;
    m.set_clamp(true);
    m.assemble(bodies, x_p.data(), state.v_W.data(), 0.0, 0.0, 1.0);
    ASSERT_TRUE(m.factorize());
    m.set_clamp(!exact);
    m.assemble(bodies, state.x_W.data(), state.v_W.data(), 0.0, 0.0, 1.0);
  }
  double p_norm(const Eigen::VectorXd& p, double p_scale) const {
    Eigen::VectorXd x_p = state.x_W;
    for (Eigen::Index i = 0; i < x_p.size(); i += 3) x_p[i] *= p_scale;
    NewtonMatrix P(model, LinearSolverKind::kCholmod);
    P.assemble(bodies, x_p.data(), state.v_W.data(), 0.0, 0.0, 1.0);
    Eigen::VectorXd Pp(p.size());
    P.multiply(p, Pp);
    return std::sqrt(p.dot(Pp));
  }
  SkinModel model;
  SkinState state;
  AllBodyKinematics bodies{};
  Eigen::VectorXd b;
};

// -m(p) = b . p - 1/2 p^T A p from a product with A, not the solver's recurrences.
double model_decrease(NewtonMatrix& m, const Eigen::VectorXd& b, const Eigen::VectorXd& p) {
  Eigen::VectorXd Ap(p.size());
  m.multiply(p, Ap);
  return b.dot(p) - 0.5 * p.dot(Ap);
}

// A solve whose region is too wide to bind, to a relative residual `tolerance`; returns
// the step and, in `residual`, |A p - b| / |b| from a product with A.
TrustRegionStep unbound_step(NewtonMatrix& m, const Eigen::VectorXd& b, double tolerance,
                             Eigen::VectorXd& p, double& residual) {
  TrustRegionRequest request;
  request.radius = 1e6;
  request.relative_tolerance = tolerance;
  request.max_iterations = 1000;
  const TrustRegionStep step = m.minimize_in_trust_region(b, request, p);
  Eigen::VectorXd Ap(b.size());
  m.multiply(p, Ap);
  residual = (Ap - b).norm() / b.norm();
  return step;
}

class TrustRegionCg : public ::testing::TestWithParam<LinearSolverKind> {};
// The direct solvers, whose P the tests can multiply with (kCg's is block Jacobi).
class TrustRegionCgDirect : public ::testing::TestWithParam<LinearSolverKind> {};

// Where the region does not bind and P = A, the first iteration is the direct solve.
TEST_P(TrustRegionCg, UnboundRegionWithItsOwnFactorGivesTheDirectSolution) {
  const Sheet sheet(1.05);
  NewtonMatrix m(sheet.model, GetParam());
  sheet.prepare(m, /*exact=*/false, 1.0);
  Eigen::VectorXd p(sheet.b.size());
  double residual = 0.0;
  const TrustRegionStep step = unbound_step(m, sheet.b, 1e-10, p, residual);
  EXPECT_EQ(step.end, TrustRegionEnd::kConverged);
  EXPECT_LT(residual, 1e-9);
  if (GetParam() != LinearSolverKind::kCg) {
    EXPECT_EQ(step.iterations, 1);
  }
  EXPECT_NEAR(step.model_decrease_J, model_decrease(m, sheet.b, p), 1e-9 * step.model_decrease_J);
  EXPECT_NEAR(step.model_decrease_J, 0.5 * sheet.b.dot(p), 1e-9 * step.model_decrease_J);
}

// An old factorization (made at 3 % more stretch) still leads CG to A's solution, to
// the tolerance asked, in more than one iteration.
TEST_P(TrustRegionCg, OldFactorPreconditionsToTheTolerance) {
  const Sheet sheet(1.05);
  NewtonMatrix m(sheet.model, GetParam());
  sheet.prepare(m, /*exact=*/true, 1.03);
  Eigen::VectorXd p(sheet.b.size());
  double residual = 0.0;
  const TrustRegionStep step = unbound_step(m, sheet.b, 1e-6, p, residual);
  ASSERT_EQ(step.end, TrustRegionEnd::kConverged);
  EXPECT_LE(residual, 1e-6);
  EXPECT_GT(step.iterations, 1);
}

// A binding region: the step ends on its edge in P's norm (measured with P itself, not
// the recurrences), and lowers the model at least as much as the Cauchy point does.
TEST_P(TrustRegionCgDirect, BindingRegionEndsOnItsEdgeBeyondTheCauchyDecrease) {
  const Sheet sheet(1.05);
  NewtonMatrix m(sheet.model, GetParam());
  sheet.prepare(m, /*exact=*/true, 1.03);
  Eigen::VectorXd p(sheet.b.size());
  TrustRegionRequest request;
  request.radius = 1.0;
  request.relative_tolerance = 1e-10;
  request.max_iterations = 1000;
  m.minimize_in_trust_region(sheet.b, request, p);  // the unbound step's norm, to scale
  const double full = sheet.p_norm(p, 1.03);
  request.radius = 0.3 * full;
  const TrustRegionStep step = m.minimize_in_trust_region(sheet.b, request, p);
  EXPECT_EQ(step.end, TrustRegionEnd::kBoundary);
  EXPECT_NEAR(sheet.p_norm(p, 1.03), request.radius, 1e-8 * request.radius);
  EXPECT_NEAR(step.step_norm, request.radius, 1e-12 * request.radius);
  const double decrease = model_decrease(m, sheet.b, p);
  EXPECT_NEAR(step.model_decrease_J, decrease, 1e-9 * decrease);
  // Cauchy point: along d = P^-1 b, the model's minimum within the region.
  Eigen::VectorXd d(p.size()), Ad(p.size());
  TrustRegionRequest first = request;
  first.radius = 1e6;
  first.max_iterations = 1;
  m.minimize_in_trust_region(sheet.b, first, d);  // one iteration from 0: along P^-1 b
  m.multiply(d, Ad);
  const double t_edge = request.radius / sheet.p_norm(d, 1.03);
  const double t = std::min(t_edge, sheet.b.dot(d) / d.dot(Ad));
  const double cauchy = t * sheet.b.dot(d) - 0.5 * t * t * d.dot(Ad);
  EXPECT_GT(cauchy, 0.0);
  EXPECT_GE(decrease, cauchy * (1.0 - 1e-12));
}

// A compressed sheet: the exact K is indefinite (it does not factorize); CG on it,
// preconditioned by the clamped K, meets negative curvature and follows it to the
// edge, where the model has fallen (a Newton step on an indefinite K need not descend).
TEST_P(TrustRegionCg, IndefiniteMatrixIsFollowedToTheEdge) {
  const Sheet sheet(0.9);
  {
    NewtonMatrix exact(sheet.model, LinearSolverKind::kCholmod);
    exact.set_clamp(false);
    exact.assemble(sheet.bodies, sheet.state.x_W.data(), sheet.state.v_W.data(), 0.0, 0.0, 1.0);
    ASSERT_FALSE(exact.factorize()) << "the compressed sheet's exact K should be indefinite";
  }
  NewtonMatrix m(sheet.model, GetParam());
  sheet.prepare(m, /*exact=*/true, 1.0);
  Eigen::VectorXd p(sheet.b.size());
  TrustRegionRequest request;
  request.radius = 0.1;
  request.relative_tolerance = 1e-12;
  request.max_iterations = 2000;
  const TrustRegionStep step = m.minimize_in_trust_region(sheet.b, request, p);
  EXPECT_EQ(step.end, TrustRegionEnd::kNegativeCurvature);
  const double decrease = model_decrease(m, sheet.b, p);
  EXPECT_GT(decrease, 0.0);
  EXPECT_NEAR(step.model_decrease_J, decrease, 1e-8 * decrease);
  if (GetParam() != LinearSolverKind::kCg) {  // kCg's P is block Jacobi: no product with it here
    EXPECT_NEAR(sheet.p_norm(p, 1.0), request.radius, 1e-8 * request.radius);
  }
}

TEST_P(TrustRegionCg, NonFiniteRightSideFails) {
  const Sheet sheet(1.05);
  NewtonMatrix m(sheet.model, GetParam());
  sheet.prepare(m, /*exact=*/false, 1.0);
  Eigen::VectorXd b = sheet.b, p(b.size());
  b[7] = std::nan("");
  const TrustRegionStep step = m.minimize_in_trust_region(b, TrustRegionRequest{}, p);
  EXPECT_EQ(step.end, TrustRegionEnd::kFailed);
}

std::string solver_name(const ::testing::TestParamInfo<LinearSolverKind>& param) {
  return linear_solver_name(param.param);
}
INSTANTIATE_TEST_SUITE_P(Solvers, TrustRegionCg,
                         ::testing::Values(LinearSolverKind::kCholmod, LinearSolverKind::kLdlt,
                                           LinearSolverKind::kCg),
                         solver_name);
INSTANTIATE_TEST_SUITE_P(Solvers, TrustRegionCgDirect,
                         ::testing::Values(LinearSolverKind::kCholmod, LinearSolverKind::kLdlt),
                         solver_name);

}  // namespace
}  // namespace jawsim
