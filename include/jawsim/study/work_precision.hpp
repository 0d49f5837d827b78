#pragma once
/// \file work_precision.hpp
/// Speed against accuracy: every method at fixed steps and adaptive over tolerances
/// (and the Bullet skin over its steps), each run's error against a reference run and
/// its cost.
///
/// Reference: RK4 at a fixed step of 1 / (fps reference_steps_per_frame), confirmed by one
/// more halving of the step; the change between the two is recorded. When that change is
/// not below reference_relative_tolerance times how far the skin moved (RMS of
/// |x(t) - x(0)|), the pair is halved again, up to max_reference_halvings times. The
/// fixed-step sweeps stop before their error would come within floor_factor of the
/// change, so that the smallest errors plotted are far above the reference's own.
/// Error (trajectory.hpp): RMS over nodes and frames 1..K of the position error, and the
/// max node error, in mm. Cost: median wall time of simulate() over the repeats, and
/// force evaluations. Every run is listed, failed ones with their status.
/// Fixed steps divide each frame interval into n equal steps (h = 1 / (fps n)), so the
/// step a run takes is the one it reports. Adaptive runs use atol = rtol * atol_per_rtol_m.
///
/// The implicit methods (backward_euler, bdf2) have no stability limit: their automatic
/// fixed sweeps start at the frame interval (n = 1) and halve the step (implicit_step_ratio).
/// Their Newton tolerance follows the step so that it never floors the curve: at
/// h < implicit_newton_tol_step_s a run's newton_tol_m is the scene's times
/// (h / implicit_newton_tol_step_s)^p (p the method's order: the truncation error falls
/// as h^p, and the Newton error is kept in the same proportion to it); at longer steps it
/// is the scene's own. Their adaptive runs may step up to implicit_dt_max_s (the scene's
/// dt_max_s is set for explicit methods). Their cost is also counted in Newton
/// iterations, linear solves and factorizations: a force evaluation is not their unit of
/// work (one factorization of the default face costs about 14 solves).

#include "jawsim/scene/scene.hpp"
#include "jawsim/study/measured_run.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace jawsim {

/// The name the study gives the Bullet skin in its tables.
inline constexpr const char* kBulletMethodName = "bullet";

/// One row of work_precision.csv.
struct WorkPrecisionRow {
  std::string method;  ///< a method_name() or kBulletMethodName
  bool adaptive = false;
  double setting = 0.0;  ///< fixed: the step, s; adaptive: rtol
  double error_rms_mm = std::numeric_limits<double>::quiet_NaN();
  double error_max_mm = std::numeric_limits<double>::quiet_NaN();
  double wall_s = std::numeric_limits<double>::quiet_NaN();
  double cpu_s = std::numeric_limits<double>::quiet_NaN();  ///< summary only, not the CSV
  long long force_evals = 0;
  /// Implicit methods' work (0 for the explicit ones and the Bullet skin).
  long long newton_iterations = 0;
  long long linear_solves = 0;
  long long factorizations = 0;
  std::string status = kStatusOk;  ///< kStatusOk, kStatusDiverged, kStatusSkippedBudget, ...
  std::string reason;              ///< why not ok (summary, not the CSV)
  long long steps = 0;
  int repeats = 0;
  bool ok() const { return status == kStatusOk; }
};

struct WorkPrecisionConfig {
  std::vector<Method> methods = {Method::kEuler, Method::kMidpoint, Method::kRk4,
                                 Method::kBackwardEuler, Method::kBdf2};
  /// Fixed steps as steps per frame interval n, per method. A method absent here gets an
  /// automatic sweep: n from the largest frame-aligned step <= start_step_s[method] up by
  /// step_ratio (implicit methods: implicit_step_ratio), until max_fixed_runs, the budget,
  /// or the error floor. An explicit method without a start step gets no fixed runs; an
  /// implicit one starts at the frame interval.
  std::map<Method, std::vector<long long>> steps_per_frame;
  std::map<Method, double> start_step_s;
  double step_ratio = 1.4142135623730951;
  double implicit_step_ratio = 2.0;  ///< n = 1, 2, 4, 8, ...
  /// Step at and above which implicit runs keep the scene's newton_tol_m, s (<= 0: always).
  double implicit_newton_tol_step_s = 0.0;
  /// Largest adaptive step of the implicit methods, s (<= 0: the frame interval).
  double implicit_dt_max_s = 0.0;
  int max_fixed_runs = 8;
  std::vector<double> rtols = {1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8};
  double atol_per_rtol_m = 0.01;  ///< atol_m = rtol * this
  /// The Bullet skin: explicit steps per frame, else automatic from bullet_start_step_s
  /// (<= 0: no Bullet runs).
  std::vector<long long> bullet_steps_per_frame;
  double bullet_start_step_s = 0.0;
  long long reference_steps_per_frame = 256;
  double reference_relative_tolerance = 1e-6;
  int max_reference_halvings = 3;
  int repeats = 3;
  double repeat_budget_s = 15.0;
  /// Skip a run predicted to take longer, s (<= 0: no limit); the tighter settings of
  /// that sweep are skipped too.
  double max_run_s = 0.0;
  /// Stop an automatic fixed sweep when its next error would fall below this many
  /// times the reference change.
  double floor_factor = 30.0;
};

struct ReferenceCheck {
  double dt_s = 0.0;           ///< the reference's RK4 step
  double refined_dt_s = 0.0;   ///< the confirming run's (dt_s / 2)
  double change_rms_mm = 0.0;  ///< RMS error of the reference against the refined run
  double change_max_mm = 0.0;
  double motion_rms_mm = 0.0;  ///< RMS over nodes and frames 1..K of |x(t) - x(0)|
  int halvings = 0;            ///< extra halvings the change asked for
  double wall_s = 0.0;         ///< all reference runs
  long long force_evals = 0;   ///< of the reference
};

struct WorkPrecisionStudy {
  ReferenceCheck reference;
  std::vector<WorkPrecisionRow> rows;
  double seconds_per_force_eval = 0.0;  ///< of the reference run (cost predictions)
  Trajectory reference_trajectory;      ///< the reference run's frames
};

using WorkPrecisionProgress = std::function<void(const WorkPrecisionRow&)>;
/// Called once the reference and its refinement are done.
using ReferenceProgress = std::function<void(const ReferenceCheck&)>;

/// Runs the sweeps on `scene` (sleeping off; see scene_variants.hpp).
WorkPrecisionStudy run_work_precision(const Scene& scene, const WorkPrecisionConfig& config,
                                      const WorkPrecisionProgress& progress = {},
                                      const ReferenceProgress& reference_progress = {});

/// The exact header of work_precision.csv: the contract's first eight columns, then the
/// implicit methods' work (added at the end, so readers of the first eight still work).
inline constexpr const char* kWorkPrecisionHeader =
    "method,adaptive,setting,error_rms_mm,error_max_mm,wall_s,force_evals,status,"
    "newton_iterations,linear_solves,factorizations";

/// Writes work_precision.csv, one row per run (unknown numbers as "nan").
void write_work_precision_csv(const std::vector<WorkPrecisionRow>& rows, const std::string& path);

/// Fitted order: slope of log error_rms against log step over a method's ok fixed-step rows,
/// all of them (smallest_steps = 0) or only the smallest_steps smallest steps: the
/// asymptotic range, away from the stability limit where the error is transient growth.
struct OrderFit {
  double order = 0.0;
  double r_squared = 0.0;
  int points = 0;
};
OrderFit fitted_order(const std::vector<WorkPrecisionRow>& rows, const std::string& method,
                      int smallest_steps = 0);

/// The cost of one curve (method, adaptive) at a target RMS error.
struct CostAtError {
  std::string method;
  bool adaptive = false;
  /// "interpolated" (log-log between the two runs either side of the target),
  /// "stability_limited" (the cheapest ok fixed-step run is already below the target and
  /// the next larger step failed: the method cannot buy less accuracy for less time),
  /// "cheapest_run" (the cheapest ok run is already below the target, nothing failed),
  /// "unreached" (no ok run reaches the target).
  std::string basis;
  double wall_s = std::numeric_limits<double>::quiet_NaN();
  double cpu_s = std::numeric_limits<double>::quiet_NaN();
  double force_evals = std::numeric_limits<double>::quiet_NaN();
  /// Implicit methods' work, interpolated the same way (0 for explicit curves).
  double newton_iterations = std::numeric_limits<double>::quiet_NaN();
  double linear_solves = std::numeric_limits<double>::quiet_NaN();
  double factorizations = std::numeric_limits<double>::quiet_NaN();
  double setting = std::numeric_limits<double>::quiet_NaN();  ///< of the run at or below
};
CostAtError cost_at_error(const std::vector<WorkPrecisionRow>& rows, const std::string& method,
                          bool adaptive, double target_rms_mm);

}  // namespace jawsim
