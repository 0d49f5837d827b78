// The L-stable implicit methods for the skin, M x'' = f(t, x, x'), and the start of rest
// mode's static solve (the solve itself: static_solve.cpp).
//
// Both methods are written as one nonlinear system in the end velocity v+:
//   x+ = x_hat + gamma v+,   M (v+ - v_hat) = gamma f(t+, x+, v+),
// backward Euler: x_hat = x_n, v_hat = v_n, gamma = h;
// variable-step BDF2 (omega = h / h_prev, shared/reference/implicit.md):
//   x_hat = a1 x_n - a2 x_{n-1}, v_hat = a1 v_n - a2 v_{n-1}, gamma = beta h,
//   a1 = (1 + omega)^2 / (1 + 2 omega), a2 = omega^2 / (1 + 2 omega),
//   beta = (1 + omega) / (1 + 2 omega),
// started with a backward Euler step and kept zero-stable by omega <= 2 (< 1 + sqrt 2).
//
// Newton on r(v+) = M (v+ - v_hat) - gamma f: A dv = -r with
//   A = M + gamma D + gamma^2 K   (newton_matrix.hpp: the dashpot position term dropped,
// K exact where that keeps A positive definite, else clamped at compression, so A is
// SPD; the iteration still converges to the exact step, since only the residual defines
// the solution). Each Newton step is globalized by halving it until |r|_{M^-1} falls:
// a flat membrane at rest length has no transverse stiffness, and a full step from its
// soft linearisation overshoots. Convergence test (Hairer & Wanner, RADAU5): with the
// contraction theta = |dx_k| / |dx_{k-1}| and eta = theta / (1 - theta), the remaining
// error is about eta |dx_k|; the first iteration uses the last step's eta^0.8. Norm: the
// RMS over nodes of the position increment gamma |dv| over the tolerance (newton_tol_m,
// and in adaptive runs a tenth of atol + rtol |x|), so 1 means "converged", the same
// kind of norm as the accuracy asked of a run (mm RMS over nodes). It is guarded by the
// largest single increment: no node's remaining error estimate above kNodeGuard
// tolerances. Why RMS: with the largest increment as the norm, on chew.json one node at
// a time (at the lips or the mouth corner, where compressed springs make the clamped
// matrix much stiffer than the true Jacobian in a local mode) held whole steps at
// theta = 0.8 to 0.95 for up to 30 iterations after every other node had converged.
// Why the guard, at 3: the skin at the lips can settle into one of nearby states (a
// compressed membrane buckles one way or the other), and a node left far from converged
// can tip it. On chew.json with a guard of 10, newton_tol_m 4e-5 put the skin 0.075 mm
// from the reference and 6e-5 0.14 mm (3e-5: 0.048); with 3, 3e-5 and 6e-5 both stay at
// 0.048.
//
// Reuse rule (modified Newton): a Cholesky factorization (ldlt, cholmod) is kept across
// iterations and steps while it converges, since one costs about 14 solves with a force
// evaluation each on the default face (CHOLMOD, measured in a chew.json run). It is
// redone at the current iterate, before moving, when the step's gamma differs from the
// factored one by more than 20 %, when an old factorization's increment grows
// (theta > 1) or its full step does not lower |r|, after a damped (line-searched) step,
// and when an old factorization's contraction predicts more than
// kMaxPredictedIterations further iterations to convergence, log(eta |dx_k|) /
// log(1 / theta), than the rate a new matrix showed last time (theta_new, the first
// rate measured after the last factorization): a slow rate then costs more solves than
// a factorization does. Against that rate, not against zero: where even a new matrix
// contracts slowly (the clamp at compressed springs), refactoring would not help, and
// each one would be followed by the next (a torn sheet in bench_skin made ten per
// step). On chew.json (BDF2 at 1/60 s) this rule and the RMS norm take the run from 756
// iterations and 39 factorizations to 464 and 34, the skin within the same 0.05 mm RMS
// of the converged reference. newton_max_iterations bounds the iteration.
//
// Secant pairs (L-BFGS on the factorization, secant_history.hpp): each accepted
// iterate adds the pair (s, y) = (move in v+, change of r), and every solve applies the
// last kSecantPairs pairs of the attempt (since its last factorization) on top of the
// factorization by the two-loop recursion. An old factorization misses the Hessian
// only in the few directions the motion changed (springs at the lips and corners whose
// clamped transverse stiffness switched); the pairs learn those directions from the
// iteration itself, so the old matrix keeps converging where modified Newton would
// slow down and refactor. On chew.json (BDF2 at 1/60 s) 5 pairs take it from 464
// iterations and 34 factorizations to 426 and 8 (3 pairs: 378 and 25; 8: as 5), the
// skin 0.045 mm from the reference; eat.json is unchanged (8 factorizations either
// way). Where the increment still grows (the pairs could not keep the old matrix
// contracting), the new matrix runs the rest of the attempt without pairs: on the fine
// face, whose light nodes change the Hessian faster than pairs track, pairs taken after
// such a refactor cost more factorizations than they saved (0.9 s of chew on
// face_fine.glb: plain 293 iterations and 106 factorizations, pairs throughout 342 and
// 134, this rule 310 and 105; on the default face it keeps 426 and 8). An attempt that
// fails with an old factorization or with pairs is retried once as plain modified
// Newton on a new matrix. CG makes a new
// matrix every iteration (assembly costs about a force evaluation): full, inexact
// Newton. A matrix made at the current iterate that finds no descent fails the attempt.
//
// The exact matrix, once per attempt (as rest mode's static solve does): modified Newton
// on a matrix A~ converges at the rate of the largest |1 - lambda| of A~^-1 A, and the
// clamp drops the compressed springs' negative transverse stiffness, so near buckling
// (a compressed edge whose A has an eigenvalue near 0) even a new clamped matrix
// contracts at a rate near 1. When an accepted full step contracts slower than
// kSlowDynamicRate, the next matrix is the exact A = M + gamma D + gamma^2 K at the
// iterate, which Newton converges on quadratically, wherever it is positive definite
// (the mass term M usually makes it so); where it is not, a clamped one. Measured on
// eat_and_chew_face.json (the coarse head) with broad gonion and zygion pads: its step at
// t = 0.35 s (the neck's free edge under the chin, compressed as the jaw starts to open)
// contracted at 0.73 and then 0.97 on a new clamped matrix and failed its 30 iterations
// at eta |dx| = 1.1 tolerances; with the exact matrix from the first slow rate it
// converges in 5 (on session 13's head the same step took 16 iterations, now 9). Over
// that whole scene on session 13's head: 803 -> 721 iterations, 116 -> 134
// factorizations, the same CPU; chew.json is unchanged (110 and 4), and chew.json on
// face_fine.glb takes 241 iterations and 88 factorizations instead of 269 and 72 at
// about the same CPU (36 against 38 s). The exact matrix's first step is not judged by
// the reuse rule: it came from a matrix of another kind, so it shows no rate.
//
// Error estimate (adaptive): Milne's device, the corrector against an explicit
// predictor of the same order. Backward Euler against x_n + h v_n (explicit Euler):
// their local errors are +h^2 x''/2 and -h^2 x''/2, so err = (x+ - x_pred) / 2. BDF2
// against the quadratic through x_{n-1}, x_n with slope v_n at t_n: the predictor's
// error is -x''' P / 6 with P = h^2 (h + h_prev), BDF2's +x''' Q / 6 with
// Q = a2 (h + h_prev)^3 - a1 h^3 (the formula's residual on t^3), so
// err = Q / (Q + P) (x+ - x_pred) (2/5 at constant step). The predictor is also
// Newton's initial guess. Its cost is nothing: no extra force evaluation, no extra solve.
// Step doubling would cost three implicit steps per accepted one.

#include "implicit_workspace.hpp"
#include "jawsim/lattice/forces.hpp"
#include "jawsim/lattice/integrator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace jawsim {

namespace {

constexpr double kGammaChange = 0.2;             // refactor when gamma moved more than this
constexpr double kBdf2MaxRatio = 2.0;            // omega cap (zero-stable below 1 + sqrt 2)
constexpr double kCgErrorShare = 0.1;            // CG's error below 0.1 x Newton tolerance
constexpr double kNewtonKappa = 0.1;             // adaptive: Newton error below 0.1 x tolerance
constexpr int kMaxHalvings = 8;                  // line search: smallest step 1/256 of Newton's
constexpr double kNodeGuard = 3.0;               // no node's remaining error above 3 tolerances
constexpr double kMaxPredictedIterations = 4.0;  // beyond: refactor (the reuse rule)
constexpr int kSecantPairs = 5;                  // L-BFGS pairs on a factorization
constexpr double kSlowDynamicRate = 0.6;         // dynamic: slower steps try the exact A once

// Newton iterations until eta |dx| <= 1 at the contraction theta = eta / (1 + eta),
// from the current scaled increment `norm` (Hairer & Wanner's estimate).
double predicted_iterations(double eta, double norm) {
  if (!(eta < 1e9)) return 1e9;  // not contracting
  return iterations_to_tolerance(eta * norm, eta / (1.0 + eta));
}

// The last two states x1 (at the poses from1) and x0 (at from0) carried to the poses `to`
// with their anchor bodies (AnchorTransport) and extrapolated linearly there:
// carried1 = T(x1), out = carried1 + omega (carried1 - T(x0)). The fixed step's predictor
// and the static solve's start both take it. No allocation (sizes as x1).
void carry_and_extrapolate(const AnchorTransport& transport, const AllBodyKinematics& to,
                           const Eigen::VectorXd& x1, const AllBodyKinematics& from1,
                           const Eigen::VectorXd& x0, const AllBodyKinematics& from0, double omega,
                           Eigen::VectorXd& carried1, Eigen::VectorXd& out) {
  carried1 = x1;
  transport.apply(from1, to, carried1.data());
  out = x0;
  transport.apply(from0, to, out.data());
  out = carried1 + omega * (carried1 - out);
}

std::string format(const char* fmt, double a, double b) {
  char buf[200];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

}  // namespace

ImplicitWorkspace::ImplicitWorkspace(const SkinModel& model, LinearSolverKind kind)
    : matrix(model, kind),
      secants(kind == LinearSolverKind::kCg ? 0 : kSecantPairs,
              3 * static_cast<Eigen::Index>(model.node_count())),
      omega2_bound(std::pow(gershgorin_omega_max(model), 2)),
      transport(model) {
  const Eigen::Index n3 = 3 * static_cast<Eigen::Index>(model.node_count());
  for (Eigen::VectorXd* b :
       {&x_hat, &v_hat, &x_new, &v_new, &x_pred, &force, &rhs, &delta, &x_trial, &v_trial,
        &x_static_prev, &rhs_trial, &x_prev, &v_prev, &x_n, &secant_s, &secant_y, &secant_work}) {
    *b = Eigen::VectorXd::Zero(n3);
  }
}

ImplicitWorkspace& Integrator::implicit() {
  if (!implicit_) {
    implicit_ = std::make_unique<ImplicitWorkspace>(model_, config_.linear_solver);
    implicit_->matrix.set_cg_tolerance(config_.cg_tolerance);
  }
  return *implicit_;
}

bool Integrator::newton_refactor(double c_M, double c_D, double c_K, const double* x,
                                 const double* v, bool exact) {
  ImplicitWorkspace& w = *implicit_;
  // The clamped stiffness (transverse factor max(0, 1 - r/L)), never the exact one: on
  // the face the exact matrix changes so much from step to step (compressed springs'
  // negative transverse stiffness comes and goes) that its factorization is seldom
  // reusable. Measured on chew.json (BDF2 at 1/60 s, 1 s simulated, CHOLMOD): exact
  // first, clamped where indefinite, 67 factorizations and 5.6 s CPU; always clamped, 26
  // and 3.1 s. The iteration still converges to the exact step: only the residual
  // defines it.
  w.matrix.set_clamp(!exact);
  w.matrix.assemble(ws_.bodies, x, v, c_M, c_D, c_K);
  ++stats_.factorizations;
  w.factor_valid = w.matrix.factorize();
  w.factor_static = false;  // solve_static marks its own
  return w.factor_valid;
}

// One attempt at a step of h from state: on success x_new, v_new hold the step and err
// its scaled local error estimate (0 in fixed-step runs); on failure `why` says why.
bool Integrator::implicit_attempt(const SkinState& state, const BodyMotion& bodies, double h,
                                  double& err, std::string& why) {
  ImplicitWorkspace& w = implicit();
  const bool reused = w.factor_valid;
  if (implicit_attempt_once(state, bodies, h, /*use_secants=*/true, err, why)) return true;
  // An old factorization, or secant pairs on a matrix, can fail where a new matrix
  // alone converges: one more try, plain modified Newton on a matrix made at the
  // predictor (factor_valid is false now), before the step is given up.
  return (reused || w.secants_applied) &&
         implicit_attempt_once(state, bodies, h, /*use_secants=*/false, err, why);
}

bool Integrator::implicit_attempt_once(const SkinState& state, const BodyMotion& bodies, double h,
                                       bool use_secants, double& err, std::string& why) {
  ImplicitWorkspace& w = implicit();
  const int n3 = 3 * model_.node_count();
  const bool bdf2 = config_.method == Method::kBdf2 && w.has_previous;
  double gamma = h, err_factor = 0.5;
  if (bdf2) {
    const double h1 = state.t_s - w.t_prev;
    const double omega = h / h1;
    const double a1 = (1 + omega) * (1 + omega) / (1 + 2 * omega);
    const double a2 = omega * omega / (1 + 2 * omega);
    gamma = h * (1 + omega) / (1 + 2 * omega);
    w.x_hat = a1 * state.x_W - a2 * w.x_prev;
    w.v_hat = a1 * state.v_W - a2 * w.v_prev;
    const double P = h * h * (h + h1);
    const double Q = a2 * std::pow(h + h1, 3) - a1 * h * h * h;
    err_factor = Q / (Q + P);
    // The quadratic through x_{n-1} and x_n with slope v_n at t_n, at t_n + h.
    const double c = 1.0 / (h1 * h1);
    w.x_pred = state.x_W + h * state.v_W + (h * h * c) * (w.x_prev - state.x_W + h1 * state.v_W);
  } else {
    w.x_hat = state.x_W;
    w.v_hat = state.v_W;
    w.x_pred = state.x_W + h * state.v_W;
  }
  // Initial guess of a fixed step after the first: the last two states carried to the
  // new pose with their anchor bodies (AnchorTransport), y = T x, and extrapolated
  // linearly there, x0 = y_n + omega (y_n - y_prev). The bodies' own motion over the step
  // is known exactly before it is taken; only the skin's motion relative to them is
  // guessed, and from positions alone: the polynomial predictor's h v_n term carries each
  // step's Newton error on into the next guess (v = (x - x_hat) / gamma), which at a
  // tolerance of 6e-5 m made chew.json take 92 factorizations instead of 5. On chew.json
  // (BDF2 at 1/30 s): 152 Newton iterations instead of 179. The adaptive steps keep the
  // polynomial predictor, whose difference from the step is their error estimate.
  const double t1 = state.t_s + h;
  bodies.kinematics(t1, ws_.bodies);
  if (!config_.adaptive && w.has_previous) {
    const double omega = h / (state.t_s - w.t_prev);
    bodies.kinematics(state.t_s, w.bodies_n);
    if (w.history_at_rest) {
      w.bodies_prev = w.bodies_n;  // the bodies were where they are now
    } else {
      bodies.kinematics(w.t_prev, w.bodies_prev);
    }
    carry_and_extrapolate(w.transport, ws_.bodies, state.x_W, w.bodies_n, w.x_prev, w.bodies_prev,
                          omega, w.x_trial, w.x_pred);
  }
  // Initial guess: the predictor.
  w.v_new = (w.x_pred - w.x_hat) / gamma;
  w.x_new = w.x_pred;

  // CG need not solve more exactly than a tenth of the Newton tolerance (in v+: the
  // position increment is gamma delta); adaptive runs' tolerances vary by node and keep
  // the relative stop alone.
  if (w.matrix.kind() == LinearSolverKind::kCg) {
    w.matrix.set_cg_error_stop(config_.adaptive ? 0.0
                                                : kCgErrorShare * config_.newton_tol_m / gamma);
  }
  auto tolerance = [&](Eigen::Index d) {
    double tol = config_.newton_tol_m;
    if (config_.adaptive) {
      tol = std::min(tol, kNewtonKappa * (config_.atol_m + config_.rtol * std::abs(w.x_new[d])));
    }
    return tol;
  };
  // The matrix is "fresh" when it was made at the current iterate. CG's "factorization"
  // (assembly and the block-Jacobi inverse) costs about one force evaluation, so with CG
  // every iteration gets a fresh matrix (full Newton); a Cholesky factorization costs
  // tens of solves, so it is kept while it contracts.
  const bool cheap_matrix = w.matrix.kind() == LinearSolverKind::kCg;
  bool fresh = false;
  bool rate_of_new_matrix = false;  // the next rate measured is a new matrix's first
  bool exact_tried = false;         // the attempt made its one exact matrix
  bool exact_unjudged = false;      // ... and has not measured its rate yet
  double last_full_norm = 0.0;      // the last full step's scaled increment
  auto refactor_here = [&](bool exact = false) {
    if (!newton_refactor(1.0, gamma, gamma * gamma, w.x_new.data(), w.v_new.data(), exact)) {
      why = format("the Newton matrix is not positive definite at t = %.9g s (h = %.3g s)", t1, h);
      return false;
    }
    w.gamma_factored = gamma;
    w.secants.clear();  // pairs refine an old matrix; a new one starts without
    fresh = true;
    rate_of_new_matrix = true;
    return true;
  };
  if (cheap_matrix || !w.factor_valid || std::abs(gamma / w.gamma_factored - 1.0) > kGammaChange) {
    if (!refactor_here()) return false;
  }
  // r = M (v+ - v_hat) - gamma f(x_hat + gamma v+, v+); rhs = -r; returns |r| in the
  // M^-1 norm (the line search's merit).
  auto residual = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& v, Eigen::VectorXd& rhs) {
    compute_net_forces(model_, ws_.bodies, x.data(), v.data(), w.force.data());
    ++stats_.force_evals;
    double sum = 0.0;
    for (int d = 0; d < n3; ++d) {
      rhs[d] = gamma * w.force[d] - model_.mass_kg[d / 3] * (v[d] - w.v_hat[d]);
      sum += rhs[d] * rhs[d] * model_.inv_mass[d / 3];
    }
    return std::sqrt(sum);
  };
  // The incremental potential whose gradient in v+ is r (Martin et al. 2011, Gast et
  // al. 2015), with the dampers as the Rayleigh dissipation gamma/2 sum kd (w . u)^2 +
  // gamma/2 c |v|^2 (its gradient drops the dashpot direction's derivative, as A does):
  //   Phi(v+) = 1/2 (v+ - v_hat)^T M (v+ - v_hat) + E(x_hat + gamma v+) + dissipation.
  // A is SPD, so -A^-1 r is a descent direction of Phi whatever the clamp dropped: the
  // line search on Phi always finds a decrease, where one on |r| may not.
  auto incremental_potential = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& v, double g) {
    double phi = potential_energy(model_, ws_.bodies, x.data());
    double kinetic = 0.0, dissipation = 0.0;
    for (int d = 0; d < n3; ++d) {
      const double dv = v[d] - w.v_hat[d];
      kinetic += model_.mass_kg[d / 3] * dv * dv;
      dissipation += model_.node_damping * v[d] * v[d];
    }
    for (const Spring& sp : model_.springs) {
      if (sp.kd == 0.0) continue;
      const Eigen::Vector3d l = x.segment<3>(3 * sp.a) - x.segment<3>(3 * sp.b);
      const double len = l.norm();
      if (!(len > 0.0)) continue;
      const double along = (v.segment<3>(3 * sp.a) - v.segment<3>(3 * sp.b)).dot(l) / len;
      dissipation += sp.kd * along * along;
    }
    for (const Anchor& an : model_.anchors) {
      if (an.kd == 0.0) continue;
      Vec3 p_WQ, v_WQ;
      ws_.bodies[static_cast<int>(an.body)].point_motion(an.p_BQ, p_WQ, v_WQ);
      const Eigen::Vector3d l = x.segment<3>(3 * an.node) - p_WQ;
      const double len = l.norm();
      if (!(len > 0.0)) continue;
      const double along = (v.segment<3>(3 * an.node) - v_WQ).dot(l) / len;
      dissipation += an.kd * along * along;
    }
    return 0.5 * kinetic + phi + 0.5 * g * dissipation;
  };
  // The position increment gamma |delta| over its tolerance: RMS over nodes (returned)
  // and the largest component (in largest_increment, for the node guard).
  double largest_increment = 0.0;
  const double nodes = std::max(1, model_.node_count());
  auto scaled_increment = [&]() {
    double largest = 0.0, sum = 0.0;
    for (int d = 0; d < n3; ++d) {
      const double e = std::abs(gamma * w.delta[d]) / tolerance(d);
      largest = std::max(largest, e);
      sum += e * e;
    }
    largest_increment = largest;
    return std::sqrt(sum / nodes);
  };
  // delta = -H r: H the factorization's inverse, refined by the attempt's secant pairs.
  auto solve_newton_system = [&]() {
    ++stats_.linear_solves;
    w.delta = w.rhs;
    w.secants_applied = w.secants_applied || w.secants.size() > 0;
    return w.secants.apply(w.delta, w.secant_work,
                           [&](const Eigen::VectorXd& in, Eigen::VectorXd& out) {
                             const bool ok = w.matrix.solve(in, out);
                             stats_.cg_iterations += w.matrix.last_cg_iterations();
                             return ok;
                           });
  };
  w.secants.clear();
  w.secants_applied = false;
  double r_norm = residual(w.x_new, w.v_new, w.rhs);
  double norm_previous = 0.0;
  // Convergence (Hairer & Wanner): the remaining error is about eta |dx_k|, eta =
  // theta / (1 - theta) with theta the rate |dx_k| / |dx_k-1|; the first iteration has no
  // rate and uses the last attempt's memory.
  auto error_factor = [&](double norm) {
    if (!(norm_previous > 0.0)) return std::pow(std::max(w.eta, 1e-16), 0.8);
    const double theta = norm / norm_previous;
    return theta < 1.0 ? theta / (1.0 - theta) : 1e10;
  };
  auto note_rate = [&](double norm) {  // the first rate of a new matrix, for the reuse rule
    if (!(norm_previous > 0.0)) return;
    if (rate_of_new_matrix) w.theta_new = std::min(norm / norm_previous, 0.99);
    rate_of_new_matrix = false;
  };
  auto converged = [&](double eta, double norm) {
    return (eta * norm <= 1.0 && eta * largest_increment <= kNodeGuard) || norm <= 1e-3;
  };
  auto finish = [&](double eta) {  // x_new, v_new are the step: its error estimate
    w.eta = eta;
    err = 0.0;
    if (!config_.adaptive) return;
    double sum = 0.0;
    for (int d = 0; d < n3; ++d) {
      const double scale =
          config_.atol_m + config_.rtol * std::max(std::abs(state.x_W[d]), std::abs(w.x_new[d]));
      const double e = err_factor * (w.x_new[d] - w.x_pred[d]) / scale;
      sum += e * e;
    }
    err = n3 > 0 ? std::sqrt(sum / n3) : 0.0;
  };
  for (int k = 0; k < config_.newton_max_iterations; ++k) {
    ++stats_.newton_iterations;
    // A solve that fails with an old factorization gets one retry with a new one.
    bool solved = solve_newton_system();
    if (!solved && !fresh) {
      if (!refactor_here()) return false;
      solved = solve_newton_system();
    }
    if (!solved) {
      w.factor_valid = false;
      why = format("the linear solve failed at t = %.9g s (h = %.3g s)", t1, h);
      return false;
    }
    const double full_norm = scaled_increment();
    // An old matrix whose increment grows no longer contracts: make one at this iterate
    // before moving (a damped step along its direction leads astray: the membrane's
    // transverse stiffness, zero at rest length, changes fast with the stretch).
    if (!fresh && norm_previous > 0.0 && full_norm > norm_previous) {
      use_secants = false;  // the pairs could not keep it contracting: not on the new one
      if (!refactor_here()) return false;
      continue;
    }
    // A full step within the tolerance (full_norm <= 1) is taken whatever its residual
    // does (the decrease test below lets it through), so when it passes the convergence
    // test as well the attempt ends here, without the force evaluation at its end, which
    // only that test would read (Hairer & Wanner's simplified Newton stops so too). The
    // states are bit for bit those of the full path; on chew.json 206 -> 110 force
    // evaluations, most steps converging on their first iteration.
    if (full_norm <= 1.0) {
      const double eta = error_factor(full_norm);
      if (converged(eta, full_norm)) {
        note_rate(full_norm);
        w.v_new += w.delta;
        w.x_new = w.x_hat + gamma * w.v_new;
        finish(eta);
        return true;
      }
    }
    // The full step first: the trial's residual is the next iteration's, so an accepted
    // full step costs one force evaluation. It is taken when |r| falls, or when it is
    // already below the tolerance (near the solution round-off hides the change).
    w.v_trial = w.v_new + w.delta;
    w.x_trial = w.x_hat + gamma * w.v_trial;
    double r_trial = residual(w.x_trial, w.v_trial, w.rhs_trial);
    bool decreased = std::isfinite(r_trial) && (r_trial < r_norm || full_norm <= 1.0);
    if (!decreased && !fresh) {  // an old matrix: try a better one, unmoved
      if (!refactor_here()) return false;
      continue;
    }
    // A fresh matrix's direction descends Phi (A is SPD): backtrack, Armijo on Phi or a
    // fall of |r|, halving at most kMaxHalvings times.
    double alpha = 1.0;
    if (!decreased) {
      const double phi0 = incremental_potential(w.x_new, w.v_new, gamma);
      const double slope = -w.rhs.dot(w.delta);  // dPhi/dalpha at 0 (r is Phi's gradient)
      for (int halving = 1; halving <= kMaxHalvings && !decreased; ++halving) {
        alpha *= 0.5;
        w.v_trial = w.v_new + alpha * w.delta;
        w.x_trial = w.x_hat + gamma * w.v_trial;
        r_trial = residual(w.x_trial, w.v_trial, w.rhs_trial);
        const double phi1 = incremental_potential(w.x_trial, w.v_trial, gamma);
        decreased = std::isfinite(r_trial) && std::isfinite(phi1) &&
                    (phi1 <= phi0 + 1e-4 * alpha * std::min(slope, 0.0) || r_trial < r_norm);
      }
      if (!decreased) break;  // no descent along a fresh direction: fails below
    }
    w.v_new.swap(w.v_trial);
    w.x_new.swap(w.x_trial);
    w.rhs.swap(w.rhs_trial);
    r_norm = r_trial;
    // The secant pair: s = the move in v+, y = the change of r = -rhs.
    w.secant_s = alpha * w.delta;
    w.secant_y = w.rhs_trial - w.rhs;
    if (use_secants) w.secants.push(w.secant_s, w.secant_y);
    const double norm = alpha * full_norm;
    fresh = false;      // the iterate moved
    if (alpha < 1.0) {  // damped: far from the solution, no rate to estimate
      norm_previous = last_full_norm = 0.0;
      if (!refactor_here()) return false;
      continue;
    }
    const double eta = error_factor(norm);
    note_rate(norm);
    if (converged(eta, norm)) {
      finish(eta);
      return true;
    }
    // The rate over the last two full steps, whatever matrices took them (the reuse
    // rule below may make a new clamped one at every iteration, so norm_previous,
    // reset with each, would never show a rate that even new clamped matrices share).
    const double rate = last_full_norm > 0.0 ? norm / last_full_norm : 0.0;
    last_full_norm = norm;
    norm_previous = norm;
    // Next iteration's matrix: CG always takes a new one; a rate slower than
    // kSlowDynamicRate gets the exact matrix once; an old factorization is replaced when
    // its rate predicts more iterations than a factorization costs.
    const bool judge_matrix = !exact_unjudged;
    exact_unjudged = false;
    if (!cheap_matrix && !exact_tried && rate > kSlowDynamicRate) {
      exact_tried = true;
      norm_previous = 0.0;  // a new matrix, a new rate
      use_secants = false;  // nothing left for pairs to learn on the exact matrix
      exact_unjudged = refactor_here(/*exact=*/true);
      if (!exact_unjudged && !refactor_here()) return false;
    } else if (!judge_matrix) {
      // The exact matrix's first step says nothing of its rate (the step from a matrix
      // of another kind): it is kept for one more, unless its increment grows (above).
    } else if (cheap_matrix) {
      if (!refactor_here()) return false;
    } else if (predicted_iterations(eta, norm) -
                   predicted_iterations(w.theta_new / (1.0 - w.theta_new), norm) >
               kMaxPredictedIterations) {
      norm_previous = 0.0;  // a new matrix, a new rate
      if (!refactor_here()) return false;
    }
  }
  w.factor_valid = false;  // the next attempt starts from a fresh matrix
  w.eta = 1.0;
  why = format("the Newton iteration did not converge at t = %.9g s (h = %.3g s)", t1, h);
  return false;
}

// The attempt in x_new, v_new becomes the state; the old state becomes BDF2's history.
void Integrator::implicit_accept(SkinState& state, double h) {
  ImplicitWorkspace& w = *implicit_;
  w.x_prev.swap(state.x_W);
  w.v_prev.swap(state.v_W);
  state.x_W.swap(w.x_new);
  state.v_W.swap(w.v_new);
  w.t_prev = state.t_s;
  w.has_previous = true;
  w.history_at_rest = false;
  state.t_s += h;
  w.t_n = state.t_s;
  w.x_n = state.x_W;
  w.h_last = h;
  record_accepted(h);
}

AdvanceResult Integrator::advance_implicit(SkinState& state, const BodyMotion& bodies,
                                           double t_end_s) {
  ImplicitWorkspace& w = implicit();
  active_.wake_all();  // implicit methods integrate every node (no sleeping)
  // The history belongs to this state only if nobody moved it since the last step.
  if (!(w.t_n == state.t_s && w.x_n == state.x_W)) w.clear_history();
  if (config_.adaptive) {
    while (state.t_s < t_end_s) {
      const AdvanceResult r = step_implicit_adaptive(state, bodies, t_end_s);
      if (!r.ok()) return r;
    }
    state.t_s = std::max(state.t_s, t_end_s);
    return AdvanceResult{RunStatus::kOk, {}, state.t_s, -1};
  }
  const double span = t_end_s - state.t_s;
  if (!(span > 0.0)) return AdvanceResult{RunStatus::kOk, {}, state.t_s, -1};
  const double steps = std::max(1.0, std::ceil(span / config_.dt_s * (1.0 - 1e-12)));
  const double h = span / steps;
  const double t0 = state.t_s;
  std::string why;
  for (long long k = 1; k <= static_cast<long long>(steps); ++k) {
    if (stats_.steps_accepted >= config_.max_steps) {
      return AdvanceResult{RunStatus::kDiverged, "step limit reached", state.t_s, -1};
    }
    if (const StopReason stop = clock_.poll(); stop != StopReason::kNone)
      return stop_result(stop, clock_, state.t_s);
    double err = 0.0;
    if (!implicit_attempt(state, bodies, h, err, why)) {
      return AdvanceResult{RunStatus::kDiverged, why, state.t_s, -1};
    }
    implicit_accept(state, h);
    state.t_s = (k == static_cast<long long>(steps)) ? t_end_s : t0 + static_cast<double>(k) * h;
    w.t_n = state.t_s;
    const AdvanceResult r = check_state(state);
    if (!r.ok()) return r;
  }
  return AdvanceResult{RunStatus::kOk, {}, state.t_s, -1};
}

AdvanceResult Integrator::step_implicit_adaptive(SkinState& state, const BodyMotion& bodies,
                                                 double t_end_s) {
  ImplicitWorkspace& w = *implicit_;
  std::string why;
  for (;;) {
    if (stats_.steps_accepted + stats_.steps_rejected >= config_.max_steps) {
      return AdvanceResult{RunStatus::kDiverged, "step limit reached", state.t_s, -1};
    }
    if (const StopReason stop = clock_.poll(); stop != StopReason::kNone)
      return stop_result(stop, clock_, state.t_s);
    double h_natural = std::min(h_proposed_, config_.dt_max_s);
    if (config_.method == Method::kBdf2 && w.has_previous) {
      h_natural = std::min(h_natural, kBdf2MaxRatio * (state.t_s - w.t_prev));
    }
    const double h = next_step_toward(state.t_s, t_end_s, h_natural);
    const bool lands = state.t_s + h >= t_end_s;
    double err = 0.0;
    if (!implicit_attempt(state, bodies, h, err, why)) {
      ++stats_.steps_rejected;
      h_proposed_ = 0.25 * h;
      if (h_proposed_ < config_.dt_min_s) {
        return AdvanceResult{RunStatus::kDiverged, why + "; the step fell below dt_min_s",
                             state.t_s, -1};
      }
      continue;
    }
    if (!std::isfinite(err)) err = 1e10;
    if (err <= 1.0) {
      implicit_accept(state, h);
      if (lands) state.t_s = t_end_s;
      w.t_n = state.t_s;
      const double h_next = propose_step(h, err, false);
      h_proposed_ = (h < h_natural) ? std::max(h_next, h_natural) : h_next;
      err_previous_ = std::max(err, 1e-4);
      return check_state(state);
    }
    ++stats_.steps_rejected;
    h_proposed_ = propose_step(h, err, true);
    if (h_proposed_ < config_.dt_min_s) {
      return diverged(state.t_s, -1, "adaptive step fell below dt_min_s (%.3g s) at t = %.9g s",
                      config_.dt_min_s, state.t_s);
    }
  }
}

void Integrator::begin_at_rest(const SkinState& state) {
  if (!method_is_implicit(config_.method)) return;
  ImplicitWorkspace& w = implicit();
  w.x_prev = state.x_W;
  w.v_prev.setZero();
  w.t_prev = state.t_s - config_.dt_s;
  w.x_n = state.x_W;
  w.t_n = state.t_s;
  w.has_previous = true;
  w.history_at_rest = true;
}

// The static solve's starting point at the pose in ws_.bodies (time state.t_s). The last
// equilibrium x1 carried with the anchor bodies (AnchorTransport) leaves Newton only the
// lattice's own change of shape to find; with the one before it, x0, also carried, the
// linear extrapolation  x = T(x1) + omega (T(x1) - T(x0)),  omega = (t - t1) / (t1 - t0),
// predicts that change too, as the dynamic steps' predictor does. Where the jaw's motion
// turns or the contact changes, the extrapolation overshoots, so the start is the
// lowest-energy point found along it (a one-dimensional line search: three energies and
// a force, against the factorizations the better start saves). On eat.json's 91 frames
// (rest mode, head.glb): 568 -> 453 Newton iterations and 292 -> 256 factorizations
// against the carried start alone, the same equilibria to the force tolerance.
void Integrator::start_static_solve(SkinState& state) {
  ImplicitWorkspace& w = *implicit_;
  if (!w.bodies_static_valid) {
    w.bodies_static = ws_.bodies;
    w.t_static = state.t_s;
    w.bodies_static_valid = true;
    return;
  }
  const bool extrapolate =
      w.static_prev_valid && w.t_static > w.t_static_prev && state.t_s > w.t_static;
  // x_new: x1 carried; x_trial: the extrapolation.
  if (extrapolate) {
    const double omega = (state.t_s - w.t_static) / (w.t_static - w.t_static_prev);
    carry_and_extrapolate(w.transport, ws_.bodies, state.x_W, w.bodies_static, w.x_static_prev,
                          w.bodies_static_prev, omega, w.x_new, w.x_trial);
  } else {
    w.x_new = state.x_W;
    w.transport.apply(w.bodies_static, ws_.bodies, w.x_new.data());
  }
  // The last equilibrium and its pose become the one before.
  w.x_static_prev.swap(state.x_W);
  w.bodies_static_prev = w.bodies_static;
  w.t_static_prev = w.t_static;
  w.static_prev_valid = true;
  w.bodies_static = ws_.bodies;
  w.t_static = state.t_s;
  if (!extrapolate) {
    state.x_W = w.x_new;
    return;
  }
  // E along x(a) = T(x1) + a d, d the extrapolation's move: the parabola through E(0),
  // its slope -f(0) . d and E(1) has its minimum at a* = -g0 / (2 c); a* is kept in
  // [0, 1.5] and checked against the ends, since E is only near a parabola. On eat.json's
  // 91 frames a* ranges over the whole interval: 1.5 while the jaw starts to open,
  // 0 to 0.5 where the lips meet bone and the contact's stiffness changes the path.
  w.delta = w.x_trial - w.x_new;
  compute_net_forces(model_, ws_.bodies, w.x_new.data(), state.v_W.data(), w.force.data());
  ++stats_.force_evals;
  const double e0 = potential_energy(model_, ws_.bodies, w.x_new.data());
  const double e1 = potential_energy(model_, ws_.bodies, w.x_trial.data());
  const double g0 = -w.force.dot(w.delta);
  const double c = e1 - e0 - g0;
  const bool end_better = e1 < e0;
  if (c > 0.0 && g0 < 0.0) {
    const double a = std::min(-g0 / (2.0 * c), 1.5);
    state.x_W = w.x_new + a * w.delta;
    if (potential_energy(model_, ws_.bodies, state.x_W.data()) <= std::min(e0, e1)) return;
  }
  state.x_W = end_better ? w.x_trial : w.x_new;
}

}  // namespace jawsim
