#include "jawsim/lattice/integrator.hpp"

#include "implicit_workspace.hpp"
#include "jawsim/lattice/forces.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace jawsim {

namespace {

// Relaxation with an implicit method: the smallest pseudo-time step a failed Newton
// iteration is retried at, as a fraction of dt (4^-6).
constexpr double kSmallestPseudoStep = 1.0 / 4096.0;

/// An explicit Runge-Kutta method as its Butcher tableau: stage s is evaluated at
/// t + c[s] h on y + h sum_j a[s][j] k_j; the step is y + h sum_s b[s] k_s.
struct Tableau {
  int stages;
  int order;
  double a[Workspace::kMaxStages][Workspace::kMaxStages];
  double b[Workspace::kMaxStages];
  double c[Workspace::kMaxStages];
};

constexpr Tableau kEuler{1, 1, {{0}}, {1.0}, {0.0}};
constexpr Tableau kMidpoint{2, 2, {{0, 0}, {0.5, 0}}, {0.0, 1.0}, {0.0, 0.5}};
constexpr Tableau kRk4{4,
                       4,
                       {{0, 0, 0, 0}, {0.5, 0, 0, 0}, {0, 0.5, 0, 0}, {0, 0, 1.0, 0}},
                       {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0},
                       {0.0, 0.5, 0.5, 1.0}};

// The one switch that picks an explicit method (the implicit ones never reach rk_step).
const Tableau& tableau(Method method) {
  switch (method) {
    case Method::kEuler: return kEuler;
    case Method::kMidpoint: return kMidpoint;
    case Method::kRk4: return kRk4;
    case Method::kBackwardEuler:
    case Method::kBdf2: break;
  }
  return kRk4;
}

constexpr Method kAllMethods[] = {Method::kEuler, Method::kMidpoint, Method::kRk4,
                                  Method::kBackwardEuler, Method::kBdf2};

}  // namespace

const char* method_name(Method method) {
  switch (method) {
    case Method::kEuler: return "euler";
    case Method::kMidpoint: return "midpoint";
    case Method::kRk4: return "rk4";
    case Method::kBackwardEuler: return "backward_euler";
    case Method::kBdf2: return "bdf2";
  }
  return "?";
}

std::optional<Method> method_from_name(const std::string& name) {
  for (Method m : kAllMethods) {
    if (name == method_name(m)) return m;
  }
  return std::nullopt;
}

const char* method_names_list() {
  return "euler, midpoint, rk4, backward_euler or bdf2";
}

bool method_is_implicit(Method method) {
  return method == Method::kBackwardEuler || method == Method::kBdf2;
}

int method_order(Method method) {
  if (method == Method::kBackwardEuler) return 1;
  if (method == Method::kBdf2) return 2;
  return tableau(method).order;
}
int method_stages(Method method) {
  return method_is_implicit(method) ? 1 : tableau(method).stages;
}

const char* rest_solver_name(RestSolver solver) {
  return solver == RestSolver::kNewton ? "newton" : "relax";
}

std::optional<RestSolver> rest_solver_from_name(const std::string& name) {
  for (RestSolver s : {RestSolver::kNewton, RestSolver::kRelax}) {
    if (name == rest_solver_name(s)) return s;
  }
  return std::nullopt;
}

namespace {

// The config with its linear solver request resolved for this lattice's dynamic steps.
IntegratorConfig resolved(IntegratorConfig config, const SkinModel& model) {
  config.linear_solver = resolve_linear_solver(config.linear_solver, model.node_count(), false);
  return config;
}

}  // namespace

Integrator::Integrator(const SkinModel& model, const IntegratorConfig& config)
    : model_(model),
      config_(resolved(config, model)),
      ws_(model.node_count()),
      incidence_(model),
      active_(model, incidence_),
      awake_flags_(model.node_count(), 1),
      h_proposed_(config.dt_s) {}

Integrator::~Integrator() = default;

void Integrator::reset(const SkinState& initial) {
  const int n = initial.node_count();
  centre_W_.setZero();
  for (int i = 0; i < n; ++i) centre_W_ += initial.x(i);
  if (n > 0) centre_W_ /= n;
  double radius = 0.0;
  for (int i = 0; i < n; ++i) radius = std::max(radius, (initial.x(i) - centre_W_).norm());
  divergence_radius_m_ = config_.divergence_radius_m > 0.0 ? config_.divergence_radius_m
                                                           : std::max(1.0, 10.0 * radius);
  stats_ = StepStats{};
  active_.wake_all();
  h_proposed_ = config_.dt_s;
  err_previous_ = 1e-4;
  a0_valid_ = false;
  if (implicit_) {
    implicit_->clear_history();
    implicit_->bodies_static_valid = false;  // a new run: no last static pose to carry from
    implicit_->static_prev_valid = false;
  }
  clock_.start(config_.max_wall_s);
}

void Integrator::evaluate(const BodyMotion& bodies, double t, const Eigen::VectorXd& x,
                          const Eigen::VectorXd& v, Eigen::VectorXd& a) {
  bodies.kinematics(t, ws_.bodies);
  ++stats_.force_evals;
  if (active_.all_awake()) {
    compute_net_forces(model_, ws_.bodies, x.data(), v.data(), ws_.force.data());
    const int n = model_.node_count();
    for (int i = 0; i < n; ++i) {
      const double w = model_.inv_mass[i];
      a[3 * i] = ws_.force[3 * i] * w;
      a[3 * i + 1] = ws_.force[3 * i + 1] * w;
      a[3 * i + 2] = ws_.force[3 * i + 2] * w;
    }
    return;
  }
  // Part of the lattice sleeps: forces on the awake nodes, which are integrated, and on
  // the watched boundary, which may wake; nothing else is touched.
  // Node by node, a spring between two evaluated nodes is computed twice: cheaper than
  // the whole lattice only while fewer than half the nodes are evaluated.
  const std::vector<int>& awake = active_.awake();
  const std::vector<int>& watched = active_.boundary();
  if (2 * (awake.size() + watched.size()) > static_cast<std::size_t>(model_.node_count())) {
    compute_net_forces(model_, ws_.bodies, x.data(), v.data(), ws_.force.data());
  } else {
    compute_node_forces(model_, incidence_, ws_.bodies, awake.data(), awake.size(), x.data(),
                        v.data(), ws_.force.data());
    compute_node_forces(model_, incidence_, ws_.bodies, watched.data(), watched.size(), x.data(),
                        v.data(), ws_.force.data());
  }
  for (int i : awake) {
    const double w = model_.inv_mass[i];
    a[3 * i] = ws_.force[3 * i] * w;
    a[3 * i + 1] = ws_.force[3 * i + 1] * w;
    a[3 * i + 2] = ws_.force[3 * i + 2] * w;
  }
}

// y = x + sum_j c[j] k[j], on the awake nodes only when part of the lattice sleeps
// (a sleeping node's entries are the same in every buffer: position fixed, rates 0).
// y may alias x.
void Integrator::combine(Eigen::VectorXd& y, const Eigen::VectorXd& x,
                         const Eigen::VectorXd* const* k, const double* c, int terms) const {
  if (active_.all_awake()) {
    if (&y != &x) y = x;
    for (int j = 0; j < terms; ++j) y.noalias() += c[j] * *k[j];
    return;
  }
  for (int i : active_.awake()) {
    for (int d = 3 * i; d < 3 * i + 3; ++d) {
      double sum = x[d];
      for (int j = 0; j < terms; ++j) sum += c[j] * (*k[j])[d];
      y[d] = sum;
    }
  }
}

// One explicit RK step of y' = (v, a(t, x, v)) from (x0, v0) with a0 = a(t, x0, v0)
// given. kx[s] (the stage velocity) doubles as the stage's v argument; kx[0] is v0
// itself. x1/v1 may alias x0/v0: they are written only after the last stage.
void Integrator::rk_step(const BodyMotion& bodies, double t, double h, const Eigen::VectorXd& x0,
                         const Eigen::VectorXd& v0, const Eigen::VectorXd& a0, Eigen::VectorXd& x1,
                         Eigen::VectorXd& v1) {
  const Tableau& tab = tableau(config_.method);
  const Eigen::VectorXd* kx[Workspace::kMaxStages] = {&v0, &ws_.kx[1], &ws_.kx[2], &ws_.kx[3]};
  const Eigen::VectorXd* kv[Workspace::kMaxStages] = {&a0, &ws_.kv[1], &ws_.kv[2], &ws_.kv[3]};
  const Eigen::VectorXd* tx[Workspace::kMaxStages];
  const Eigen::VectorXd* tv[Workspace::kMaxStages];
  double c[Workspace::kMaxStages];
  for (int s = 1; s < tab.stages; ++s) {
    int terms = 0;
    for (int j = 0; j < s; ++j) {
      if (tab.a[s][j] == 0.0) continue;
      tx[terms] = kx[j];
      tv[terms] = kv[j];
      c[terms++] = h * tab.a[s][j];
    }
    combine(ws_.x_stage, x0, tx, c, terms);
    combine(ws_.kx[s], v0, tv, c, terms);
    evaluate(bodies, t + tab.c[s] * h, ws_.x_stage, ws_.kx[s], ws_.kv[s]);
  }
  int terms = 0;
  for (int s = 0; s < tab.stages; ++s) {
    if (tab.b[s] == 0.0) continue;
    tx[terms] = kx[s];
    tv[terms] = kv[s];
    c[terms++] = h * tab.b[s];
  }
  combine(x1, x0, tx, c, terms);  // before v1: kx[0] is v0, which v1 may alias
  combine(v1, v0, tv, c, terms);
}

// RMS over position components of err_i / (atol + rtol max(|x0_i|, |x1_i|)), with the
// Richardson estimate err = (x_fine - x_coarse) / (2^p - 1) of the fine solution's
// local error (shared/reference/numerics.md). Positions only: they are the output,
// and a velocity error shows in the positions one step later.
double Integrator::error_norm(const Eigen::VectorXd& x0, const Eigen::VectorXd& x_coarse,
                              const Eigen::VectorXd& x_fine) const {
  const double richardson = 1.0 / (std::ldexp(1.0, method_order(config_.method)) - 1.0);
  auto term = [&](Eigen::Index d) {
    const double scale =
        config_.atol_m + config_.rtol * std::max(std::abs(x0[d]), std::abs(x_fine[d]));
    const double e = (x_fine[d] - x_coarse[d]) * richardson / scale;
    return e * e;
  };
  double sum = 0.0;
  Eigen::Index size = 0;
  if (active_.all_awake()) {
    size = x0.size();
    for (Eigen::Index d = 0; d < size; ++d) sum += term(d);
  } else {  // RMS over the integrated (awake) nodes
    size = 3 * static_cast<Eigen::Index>(active_.awake().size());
    for (int i : active_.awake()) sum += term(3 * i) + term(3 * i + 1) + term(3 * i + 2);
  }
  return size > 0 ? std::sqrt(sum / static_cast<double>(size)) : 0.0;
}

// PI step-size controller (Gustafsson; Hairer's DOPRI5 form): the local error of an
// order-p method scales as h^(p+1), so h_new = h * safety * err^-alpha * err_prev^beta
// with alpha = 1/(p+1) - 0.75 beta, clamped to [fac_min, fac_max] and never growing
// right after a rejection.
double Integrator::propose_step(double h, double err, bool after_reject) {
  const double k = method_order(config_.method) + 1.0;
  const double beta = config_.pi_beta;
  const double alpha = 1.0 / k - 0.75 * beta;
  double fac = config_.fac_max;
  if (err > 0.0) {
    fac = config_.safety * std::pow(err, -alpha) * std::pow(err_previous_, beta);
    fac = std::clamp(fac, config_.fac_min, config_.fac_max);
  }
  if (after_reject) fac = std::min(fac, 1.0);
  return std::min(h * fac, config_.dt_max_s);
}

AdvanceResult Integrator::check_state(const SkinState& state) const {
  for (int i : active_.awake()) {
    const Eigen::Vector3d xi = state.x(i);
    const Eigen::Vector3d vi = state.v(i);
    if (!xi.allFinite() || !vi.allFinite()) {
      return diverged(state.t_s, i, "node %d position or velocity is not finite at t = %.9g s", i,
                      state.t_s);
    }
    const double r = (xi - centre_W_).norm();
    if (r > divergence_radius_m_) {
      return diverged(state.t_s, i,
                      "node %d is %.6g m from the initial lattice centre at t = %.9g s "
                      "(divergence radius %.6g m)",
                      i, r, state.t_s, divergence_radius_m_);
    }
  }
  return AdvanceResult{RunStatus::kOk, {}, state.t_s, -1};
}

// Adaptive step toward t_end: h if it stays short of t_end, the exact remainder if it
// would reach or pass it (frames land exactly), and half the remainder when that is
// between h and 2h, so that no sliver of a step is left before the frame.
double Integrator::next_step_toward(double t, double t_end, double h) const {
  const double remaining = t_end - t;
  if (remaining <= h * (1.0 + 1e-10)) return remaining;
  if (remaining < 2.0 * h) return 0.5 * remaining;
  return h;
}

void Integrator::record_accepted(double h) {
  ++stats_.steps_accepted;
  stats_.node_steps += static_cast<long long>(active_.awake().size());
  stats_.node_steps_full += model_.node_count();
  if (!active_.all_awake()) wake_watched_nodes();
  stats_.dt_min_s = std::min(stats_.dt_min_s, h);
  stats_.dt_max_s = std::max(stats_.dt_max_s, h);
}

AdvanceResult Integrator::step_fixed(SkinState& state, const BodyMotion& bodies, double h) {
  if (!a0_valid_) evaluate(bodies, state.t_s, state.x_W, state.v_W, ws_.a0);
  rk_step(bodies, state.t_s, h, state.x_W, state.v_W, ws_.a0, state.x_W, state.v_W);
  a0_valid_ = false;
  state.t_s += h;
  record_accepted(h);
  return check_state(state);
}

AdvanceResult Integrator::step_adaptive(SkinState& state, const BodyMotion& bodies,
                                        double t_end_s) {
  for (;;) {
    if (stats_.steps_accepted + stats_.steps_rejected >= config_.max_steps) {
      return diverged(state.t_s, -1, "step limit of %lld steps reached at t = %.9g s",
                      config_.max_steps, state.t_s);
    }
    if (const StopReason stop = clock_.poll(); stop != StopReason::kNone)
      return stop_result(stop, clock_, state.t_s);
    const double h_natural = std::min(h_proposed_, config_.dt_max_s);
    const double h = next_step_toward(state.t_s, t_end_s, h_natural);
    const bool lands = state.t_s + h >= t_end_s;
    const double t0 = state.t_s;
    if (!a0_valid_) {
      evaluate(bodies, t0, state.x_W, state.v_W, ws_.a0);
      a0_valid_ = true;
    }
    rk_step(bodies, t0, h, state.x_W, state.v_W, ws_.a0, ws_.x_coarse, ws_.v_coarse);
    rk_step(bodies, t0, 0.5 * h, state.x_W, state.v_W, ws_.a0, ws_.x_half, ws_.v_half);
    evaluate(bodies, t0 + 0.5 * h, ws_.x_half, ws_.v_half, ws_.a_half);
    rk_step(bodies, t0 + 0.5 * h, 0.5 * h, ws_.x_half, ws_.v_half, ws_.a_half, ws_.x_fine,
            ws_.v_fine);
    double err = error_norm(state.x_W, ws_.x_coarse, ws_.x_fine);
    if (!std::isfinite(err)) err = 1e10;  // a blown-up trial: reject and shrink hard
    if (err <= 1.0) {
      state.x_W.swap(ws_.x_fine);
      state.v_W.swap(ws_.v_fine);
      state.t_s = lands ? t_end_s : t0 + h;
      a0_valid_ = false;
      record_accepted(h);
      const double h_next = propose_step(h, err, false);
      // A step cut to land on a frame says nothing against the natural step.
      h_proposed_ = (h < h_natural) ? std::max(h_next, h_natural) : h_next;
      err_previous_ = std::max(err, 1e-4);
      return check_state(state);
    }
    ++stats_.steps_rejected;
    h_proposed_ = propose_step(h, err, true);
    if (h_proposed_ < config_.dt_min_s) {
      return diverged(t0, -1, "adaptive step fell below dt_min_s (%.3g s) at t = %.9g s",
                      config_.dt_min_s, t0);
    }
  }
}

// Sleeping bookkeeping (ActivityConfig). A sleeping node's entries are made equal in
// every buffer (position fixed, velocity and rates zero), so that the awake-only vector
// operations leave them consistent whichever buffers are swapped.
void Integrator::put_to_sleep(SkinState& state, int i) {
  const Eigen::Vector3d x = state.x(i);
  for (Eigen::VectorXd* b : {&ws_.x_stage, &ws_.x_coarse, &ws_.x_half, &ws_.x_fine}) {
    b->segment<3>(3 * i) = x;
  }
  state.v(i).setZero();
  for (Eigen::VectorXd* b :
       {&ws_.v_stage, &ws_.v_coarse, &ws_.v_half, &ws_.v_fine, &ws_.a0, &ws_.a_half, &ws_.kx[1],
        &ws_.kx[2], &ws_.kx[3], &ws_.kv[1], &ws_.kv[2], &ws_.kv[3]}) {
    b->segment<3>(3 * i).setZero();
  }
}

// At a frame boundary: evaluate the whole lattice once, keep awake what moves, is
// pushed, or hangs on an anchor that will move before t_end; let the rest sleep.
void Integrator::update_sleep(SkinState& state, const BodyMotion& bodies, double t_end_s) {
  const ActivityConfig& ac = config_.activity;
  active_.wake_all();
  evaluate(bodies, state.t_s, state.x_W, state.v_W, ws_.a0);
  const AllBodyKinematics at_start = ws_.bodies;
  const int n = model_.node_count();
  std::fill(awake_flags_.begin(), awake_flags_.end(), std::uint8_t{0});
  for (double t : {0.5 * (state.t_s + t_end_s), t_end_s}) {
    AllBodyKinematics later;
    bodies.kinematics(t, later);
    for (const Anchor& an : model_.anchors) {
      const int b = static_cast<int>(an.body);
      if (later[b].X_WB.matrix() == at_start[b].X_WB.matrix()) continue;  // body at rest
      const double moved =
          (later[b].point_position(an.p_BQ) - at_start[b].point_position(an.p_BQ)).norm();
      if (moved > ac.anchor_motion_m) awake_flags_[an.node] = 1;
    }
  }
  const double v2 = ac.sleep_speed_mps * ac.sleep_speed_mps;
  const double f2 = ac.sleep_force_N * ac.sleep_force_N;
  for (int i = 0; i < n; ++i) {
    if (state.v(i).squaredNorm() > v2 || ws_.force.segment<3>(3 * i).squaredNorm() > f2) {
      awake_flags_[i] = 1;
    }
    if (!awake_flags_[i]) put_to_sleep(state, i);
  }
  active_.assign(awake_flags_);
  a0_valid_ = true;  // a0 was just evaluated at this state for every node
}

// After a step: a watched node whose net force has grown past the threshold wakes.
void Integrator::wake_watched_nodes() {
  const std::vector<int>& watched = active_.boundary();
  const double f2 = config_.activity.sleep_force_N * config_.activity.sleep_force_N;
  bool woke = false;
  // Downwards: wake() moves the last entry into the freed slot (already visited) and
  // appends new watched nodes past the end (not evaluated yet, so not checked now).
  for (int q = static_cast<int>(watched.size()) - 1; q >= 0; --q) {
    const int i = watched[q];
    if (ws_.force.segment<3>(3 * i).squaredNorm() > f2) {
      active_.wake(i);
      woke = true;
    }
  }
  if (woke) a0_valid_ = false;
}

AdvanceResult Integrator::advance_to(SkinState& state, const BodyMotion& bodies, double t_end_s) {
  if (method_is_implicit(config_.method)) return advance_implicit(state, bodies, t_end_s);
  a0_valid_ = false;  // the caller may have moved the state or the bodies
  if (config_.activity.enabled && state.t_s < t_end_s) update_sleep(state, bodies, t_end_s);
  if (config_.adaptive) {
    while (state.t_s < t_end_s) {
      const AdvanceResult r = step_adaptive(state, bodies, t_end_s);
      if (!r.ok()) return r;
    }
    return AdvanceResult{RunStatus::kOk, {}, state.t_s, -1};
  }
  // Fixed steps: the interval is cut into the fewest equal steps no longer than dt,
  // so every step has the same length and the last one lands exactly on t_end.
  const double span = t_end_s - state.t_s;
  if (!(span > 0.0)) return AdvanceResult{RunStatus::kOk, {}, state.t_s, -1};
  const double steps = std::max(1.0, std::ceil(span / config_.dt_s * (1.0 - 1e-12)));
  const double h = span / steps;
  const double t0 = state.t_s;
  for (long long k = 1; k <= static_cast<long long>(steps); ++k) {
    if (stats_.steps_accepted >= config_.max_steps) {
      return diverged(state.t_s, -1, "step limit of %lld steps reached at t = %.9g s",
                      config_.max_steps, state.t_s);
    }
    if (const StopReason stop = clock_.poll(); stop != StopReason::kNone)
      return stop_result(stop, clock_, state.t_s);
    const AdvanceResult r = step_fixed(state, bodies, h);
    state.t_s = (k == static_cast<long long>(steps)) ? t_end_s : t0 + static_cast<double>(k) * h;
    if (!r.ok()) return r;
  }
  return AdvanceResult{RunStatus::kOk, {}, state.t_s, -1};
}

RelaxResult Integrator::relax(SkinState& state, const BodyMotion& bodies,
                              const RelaxConfig& config) {
  if (config.solver == RestSolver::kNewton) {
    return solve_static(state, bodies, config);
  }
  const FrozenMotion frozen(bodies, state.t_s);
  const double t_frame = state.t_s;
  const int n = model_.node_count();
  RelaxResult res;
  a0_valid_ = false;
  active_.wake_all();  // rest mode integrates every node
  // An implicit pseudo-time step stops its Newton iteration once the position is within
  // newton_tol_m, which leaves a velocity error of about newton_tol_m / h: with the
  // scene's tolerance (3e-5 m at 1/60 s, 2 mm/s) the speed test below could never pass.
  // During relaxation the tolerance is held to a tenth of what the speed test allows.
  const double newton_tol_m = config_.newton_tol_m;
  struct RestoreNewtonTol {
    double& tol;
    double value;
    ~RestoreNewtonTol() { tol = value; }
  } restore{config_.newton_tol_m, newton_tol_m};
  double h_pseudo = config_.dt_s;
  for (;;) {
    if (!a0_valid_) {
      evaluate(frozen, state.t_s, state.x_W, state.v_W, ws_.a0);
      a0_valid_ = true;
    }
    double v2 = 0.0, f2 = 0.0;
    for (int i = 0; i < n; ++i) {
      v2 = std::max(v2, state.v(i).squaredNorm());
      const double m = model_.mass_kg[i];
      f2 = std::max(f2, m * m * ws_.a0.segment<3>(3 * i).squaredNorm());
    }
    res.max_speed_mps = std::sqrt(v2);
    res.max_force_N = std::sqrt(f2);
    if (res.max_speed_mps < config.speed_tol_mps && res.max_force_N < config.force_tol_N) {
      res.converged = true;
      break;
    }
    if (res.steps >= config.max_steps) break;
    if (const StopReason stop = clock_.poll(); stop != StopReason::kNone) {
      res.advance = stop_result(stop, clock_, t_frame);
      break;
    }
    // Pseudo-time runs on from the frame time; the bodies stay frozen.
    if (method_is_implicit(config_.method)) {  // one implicit step of h (or adaptive)
      // Only the end point matters in pseudo-time, so a step whose Newton iteration
      // fails (the frame's pose can jump far from the last equilibrium) is retried at a
      // quarter of h, down to dt / 4^6, and h grows back by 2 per accepted step.
      const double t_before = state.t_s;
      config_.newton_tol_m = std::min(newton_tol_m, 0.1 * config.speed_tol_mps * h_pseudo);
      res.advance = advance_implicit(state, frozen, state.t_s + h_pseudo);
      a0_valid_ = false;
      if (!res.advance.ok() && state.t_s == t_before && !config_.adaptive &&
          res.advance.status == RunStatus::kDiverged &&
          h_pseudo > kSmallestPseudoStep * config_.dt_s) {
        h_pseudo *= 0.25;
        ++res.steps;
        continue;
      }
      h_pseudo = std::min(config_.dt_s, 2.0 * h_pseudo);
    } else {
      res.advance = config_.adaptive
                        ? step_adaptive(state, frozen, std::numeric_limits<double>::infinity())
                        : step_fixed(state, frozen, config_.dt_s);
    }
    ++res.steps;
    if (!res.advance.ok()) break;
  }
  state.t_s = t_frame;
  res.advance.t_s = t_frame;
  return res;
}

}  // namespace jawsim
