// Rest mode's static equilibrium: a trust-region Newton method on the potential energy
// with Steihaug's truncated CG, preconditioned by a factorization that is kept for as
// long as it preconditions well.

#include "implicit_workspace.hpp"
#include "jawsim/lattice/forces.hpp"
#include "jawsim/lattice/integrator.hpp"

#include <algorithm>
#include <cmath>

namespace jawsim {

namespace {

// CG's relative residual (the inexact Newton method's forcing term: each iteration cuts
// the force by about this much where the quadratic model holds) ...
constexpr double kStaticForcing = 0.1;
// ... or the model's predicted largest force at this share of the tolerance.
constexpr double kStaticNodeResidualShare = 0.5;
// A step is taken when the energy falls by at least this share of the model's
// prediction (rho, the trust-region ratio); the radius shrinks to a quarter of the step
// below kShrinkRatio and doubles above kGrowRatio when the step reached the edge.
constexpr double kAcceptRatio = 1e-4;
constexpr double kShrinkRatio = 0.25;
constexpr double kGrowRatio = 0.75;
constexpr int kMaxBacktracks = 8;  // trial points along a rejected step: 1/2 ... 1/256
// A factorization serves as the preconditioner while CG needs at most this many
// iterations; past it, the next iteration factorizes at its own point. A CG iteration
// costs a factor solve and a product (about 3 ms on head.glb), a factorization about 13
// solves, so a preconditioner that takes more than about that many in two solves is
// better replaced.
constexpr int kStaleCgIterations = 8;
// CG's iteration limit for a direct factorization (which is a close preconditioner)
// and for kCg's block Jacobi (which is not).
constexpr int kMaxCgDirect = 50;
constexpr int kMaxCgBlockJacobi = 1000;
// Trust-region steps before the line-searched fallback takes over (static_line_search
// says why); eat.json's frames take at most 16.
constexpr int kTrustRegionSteps = 25;
// The fallback's constants (static_line_search).
constexpr double kSlowStaticRate = 0.5;                // slower fresh clamped steps try the exact K
constexpr double kMaxPredictedStaticIterations = 8.0;  // an old K kept while it predicts this
constexpr int kExactShifts = 4;                        // exact K, then 3 shifts, then clamped
constexpr double kStaleDescent = 0.1;                  // Armijo share of a slow descent step
constexpr int kMaxSlowStaticSteps = 20;                // slow descent steps in a row on one K

double max_node_force(const Eigen::VectorXd& f) {
  double f2 = 0.0;
  for (Eigen::Index i = 0; i < f.size(); i += 3) f2 = std::max(f2, f.segment<3>(i).squaredNorm());
  return std::sqrt(f2);
}

}  // namespace

// The preconditioner of the static solve at x: the exact K when it is positive definite
// (then P = A and CG's first iteration is Newton's exact step), else the clamped K,
// regularized by mu M if a free or crumpled part makes it singular (mu grown tenfold
// per failure from a millionth of the stiffest omega^2). A failed exact attempt (about
// a fifth of a factorization: CHOLMOD stops at the first non-positive pivot) clears
// try_exact for the rest of the frame. Returns whether A now holds the exact K at x
// (the operator CG needs); w.factor_valid tells whether anything factorized.
bool Integrator::factor_static_preconditioner(const Eigen::VectorXd& x, bool& try_exact) {
  ImplicitWorkspace& w = *implicit_;
  const Eigen::VectorXd& v = w.v_trial;  // zero: the bodies are frozen
  if (try_exact && newton_refactor(0.0, 0.0, 1.0, x.data(), v.data(), /*exact=*/true)) {
    w.factor_static = true;
    return true;
  }
  try_exact = false;
  const double mu_start = 1e-6 * w.omega2_bound;
  double mu = 0.0;
  while (!newton_refactor(mu, 0.0, 1.0, x.data(), v.data())) {
    mu = (mu == 0.0) ? mu_start : 10.0 * mu;
    if (!(mu < 1e12 * mu_start)) return false;
  }
  w.factor_static = true;
  return false;
}

// Static equilibrium: f(x) = 0, the minimum of the potential energy E (grad E = -f)
// with the bodies frozen at their pose.
//
// Why a trust region. Near buckling (eat.json's neck edge and lower lip while the jaw
// opens and closes) the energy has a flat or negatively curved valley: the exact K is
// indefinite, and Newton's step on any positive definite stand-in (the clamped K, or
// the exact one shifted) creeps along the valley while the largest force stays flat:
// 13 to 42 line-searched iterations a frame there (session 17). Steihaug's CG on the
// exact K finds a direction of negative curvature when one is in its Krylov space and
// follows it to the region's edge, and the ratio of the energy's actual to predicted
// fall sizes the region (Nocedal & Wright, Alg. 4.1): the iteration leaves the valley
// in steps as long as the model allows, and no step raises the energy, so it cannot
// settle on a saddle (StaticNewton.BuckledStrutReachesItsStableBranch).
//
// Why CG on an old factorization. A frame's pose moves the skin little from the last
// frame's equilibrium, so a factorization made at a nearby point (kept across
// iterations and frames) preconditions the current exact K well: CG then converges in a
// few factor solves, a Newton step on the exact K each time, instead of a new
// factorization or a chord step on the old matrix. A factorization is made when CG needed
// more than kStaleCgIterations. The region is in the preconditioner's norm, which is
// the energy norm of a nearby K: it measures a step by the elastic energy it stores.
//
// Each frame starts from the last two frames' equilibria carried with the anchor
// bodies and extrapolated (start_static_solve), its first step's radius widened to the
// old factorization's full step. After kTrustRegionSteps without convergence, the
// line-searched fallback (static_line_search) goes on from there.
RelaxResult Integrator::solve_static(SkinState& state, const BodyMotion& bodies,
                                     const RelaxConfig& config) {
  ImplicitWorkspace& w = implicit();
  w.clear_history();
  if (!w.factor_static) w.factor_valid = false;  // the dynamic steps' matrix is not this one
  RelaxResult res;
  bodies.kinematics(state.t_s, ws_.bodies);
  for (AllBodyKinematics::value_type& b : ws_.bodies) {  // frozen: the pose, at rest
    b.w_WB.setZero();
    b.v_WBo.setZero();
  }
  state.v_W.setZero();
  w.v_trial.setZero();
  start_static_solve(state);
  compute_net_forces(model_, ws_.bodies, state.x_W.data(), state.v_W.data(), w.force.data());
  ++stats_.force_evals;
  res.max_force_N = max_node_force(w.force);
  // The potential energy at the current point, carried with it (a step taken moves it
  // to the step's end, whose energy the step's test computed).
  double e0 = potential_energy(model_, ws_.bodies, state.x_W.data());
  static_trust_region(state, config, std::min(config.newton_max_iterations, kTrustRegionSteps), res,
                      e0);
  if (!res.converged && res.advance.ok() && res.steps < config.newton_max_iterations)
    static_line_search(state, config, res, e0);
  res.max_speed_mps = 0.0;
  res.newton_iterations = res.steps;
  return res;
}

// Whether the static solve ends before its next step: converged (marked in res), out of
// steps, or stopped (the net force not finite, or the run's clock; res.advance says).
bool Integrator::static_solve_ends(const SkinState& state, const RelaxConfig& config, int max_steps,
                                   RelaxResult& res) {
  if (!std::isfinite(res.max_force_N)) {
    res.advance =
        AdvanceResult{RunStatus::kDiverged, "static solve: net force is not finite", state.t_s, -1};
    return true;
  }
  if (res.max_force_N < config.force_tol_N) {
    res.converged = true;
    return true;
  }
  if (res.steps >= max_steps) return true;
  if (const StopReason stop = clock_.poll(); stop != StopReason::kNone) {
    res.advance = stop_result(stop, clock_, state.t_s);
    return true;
  }
  return false;
}

// The trust-region iterations of solve_static (above), at most max_steps in all, from
// the point in state.x_W whose force is in w.force and energy in e0.
void Integrator::static_trust_region(SkinState& state, const RelaxConfig& config, int max_steps,
                                     RelaxResult& res, double& e0) {
  ImplicitWorkspace& w = *implicit_;
  const double force_norm_start = w.force.norm();
  bool exact_assembled = false;  // A holds the exact K at state.x_W
  bool try_exact = true;         // this frame's factorizations try the exact K first
  bool widen = true;             // the frame's first step may reach the old factor's full step
  TrustRegionRequest request;    // its relative tolerance is set at each step
  request.node_residual_N = kStaticNodeResidualShare * config.force_tol_N;
  request.max_iterations =
      w.matrix.kind() == LinearSolverKind::kCg ? kMaxCgBlockJacobi : kMaxCgDirect;
  for (;;) {
    if (static_solve_ends(state, config, max_steps, res)) break;
    const bool fresh = !w.factor_valid;
    if (fresh) {
      exact_assembled = factor_static_preconditioner(state.x_W, try_exact);
      if (!w.factor_valid) break;  // not converged, reported
    }
    if (!exact_assembled) {
      w.matrix.set_clamp(false);
      w.matrix.assemble(ws_.bodies, state.x_W.data(), w.v_trial.data(), 0.0, 0.0, 1.0);
      exact_assembled = true;
    }
    // The forcing term falls with the force (Eisenstat & Walker's idea, in its simplest
    // form): superlinear convergence near the solution, cheap solves far from it.
    request.relative_tolerance = std::min(kStaticForcing, w.force.norm() / force_norm_start);
    request.radius = w.static_radius;
    request.widen_to_first_step = widen;
    const TrustRegionStep tr = w.matrix.minimize_in_trust_region(w.force, request, w.delta);
    ++res.steps;
    ++stats_.newton_iterations;
    stats_.linear_solves += tr.iterations;
    stats_.cg_iterations += tr.iterations;
    if (tr.end == TrustRegionEnd::kFailed) {
      if (fresh) break;        // not converged, reported
      w.factor_valid = false;  // an old factorization failed: a new one
      continue;
    }
    widen = false;
    w.static_radius = tr.radius;
    w.x_new = state.x_W + w.delta;
    compute_net_forces(model_, ws_.bodies, w.x_new.data(), state.v_W.data(), w.rhs.data());
    ++stats_.force_evals;
    const double f1 = max_node_force(w.rhs);
    const double e1 = potential_energy(model_, ws_.bodies, w.x_new.data());
    // Where the predicted fall is within the energy's round-off (near convergence),
    // the ratio is noise: a step is taken when it lowers the force without raising the
    // energy beyond round-off, and the radius stays (else it shrinks, so that the next
    // solve is not this one again).
    const double e_roundoff = 1e-10 * std::abs(e0) + 1e-15;
    bool taken = false;
    double f_taken = f1, e_taken = e1;
    if (std::isfinite(f1) && std::isfinite(e1) && tr.model_decrease_J <= e_roundoff) {
      taken = f1 < res.max_force_N && e1 <= e0 + e_roundoff;
      if (!taken) w.static_radius = kShrinkRatio * tr.step_norm;
    } else {
      const double rho =
          std::isfinite(f1) && std::isfinite(e1) ? (e0 - e1) / tr.model_decrease_J : -1.0;
      taken = rho >= kAcceptRatio;
      if (taken && rho < kShrinkRatio) {
        w.static_radius = kShrinkRatio * tr.step_norm;
      } else if (rho > kGrowRatio && tr.end != TrustRegionEnd::kConverged &&
                 tr.end != TrustRegionEnd::kIterationLimit) {
        w.static_radius = 2.0 * tr.radius;
      }
      // A rejected step backtracks along itself before the region shrinks and CG runs
      // again (Nocedal & Yuan 1998): a trial point costs a force and an energy
      // evaluation, a new CG solve several factor solves.
      double s_try = 1.0;
      for (int k = 0; k < kMaxBacktracks && !taken; ++k) {
        s_try *= 0.5;
        w.x_new = state.x_W + s_try * w.delta;
        const double pred = s_try * tr.slope_J - 0.5 * s_try * s_try * tr.curvature_J;
        const double e_s = potential_energy(model_, ws_.bodies, w.x_new.data());
        if (!(pred > 0.0) || !std::isfinite(e_s) || (e0 - e_s) < kAcceptRatio * pred) continue;
        compute_net_forces(model_, ws_.bodies, w.x_new.data(), state.v_W.data(), w.rhs.data());
        ++stats_.force_evals;
        f_taken = max_node_force(w.rhs);
        e_taken = e_s;
        taken = std::isfinite(f_taken);
      }
      if (!taken || s_try < 1.0) w.static_radius = s_try * tr.step_norm;
    }
    if (taken) {
      state.x_W.swap(w.x_new);
      w.force.swap(w.rhs);
      res.max_force_N = f_taken;
      e0 = e_taken;
      exact_assembled = false;
    }
    if (tr.iterations > kStaleCgIterations || tr.end == TrustRegionEnd::kIterationLimit)
      w.factor_valid = false;
  }
}

// The fallback of solve_static: Newton with an Armijo line search on a positive definite
// stand-in for K, the static solve of sessions 13 to 17. Where the exact K stays strongly
// indefinite along a long path (the default face's start at rest, from its unloaded mesh
// under gravity and its anchors), the trust region's steps stay short: every radius that
// reaches past the model's range is a negative-curvature step into it, and the 50
// iterations ran out at 2e-3 N, where this iteration converges in 12. It runs from where
// the trust region stopped, with the iterations left. Its rules:
// - K is the clamped one to start with; where a full step on a fresh clamped K does not
//   halve the force, the exact one, and where that is not positive definite the exact
//   one shifted by s M (s = 1e-3, 1e-2, 1e-1 of the stiffest omega^2; Levenberg-
//   Marquardt), else the clamped one again (regularized by mu M if singular);
// - an old factorization's full step is taken when it lowers the force, or lowers the
//   energy by kStaleDescent of its linear prediction (Armijo; slow descent along a
//   buckling valley, for at most kMaxSlowStaticSteps steps in a row), and kept while its
//   rate predicts at most kMaxPredictedStaticIterations more iterations;
// - no step raises the energy beyond its round-off.
void Integrator::static_line_search(SkinState& state, const RelaxConfig& config, RelaxResult& res,
                                    double& e0) {
  ImplicitWorkspace& w = *implicit_;
  w.factor_valid = false;  // the trust region's preconditioner may be the exact K
  bool static_exact = false;
  // Regularization mu M for a singular K (a free or crumpled part): mu in 1/s^2, grown
  // tenfold per failed factorization from a millionth of the stiffest omega^2.
  const double mu_start = 1e-6 * w.omega2_bound;
  double mu = 0.0;
  int slow_steps = 0;    // slow descent steps taken in a row on the current K
  bool shifted = false;  // the factorization is the exact K + shift M, shift > 0
  for (;;) {
    if (static_solve_ends(state, config, config.newton_max_iterations, res)) break;
    const bool fresh = !w.factor_valid;
    if (fresh) {
      slow_steps = 0;
      // The exact Hessian once the clamped one was seen to converge slowly; where it is
      // not positive definite (a compressed region near buckling), the exact one
      // shifted by s M, s = 1e-3, 1e-2, 1e-1 of the stiffest omega^2 (Levenberg-
      // Marquardt: its step still descends and keeps the exact curvature elsewhere);
      // else the clamped K (regularized if need be). On eat.json's 91 frames (then on
      // face.glb, 38494c8): clamped only, 480 iterations and a frame not converged; exact or
      // clamped, 241 and 125 factorizations (40 of them exact ones that failed); with
      // the shifts, a hand-back to the clamped K and the energy test, 180 and 51.
      bool exact_ok = false;
      shifted = false;
      if (static_exact) {
        double shift = 0.0;
        for (int attempt = 0; attempt < kExactShifts && !exact_ok; ++attempt) {
          exact_ok = newton_refactor(shift, 0.0, 1.0, state.x_W.data(), state.v_W.data(),
                                     /*exact=*/true);
          shifted = exact_ok && shift > 0.0;
          shift = (shift == 0.0) ? 1e3 * mu_start : 10.0 * shift;
        }
      }
      if (!exact_ok) {
        static_exact = false;
        while (!newton_refactor(mu, 0.0, 1.0, state.x_W.data(), state.v_W.data())) {
          mu = (mu == 0.0) ? mu_start : 10.0 * mu;
          if (!(mu < 1e12 * mu_start)) break;
        }
      }
      if (!w.factor_valid) break;  // not converged, reported
      w.factor_static = true;
    }
    ++res.steps;
    ++stats_.newton_iterations;
    ++stats_.linear_solves;
    const bool solved = w.matrix.solve(w.force, w.delta);
    stats_.cg_iterations += w.matrix.last_cg_iterations();
    if (!solved) {
      if (fresh) break;
      w.factor_valid = false;  // an old factorization failed: a new one
      continue;
    }
    const double f0 = res.max_force_N;
    // A step is taken only if it does not raise the energy (beyond its round-off): a
    // fall of the force alone would let Newton settle on a saddle, an equilibrium the
    // skin would buckle away from (BuckledStrutReachesItsStableBranch).
    const double e_roundoff = 1e-10 * std::abs(e0) + 1e-15;
    if (!fresh) {  // an old K: its full step, or a new K at this point
      w.x_new = state.x_W + w.delta;
      compute_net_forces(model_, ws_.bodies, w.x_new.data(), state.v_W.data(), w.rhs.data());
      ++stats_.force_evals;
      const double f1 = max_node_force(w.rhs);
      // Keep it while its rate theta = f1 / f0 reaches the tolerance within
      // kMaxPredictedStaticIterations more solves; else refactor next.
      w.factor_valid =
          std::isfinite(f1) && iterations_to_tolerance(f1 / config.force_tol_N, f1 / f0) <=
                                   kMaxPredictedStaticIterations;
      bool taken = false;
      if (std::isfinite(f1)) {
        const double e1 = potential_energy(model_, ws_.bodies, w.x_new.data());
        const bool falls = f1 < f0 && e1 <= e0 + e_roundoff;
        const double slope = -w.force.dot(w.delta);  // < 0: K is positive definite
        const bool descends = !falls && slope < 0.0 && e1 <= e0 + kStaleDescent * slope;
        if (descends) w.factor_valid = ++slow_steps <= kMaxSlowStaticSteps;
        if (falls || descends) {
          state.x_W.swap(w.x_new);
          w.force.swap(w.rhs);
          res.max_force_N = f1;
          e0 = e1;
          taken = true;
        }
      }
      // A dropped step leaves the iterate where it was, so the same K would give the
      // same step again: refactor here. (A full step that lowered the force but raised
      // the energy, with a rate that still predicted convergence, was recomputed until
      // the iteration limit: eat.json's frame at 0.7 s spent 27 of its 50 iterations so.)
      if (!taken) w.factor_valid = false;
      continue;
    }
    // Backtracking (Armijo) on E along delta; slope dE = -f . delta.
    const double slope = -w.force.dot(w.delta);
    bool taken = false;
    double alpha = 2.0;
    for (int halving = 0; halving < 30 && !taken; ++halving) {
      alpha *= 0.5;
      w.x_new = state.x_W + alpha * w.delta;
      const double e1 = potential_energy(model_, ws_.bodies, w.x_new.data());
      compute_net_forces(model_, ws_.bodies, w.x_new.data(), state.v_W.data(), w.rhs.data());
      ++stats_.force_evals;
      const double f1 = max_node_force(w.rhs);
      if (e1 <= e0 + 1e-4 * alpha * std::min(slope, 0.0) || (f1 < f0 && e1 <= e0 + e_roundoff)) {
        state.x_W.swap(w.x_new);
        w.force.swap(w.rhs);
        res.max_force_N = f1;
        e0 = e1;
        taken = true;
      }
    }
    if (!taken) break;  // no decrease along a fresh direction: reported as not converged
    // A damped step was far from the solution: its K is no model of the next point's.
    if (alpha < 1.0) w.factor_valid = false;
    // A full step on a fresh clamped K that did not even halve the force: the clamp
    // (compressed springs' transverse stiffness set to 0 instead of negative) is what
    // makes it linear; near a stable equilibrium the exact K is positive definite and
    // Newton quadratic, so the next factorization tries it.
    // And the other way: a shifted exact K whose full step was as slow (its shift
    // damps the soft modes of a crumpled or free part) hands back to the clamped one.
    if (alpha == 1.0 && res.max_force_N > kSlowStaticRate * f0 && (!w.matrix.exact() || shifted)) {
      static_exact = !w.matrix.exact();
      w.factor_valid = false;
    }
    mu = 0.0;
  }
}

}  // namespace jawsim
