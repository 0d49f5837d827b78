// Steihaug's truncated CG in a trust region (trust_region_cg.hpp), a NewtonMatrix
// member: it runs in the matrix's permuted order on its own buffers.

#include "jawsim/lattice/newton_matrix.hpp"

#include <cmath>

namespace jawsim {

// CG on A y = b from y = 0, preconditioned by P, in the P norm's trust region. The
// iterates' P norms grow monotonically (Steihaug's theorem), so the first one outside
// the region ends the iteration, on the edge along its direction. The norms come from
// the recurrences of Conn, Gould & Toint (sect. 7.5.1), which need no product with P:
//   y_{k+1}^T P d_{k+1} = beta (y_k^T P d_k + alpha d_k^T P d_k),
//   d_{k+1}^T P d_{k+1} = r_{k+1}^T z_{k+1} + beta^2 d_k^T P d_k,
// with r the model's gradient A y - b, z = P^-1 r and d the direction (d_0 = -z_0,
// d_0^T P d_0 = r_0^T z_0). The model's value 1/2 y^T A y - b . y takes A y, kept
// alongside y (a_y_) at the cost of one more vector update an iteration.
TrustRegionStep NewtonMatrix::minimize_in_trust_region(const Eigen::VectorXd& b,
                                                       const TrustRegionRequest& request,
                                                       Eigen::VectorXd& step) {
  const int n = model_.node_count();
  for (int i = 0; i < n; ++i) b_p_.segment<3>(3 * perm_[i]) = b.segment<3>(3 * i);
  y_p_.setZero();
  a_y_.setZero();
  r_ = -b_p_;
  TrustRegionStep out;
  double yPy = 0.0, yPd = 0.0, dPd = 0.0;
  auto finish = [&](TrustRegionEnd end) {
    out.end = end;
    out.step_norm = std::sqrt(std::max(yPy, 0.0));
    out.slope_J = b_p_.dot(y_p_);
    out.curvature_J = y_p_.dot(a_y_);
    out.model_decrease_J = out.slope_J - 0.5 * out.curvature_J;
    for (int i = 0; i < n; ++i) step.segment<3>(3 * i) = y_p_.segment<3>(3 * perm_[i]);
    return out;
  };
  // Along d from y to the edge: the tau >= 0 with |y + tau d|_P = radius.
  auto to_edge = [&](TrustRegionEnd end) {
    const double radius2 = out.radius * out.radius;
    const double tau = (-yPd + std::sqrt(yPd * yPd + dPd * std::max(radius2 - yPy, 0.0))) / dPd;
    y_p_.noalias() += tau * p_;
    a_y_.noalias() += tau * q_;
    yPy = radius2;
    return finish(end);
  };
  auto node_residual_met = [&]() {
    const double limit2 = request.node_residual_N * request.node_residual_N;
    for (int i = 0; i < n; ++i)
      if (r_.segment<3>(3 * i).squaredNorm() > limit2) return false;
    return true;
  };
  const double b_norm = b_p_.norm();
  if (!std::isfinite(b_norm)) return finish(TrustRegionEnd::kFailed);
  if (!(b_norm > 0.0)) return finish(TrustRegionEnd::kConverged);
  if (!apply_factor_permuted(r_, z_)) return finish(TrustRegionEnd::kFailed);
  double rz = r_.dot(z_);
  if (!(rz > 0.0)) return finish(TrustRegionEnd::kFailed);  // P is not positive definite
  out.radius = request.radius;
  if (request.widen_to_first_step) out.radius = std::max(out.radius, 2.0 * std::sqrt(rz));
  p_ = -z_;
  dPd = rz;
  const double stop = request.relative_tolerance * b_norm;
  for (;;) {
    if (out.iterations >= request.max_iterations) return finish(TrustRegionEnd::kIterationLimit);
    multiply_any_permuted(p_, q_);
    ++out.iterations;
    const double kappa = p_.dot(q_);
    if (!std::isfinite(kappa)) return finish(TrustRegionEnd::kFailed);
    if (kappa <= 0.0) return to_edge(TrustRegionEnd::kNegativeCurvature);
    const double alpha = rz / kappa;
    const double yPy_next = yPy + 2.0 * alpha * yPd + alpha * alpha * dPd;
    if (yPy_next >= out.radius * out.radius) return to_edge(TrustRegionEnd::kBoundary);
    y_p_.noalias() += alpha * p_;
    a_y_.noalias() += alpha * q_;
    r_.noalias() += alpha * q_;
    yPy = yPy_next;
    if (r_.norm() <= stop || (request.node_residual_N > 0.0 && node_residual_met()))
      return finish(TrustRegionEnd::kConverged);
    if (!apply_factor_permuted(r_, z_)) return finish(TrustRegionEnd::kFailed);
    const double rz_next = r_.dot(z_);
    const double beta = rz_next / rz;
    yPd = beta * (yPd + alpha * dPd);
    dPd = rz_next + beta * beta * dPd;
    p_ = -z_ + beta * p_;
    rz = rz_next;
  }
}

}  // namespace jawsim
