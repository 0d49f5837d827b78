#pragma once
/// \file measured_run.hpp
/// One run of a study: its outcome, its cost (median wall time over repeats, force
/// evaluations) and, when asked, its trajectory for the error against a reference.

#include "jawsim/scene/scene.hpp"
#include "jawsim/study/trajectory.hpp"

#include <limits>
#include <string>
#include <vector>

namespace jawsim {

/// Status strings of the study's CSV files.
inline constexpr const char* kStatusOk = "ok";
inline constexpr const char* kStatusDiverged = "diverged";
/// Not run: its predicted wall time exceeded the per-run budget (--max-run-s).
inline constexpr const char* kStatusSkippedBudget = "skipped_budget";
/// Not run: the backend is not available in this build (simulate() refused it).
inline constexpr const char* kStatusUnavailable = "unavailable";

struct MeasuredRun {
  std::string status = kStatusOk;  ///< kStatusOk, kStatusDiverged or kStatusUnavailable
  std::string reason;              ///< why it diverged or is unavailable
  double wall_s = 0.0;             ///< median wall time of simulate() over the repeats, s
  /// Median CPU time of the calling thread over the same runs, s: on a shared machine
  /// it does not count the time other processes held the core.
  double cpu_s = 0.0;
  long long force_evals = 0;  ///< of one run (runs are deterministic)
  long long steps = 0;        ///< accepted + rejected steps
  /// Implicit methods' work of one run (0 for explicit ones and the Bullet skin): Newton
  /// iterations, linear solves, numeric factorizations of the Newton matrix.
  long long newton_iterations = 0;
  long long linear_solves = 0;
  long long factorizations = 0;
  double sim_time_s = 0.0;  ///< simulated time reached
  int repeats = 0;          ///< runs the median is over
  Trajectory trajectory;    ///< every frame, when recorded and ok
  bool ok() const { return status == kStatusOk; }
};

/// Runs the scene up to `repeats` times (>= 1) and keeps the first run's trajectory when
/// `record` is set. A run that diverges is not repeated, and no repeat starts that would
/// take the repeats' total wall time past repeat_budget_s (so long runs get fewer
/// repeats; the median is over those made). The Bullet skin, when simulate() cannot run
/// it, comes back kStatusUnavailable with the reason instead of throwing.
MeasuredRun measure_run(const Scene& scene, int repeats, bool record,
                        double repeat_budget_s = std::numeric_limits<double>::infinity());

/// Median of a non-empty list (mean of the middle two for an even count).
double median(std::vector<double> values);

}  // namespace jawsim
