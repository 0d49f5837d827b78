#pragma once
/// \file stability_sweep.hpp
/// Where each method fails: fixed-step runs over a fixed time, classified stable or
/// failed, bracketing and then bisecting the failure step; and, beside it, the step
/// linear theory predicts from the lattice's extremal modes (spectrum.hpp,
/// stability_theory.hpp).
///
/// A run fails when the integrator reports divergence (a non-finite state, a node past
/// the divergence radius) or when, within the fixed time, the largest node displacement
/// from the initial state exceeds growth_factor times that of a reference run (RK4 at
/// half its theoretical limit), or the kinetic energy exceeds growth_factor^2 times the
/// reference's (energy goes with amplitude squared). The failure step is the geometric
/// mean of the last stable and the first failed step after bisection.
///
/// What "failure step" means per method: for RK4 the edge of a true stability interval
/// (theory 2 sqrt(2) / omega_max undamped). Euler and midpoint have no stable step for an
/// undamped mode (|R(i y)| > 1 for every y > 0): there a run "fails" when the slow growth
/// reaches the factor within the fixed time (theory: growth_step_s). With damping they do
/// have a stable interval, Euler h < 2 zeta / omega for every mode, the binding one being
/// the mode that is least damped for its stiffness (LatticeSpectrum::least_damped).
///
/// The implicit methods (backward_euler, bdf2) are L-stable: theory puts no limit on
/// their step. They are probed with the same criteria on a ladder of steps: from RK4's
/// theoretical limit up by factors of 2 while below the frame interval, then at
/// implicit_frame_multiples of the frame interval (the rig is then built with a frame
/// period of the step rounded up to whole frames, so that it keeps the history a step
/// that long needs). A step that fails is bisected against the last stable one as for
/// the explicit methods; when none fails, the limit says "no failure up to" the longest
/// step probed. A Newton iteration that does not converge counts as a failure
/// (criterion "newton"): the run could not go on at that step.

#include "jawsim/scene/scene.hpp"
#include "jawsim/study/spectrum.hpp"

#include <functional>
#include <string>
#include <vector>

namespace jawsim {

struct StabilityConfig {
  std::vector<Method> methods = {Method::kEuler, Method::kMidpoint, Method::kRk4,
                                 Method::kBackwardEuler, Method::kBdf2};
  /// Implicit methods: the steps probed beyond the ladder below the frame interval, as
  /// multiples of the frame interval 1/fps (each > 0).
  std::vector<double> implicit_frame_multiples = {1.0, 2.0, 4.0};
  double growth_factor = 10.0;  ///< displacement factor (energy: its square), > 1
  /// The fixed time of every run, s; <= 0: steps_at_rk4_limit steps of RK4's theoretical
  /// limit (stable_step_s over the extremal modes).
  double duration_s = 0.0;
  int steps_at_rk4_limit = 400;
  double bracket_ratio = 2.0;  ///< grid step while bracketing the failure, > 1
  int max_bracket_runs = 8;    ///< per direction
  int bisections = 6;          ///< then the bracket is 2^(1/2^bisections) wide
  /// Skip a run whose predicted wall time exceeds this, s (<= 0: no limit).
  double max_run_s = 0.0;
  int max_checks = 2000;  ///< growth checks per run (every step for short runs)
};

/// One classified run.
struct StabilityRun {
  Method method = Method::kRk4;
  double dt_s = 0.0;
  double h_omega_max = 0.0;          ///< dt_s * omega_max
  std::string status;                ///< "stable", "failed" or kStatusSkippedBudget
  std::string criterion;             ///< failed: "diverged", "newton", "displacement", "energy"
  std::string phase;                 ///< "bracket" or "bisect"
  double displacement_growth = 0.0;  ///< max displacement / reference's (up to the stop)
  double energy_growth = 0.0;        ///< max kinetic energy / reference's
  double sim_time_s = 0.0;           ///< simulated time reached (< duration when failed)
  double wall_s = 0.0;
  long long force_evals = 0;
  std::string reason;  ///< the integrator's message when it diverged
};

/// A method's measured failure step beside the theory.
struct StabilityLimit {
  Method method = Method::kRk4;
  bool bracketed = false;       ///< a stable and a failed step were both found
  double last_stable_s = 0.0;   ///< largest stable step below the first failure (0: none)
  double first_failed_s = 0.0;  ///< smallest failed step (0: none)
  double measured_s = 0.0;      ///< sqrt(last_stable * first_failed) when bracketed
  /// Implicit methods (L-stable; their theory_* steps are infinite): the longest step
  /// probed when none failed, s (0 otherwise).
  double no_failure_up_to_s = 0.0;
  /// Theory: the undamped fastest mode (RK4: 2 sqrt(2)/omega_max; Euler, midpoint: 0).
  double theory_undamped_s = 0.0;
  /// Theory with damping: min over the extremal modes of stable_step_s (0: none).
  double theory_damped_s = 0.0;
  /// Theory at the fixed time: growth by growth_factor within duration (growth_step_s).
  double theory_growth_s = 0.0;
  std::string meaning;  ///< what the measured failure step means for this method
};

struct StabilityStudy {
  LatticeSpectrum spectrum;
  double duration_s = 0.0;        ///< the fixed time of every run
  double frame_interval_s = 0.0;  ///< 1 / fps of the scene
  double growth_factor = 0.0;
  double reference_dt_s = 0.0;  ///< RK4 step of the reference run
  double reference_displacement_m = 0.0;
  double reference_kinetic_J = 0.0;
  std::vector<StabilityRun> runs;
  std::vector<StabilityLimit> limits;
};

/// Called after every run (progress lines).
using StabilityProgress = std::function<void(const StabilityRun&)>;

/// Runs the sweep on the scene's skin with its body motion (sleeping off).
StabilityStudy run_stability_study(const Scene& scene, const LatticeSpectrum& spectrum,
                                   const StabilityConfig& config,
                                   const StabilityProgress& progress = {});

/// stability.csv: method,dt_s,h_omega_max,status,criterion,phase,displacement_growth,
/// energy_growth,sim_time_s,wall_s,force_evals.
void write_stability_csv(const StabilityStudy& study, const std::string& path);

}  // namespace jawsim
