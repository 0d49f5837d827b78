#pragma once
/// \file trust_region_cg.hpp
/// What the static solve asks of NewtonMatrix::minimize_in_trust_region and what it
/// gets back: Steihaug's truncated conjugate gradients (Steihaug 1983; Nocedal & Wright,
/// Numerical Optimization, 2nd ed., Alg. 7.2, with a preconditioner as in Conn, Gould &
/// Toint, Trust-Region Methods, sect. 7.5) on the quadratic model of the potential energy
///   m(p) = g . p + 1/2 p^T H p,   |p|_P = sqrt(p^T P p) <= radius,
/// with H the assembled matrix (the exact K, which may be indefinite where the skin
/// buckles), P the matrix of the last factorization (a positive definite K made at an
/// earlier point) and g the energy's gradient, -f. CG on H preconditioned by P takes
/// one factor solve and one product with H per iteration, so an old factorization
/// serves as long as it still preconditions H well, and a direction of negative
/// curvature (which Newton's step on an indefinite H would climb) is followed to the
/// trust region's edge instead.

namespace jawsim {

struct TrustRegionRequest {
  /// Trust-region radius in the P norm, sqrt(J) (P in N/m, p in m), > 0.
  double radius = 1.0;
  /// Widen the radius to twice the P norm of the first preconditioned step
  /// (P^-1 g: the full step of the old factorization) when it is smaller, so that a
  /// solve's first step is not held back by a radius left from an earlier, smaller one.
  bool widen_to_first_step = false;
  /// CG stops when |r|_2 <= relative_tolerance |g|_2, r = g + H p the model's gradient
  /// (the net force the linear model predicts after the step, negated) ...
  double relative_tolerance = 0.1;
  /// ... or when every node's |r_i| is at most this, N (the model predicts the force
  /// tolerance met).
  double node_residual_N = 0.0;
  int max_iterations = 50;
};

enum class TrustRegionEnd {
  kConverged,          ///< the residual test passed inside the region
  kBoundary,           ///< a CG iterate left the region: the step ends on its edge
  kNegativeCurvature,  ///< d^T H d <= 0 along a direction: followed to the edge
  kIterationLimit,     ///< max_iterations without either: the last iterate
  kFailed,             ///< the preconditioner or a product was not finite
};

struct TrustRegionStep {
  TrustRegionEnd end = TrustRegionEnd::kFailed;
  /// CG iterations, each one product with A and one factor solve (the solve of the
  /// first residual included; one more when the iteration limit ends it)
  int iterations = 0;
  double radius = 0.0;            ///< the radius used (after widening), sqrt(J)
  double step_norm = 0.0;         ///< |p|_P, sqrt(J)
  double model_decrease_J = 0.0;  ///< -m(p) >= 0, the energy drop the model predicts
  double slope_J = 0.0;      ///< b . p, the model's linear part (-m(s p) = s b.p - s^2 p^T A p / 2)
  double curvature_J = 0.0;  ///< p^T A p
};

}  // namespace jawsim
