#pragma once
/// \file integrator.hpp
/// Integrators for the skin lattice, fixed-step and adaptive: explicit Runge-Kutta
/// (euler, midpoint, rk4) and the L-stable implicit backward Euler and BDF2
/// (implicit_step.cpp; their Newton matrix in newton_matrix.hpp), plus rest mode's
/// static Newton solve and pseudo-time relaxation.
///
/// One switch (Method) picks the Butcher tableau; one generic stage loop runs it.
/// Adaptive stepping uses step doubling: a step of h is compared with two steps
/// of h/2 of the same method, err = (y_{h/2,h/2} - y_h) / (2^p - 1) (Richardson),
/// and the two half steps are kept. Why step doubling rather than an embedded pair:
/// the error estimate is that of the named method itself (the propagated solution
/// is Euler, midpoint or RK4, as the scene says), one code path serves all three,
/// and classical RK4 has no embedded partner on its own stages. The price is cost
/// per accepted step: 2 (Euler), 5 (midpoint), 11 (RK4) force evaluations.

#include "jawsim/base/advance_result.hpp"
#include "jawsim/base/run_limits.hpp"
#include "jawsim/lattice/active_set.hpp"
#include "jawsim/lattice/body.hpp"
#include "jawsim/lattice/newton_matrix.hpp"
#include "jawsim/lattice/node_incidence.hpp"
#include "jawsim/lattice/skin_model.hpp"
#include "jawsim/lattice/skin_state.hpp"
#include "jawsim/lattice/workspace.hpp"

#include <limits>
#include <memory>
#include <optional>
#include <string>

namespace jawsim {

enum class Method { kEuler, kMidpoint, kRk4, kBackwardEuler, kBdf2 };

const char* method_name(Method method);
std::optional<Method> method_from_name(const std::string& name);
/// Classical order p of the method (1, 2, 4).
int method_order(Method method);
/// Force evaluations per fixed step (1, 2, 4; 1 per Newton iteration for implicit ones).
int method_stages(Method method);
/// True for backward_euler and bdf2.
bool method_is_implicit(Method method);
/// "euler, midpoint, rk4, backward_euler or bdf2", for messages.
const char* method_names_list();

/// Sleeping of skin at rest ("spend no work on skin that is at rest"). At each frame
/// boundary a node sleeps when it is slower than sleep_speed_mps, its net force is below
/// sleep_force_N and none of its anchor points moves more than anchor_motion_m over the
/// coming frame; sleeping nodes are not integrated. A sleeping node next to an awake
/// one is watched: its net force is evaluated every step and it wakes when that force
/// exceeds sleep_force_N. The error this allows per sleeping node is bounded by its
/// residual force over its stiffness, |dx| <~ sleep_force_N / k_node, plus the
/// distance it would coast, <~ sleep_speed_mps / omega_node.
struct ActivityConfig {
  bool enabled = false;
  double sleep_speed_mps = 1e-5;  ///< m/s, > 0
  double sleep_force_N = 1e-5;    ///< N, > 0
  double anchor_motion_m = 1e-7;  ///< m, > 0
};

struct IntegratorConfig {
  Method method = Method::kRk4;
  bool adaptive = false;
  double dt_s = 1e-3;      ///< fixed step, or the first trial step when adaptive; > 0
  double rtol = 1e-6;      ///< relative tolerance, >= 0
  double atol_m = 1e-9;    ///< absolute position tolerance in m, >= 0 (rtol + atol > 0)
  double dt_min_s = 1e-8;  ///< adaptive: smaller steps than this mean "diverged"
  double dt_max_s = 1e-2;  ///< adaptive: largest step
  double safety = 0.9;     ///< controller safety factor in (0, 1)
  double fac_min = 0.2;    ///< smallest step ratio per step
  double fac_max = 5.0;    ///< largest step ratio per step
  double pi_beta = 0.04;   ///< PI controller beta (Gustafsson; 0 = plain I controller)
  /// A node farther than this from the centre of the initial lattice means the run
  /// diverged, m. <= 0 selects the default max(1 m, 10 x the initial lattice radius).
  double divergence_radius_m = 0.0;
  long long max_steps = 100000000;  ///< accepted + rejected steps in one run, > 0
  /// Wall-clock budget of one run in s; <= 0 means none (run_limits.hpp). The clock
  /// starts at reset().
  double max_wall_s = 0.0;
  ActivityConfig activity;
  /// Implicit methods: a step's Newton iteration has converged when its estimated
  /// remaining position error is below newton_tol_m at every node, m, > 0 (adaptive
  /// runs also below a tenth of each position's tolerance atol + rtol |x|).
  double newton_tol_m = 1e-7;
  /// Implicit methods: Newton iterations per step attempt before it counts as failed.
  int newton_max_iterations = 12;
  /// Implicit methods and the static solve: how A y = b is solved (newton_matrix.hpp);
  /// kAuto picks by the lattice's size (resolve_linear_solver; the Integrator resolves
  /// it as for dynamic steps, the run stage for rest mode).
  LinearSolverKind linear_solver = LinearSolverKind::kAuto;
  /// cg: relative residual at which each linear solve stops, in (0, 1) (an inexact
  /// Newton step: the outer iteration converges linearly at about this rate, and the
  /// increment test still decides convergence).
  double cg_tolerance = 1e-3;
};

/// Counters over a run (summary.json).
struct StepStats {
  long long steps_accepted = 0;
  long long steps_rejected = 0;
  long long force_evals = 0;
  double dt_min_s = std::numeric_limits<double>::infinity();  ///< over accepted steps
  double dt_max_s = 0.0;                                      ///< over accepted steps
  long long node_steps = 0;         ///< awake nodes summed over accepted steps
  long long node_steps_full = 0;    ///< nodes x accepted steps (what no sleeping would cost)
  long long newton_iterations = 0;  ///< implicit steps and static solves
  long long linear_solves = 0;      ///< solves with a factorization (or CG runs)
  long long factorizations = 0;     ///< numeric factorizations of the Newton matrix
  long long cg_iterations = 0;      ///< CG iterations over all solves (0 for the direct solvers)
};

/// Outcome of relaxing to rest (rest mode).
struct RelaxResult {
  AdvanceResult advance;
  long long steps = 0;  ///< pseudo-time steps (relax) or Newton iterations (static solve)
  long long newton_iterations = 0;  ///< static solve: Newton iterations (0 for relax)
  bool converged = false;
  double max_speed_mps = 0.0;  ///< at the last check
  double max_force_N = 0.0;    ///< at the last check
};

/// How rest mode finds each frame's equilibrium.
enum class RestSolver {
  kNewton,  ///< static Newton on f(x) = 0, a trust region on the potential energy
  kRelax,   ///< pseudo-time integration with the scene's method until at rest
};
const char* rest_solver_name(RestSolver solver);  ///< "newton", "relax"
std::optional<RestSolver> rest_solver_from_name(const std::string& name);

struct RelaxConfig {
  RestSolver solver = RestSolver::kNewton;
  double speed_tol_mps = 1e-4;     ///< relax: converged when every node is slower, m/s
  double force_tol_N = 1e-4;       ///< ... and every net force is smaller, N (both solvers)
  long long max_steps = 20000;     ///< relax: pseudo-time steps per frame, > 0
  int newton_max_iterations = 50;  ///< newton: iterations per frame, > 0
};

struct ImplicitWorkspace;

class Integrator {
 public:
  /// Sizes the workspace for `model`; the model must outlive the integrator.
  Integrator(const SkinModel& model, const IntegratorConfig& config);
  ~Integrator();

  /// Sets the divergence centre and default radius from the initial state.
  void reset(const SkinState& initial);

  /// Declares that `state` (a static equilibrium, velocities zero, with the bodies at
  /// rest) has been at rest since long before state.t_s: BDF2's first step then takes
  /// that constant past as its history (x_prev = x, v_prev = 0, one dt_s back) instead of
  /// starting with a backward Euler step, which would need a factorization of its own.
  /// No effect on the explicit methods.
  void begin_at_rest(const SkinState& state);

  /// Integrates state from state.t_s to exactly t_end_s (the last step is cut to
  /// land on it). Allocates nothing.
  AdvanceResult advance_to(SkinState& state, const BodyMotion& bodies, double t_end_s);

  /// Rest mode: the skin's equilibrium with the bodies frozen at state.t_s, found by
  /// config.solver: the static Newton solve (solve_static), or integration in
  /// pseudo-time until max node speed and max net force fall below the tolerances.
  RelaxResult relax(SkinState& state, const BodyMotion& bodies, const RelaxConfig& config);
  /// Static Newton solve of f(x) = 0 with the bodies at their pose at state.t_s: a
  /// trust-region Newton method on the potential energy, each step Steihaug's truncated
  /// CG on the exact K preconditioned by a factorization kept while it serves
  /// (static_solve.cpp), a rejected step backtracked along itself (accepting a step that
  /// lowers the largest net force when round-off hides the energy change); after 25
  /// steps without convergence, Newton with a line search on a positive definite
  /// stand-in for K takes over (static_solve.cpp says where it is needed). Converged
  /// when every net force is below config.force_tol_N; velocities are set to 0. steps
  /// counts Newton iterations (trial steps); never loops past
  /// config.newton_max_iterations.
  RelaxResult solve_static(SkinState& state, const BodyMotion& bodies, const RelaxConfig& config);

  const StepStats& stats() const { return stats_; }
  const ActiveSet& active_set() const { return active_; }
  const IntegratorConfig& config() const { return config_; }

 private:
  /// The static solve's first iterate at the pose in ws_.bodies (implicit_step.cpp).
  void start_static_solve(SkinState& state);
  struct Attempt;
  void evaluate(const BodyMotion& bodies, double t, const Eigen::VectorXd& x,
                const Eigen::VectorXd& v, Eigen::VectorXd& a);
  void rk_step(const BodyMotion& bodies, double t, double h, const Eigen::VectorXd& x0,
               const Eigen::VectorXd& v0, const Eigen::VectorXd& a0, Eigen::VectorXd& x1,
               Eigen::VectorXd& v1);
  double error_norm(const Eigen::VectorXd& x0, const Eigen::VectorXd& x_coarse,
                    const Eigen::VectorXd& x_fine) const;
  double propose_step(double h, double err, bool after_reject);
  AdvanceResult check_state(const SkinState& state) const;
  AdvanceResult step_fixed(SkinState& state, const BodyMotion& bodies, double h);
  AdvanceResult step_adaptive(SkinState& state, const BodyMotion& bodies, double t_end_s);
  double next_step_toward(double t, double t_end, double h) const;
  void record_accepted(double h);
  void combine(Eigen::VectorXd& y, const Eigen::VectorXd& x, const Eigen::VectorXd* const* k,
               const double* c, int terms) const;
  void update_sleep(SkinState& state, const BodyMotion& bodies, double t_end_s);
  void put_to_sleep(SkinState& state, int i);
  void wake_watched_nodes();
  // Implicit methods (implicit_step.cpp).
  ImplicitWorkspace& implicit();
  AdvanceResult advance_implicit(SkinState& state, const BodyMotion& bodies, double t_end_s);
  AdvanceResult step_implicit_adaptive(SkinState& state, const BodyMotion& bodies, double t_end_s);
  bool implicit_attempt(const SkinState& state, const BodyMotion& bodies, double h, double& err,
                        std::string& why);
  bool implicit_attempt_once(const SkinState& state, const BodyMotion& bodies, double h,
                             bool use_secants, double& err, std::string& why);
  void implicit_accept(SkinState& state, double h);
  bool newton_refactor(double c_M, double c_D, double c_K, const double* x, const double* v,
                       bool exact = false);
  bool factor_static_preconditioner(const Eigen::VectorXd& x, bool& try_exact);
  bool static_solve_ends(const SkinState& state, const RelaxConfig& config, int max_steps,
                         RelaxResult& res);
  void static_trust_region(SkinState& state, const RelaxConfig& config, int max_steps,
                           RelaxResult& res, double& e0);
  void static_line_search(SkinState& state, const RelaxConfig& config, RelaxResult& res,
                          double& e0);

  const SkinModel& model_;
  IntegratorConfig config_;
  Workspace ws_;
  NodeIncidence incidence_;
  ActiveSet active_;
  std::vector<std::uint8_t> awake_flags_;
  StepStats stats_;
  double h_proposed_ = 0.0;
  double err_previous_ = 1e-4;
  bool a0_valid_ = false;  // ws_.a0 holds the acceleration at the current state
  Eigen::Vector3d centre_W_ = Eigen::Vector3d::Zero();
  double divergence_radius_m_ = 1.0;
  RunClock clock_;
  std::unique_ptr<ImplicitWorkspace> implicit_;  // created on first use
};

}  // namespace jawsim
