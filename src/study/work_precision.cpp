#include "jawsim/study/work_precision.hpp"

#include "jawsim/base/output_file.hpp"
#include "jawsim/study/loglog.hpp"
#include "jawsim/study/scene_variants.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace jawsim {

namespace {

// Rough cost of one Bullet skin step in force evaluations of our lattice, only to
// predict the first Bullet run's wall time against the budget (its deformable solver
// does a Krylov solve per step; measured ~6 on the face).
constexpr double kBulletStepInForceEvals = 6.0;

// The order whose error decay stops a fixed sweep before the floor.
int curve_order(const std::string& method) {
  if (method == kBulletMethodName) return 1;  // symplectic Euler
  return method_order(*method_from_name(method));
}

class Sweeper {
 public:
  Sweeper(const Scene& scene, const WorkPrecisionConfig& config, WorkPrecisionStudy& study,
          const WorkPrecisionProgress& progress)
      : scene_(scene), config_(config), study_(study), progress_(progress) {}

  void run_reference(const ReferenceProgress& progress) {
    ReferenceCheck& ref = study_.reference;
    long long n = config_.reference_steps_per_frame;
    MeasuredRun coarse = reference_run(n);
    MeasuredRun fine = reference_run(2 * n);
    ref.wall_s = coarse.wall_s + fine.wall_s;
    ref.motion_rms_mm = 1e3 * motion_rms_m(coarse.trajectory);
    for (;;) {
      const TrajectoryError change = trajectory_error(coarse.trajectory, fine.trajectory);
      ref.dt_s = frame_aligned_step(scene_, n);
      ref.refined_dt_s = frame_aligned_step(scene_, 2 * n);
      ref.change_rms_mm = 1e3 * change.rms_m;
      ref.change_max_mm = 1e3 * change.max_m;
      ref.force_evals = coarse.force_evals;
      study_.seconds_per_force_eval = coarse.wall_s / std::max(1LL, coarse.force_evals);
      const bool tight =
          ref.change_rms_mm <= config_.reference_relative_tolerance * ref.motion_rms_mm;
      if (tight || ref.halvings >= config_.max_reference_halvings) break;
      ++ref.halvings;  // the refined run becomes the reference, confirmed by a finer one
      n *= 2;
      coarse = std::move(fine);
      fine = reference_run(2 * n);
      ref.wall_s += fine.wall_s;
    }
    study_.reference_trajectory = std::move(coarse.trajectory);
    if (progress) progress(ref);
  }

  void fixed_sweep(const std::string& name, double evals_per_step,
                   const std::vector<long long>& explicit_steps, double start_step_s,
                   double step_ratio) {
    const bool automatic = explicit_steps.empty();
    if (automatic && !(start_step_s > 0.0)) return;
    long long n = automatic ? std::max(1LL, static_cast<long long>(std::ceil(
                                                1.0 / (scene_.fps * start_step_s) - 1e-9)))
                            : 0;
    double seconds_per_step = study_.seconds_per_force_eval * evals_per_step;
    const int runs = automatic ? config_.max_fixed_runs : static_cast<int>(explicit_steps.size());
    for (int k = 0; k < runs; ++k) {
      if (!automatic) n = explicit_steps[k];
      const double h = frame_aligned_step(scene_, n);
      const double predicted_s = seconds_per_step * steps_in_run(h);
      if (over_budget(predicted_s)) {
        record(skipped(name, false, h, predicted_s));
        break;
      }
      const Scene variant =
          name == kBulletMethodName
              ? bullet_variant(scene_, h)
              : with_newton_tolerance(fixed_step_variant(scene_, *method_from_name(name), h));
      const WorkPrecisionRow row = measure(name, false, h, variant);
      record(row);
      if (row.status == kStatusUnavailable) break;
      // Only a run that finished predicts the next one: a diverging Bullet run's Krylov
      // solves take ever more iterations, so its cost per step says nothing of a stable one
      // (a loaded machine once skipped every stable Bullet step on that evidence).
      if (row.steps > 0 && row.ok()) seconds_per_step = row.wall_s / static_cast<double>(row.steps);
      const long long next = std::max(n + 1, std::llround(static_cast<double>(n) * step_ratio));
      if (automatic && row.ok()) {
        const double next_error =
            row.error_rms_mm * std::pow(static_cast<double>(n) / next, curve_order(name));
        if (next_error < config_.floor_factor * study_.reference.change_rms_mm) break;
      }
      n = next;
    }
  }

  void adaptive_sweep(Method method) {
    const std::string name = method_name(method);
    const double p = method_order(method);
    double previous_wall_s = 0.0;  // of the last run made (0: none yet)
    double previous_rtol = 0.0;
    bool skipping = false;
    for (double rtol : config_.rtols) {
      // Accuracy-limited steps scale as rtol^(1/(p+1)), and the cost inversely.
      const double predicted_s =
          previous_wall_s *
          std::pow(previous_rtol > 0.0 ? previous_rtol / rtol : 1.0, 1.0 / (p + 1.0));
      if (skipping || over_budget(predicted_s)) {
        skipping = true;
        record(skipped(name, true, rtol, predicted_s));
        continue;
      }
      Scene variant = adaptive_variant(scene_, method, rtol, rtol * config_.atol_per_rtol_m);
      if (method_is_implicit(method)) {
        variant.integrator.dt_max_s = config_.implicit_dt_max_s > 0.0
                                          ? config_.implicit_dt_max_s
                                          : frame_aligned_step(scene_, 1);
      }
      const WorkPrecisionRow row = measure(name, true, rtol, variant);
      record(row);
      if (std::isfinite(row.wall_s)) previous_wall_s = row.wall_s;
      previous_rtol = rtol;
    }
  }

 private:
  double steps_in_run(double h) const { return std::ceil(scene_.duration_s / h); }

  // An implicit run below the reference step gets a Newton tolerance shrunk as h^p, so
  // that the Newton error stays in proportion to the truncation error (header).
  Scene with_newton_tolerance(Scene s) const {
    const Method m = s.integrator.method;
    const double h_ref = config_.implicit_newton_tol_step_s;
    if (method_is_implicit(m) && h_ref > 0.0 && s.integrator.dt_s < h_ref) {
      s.integrator.newton_tol_m *= std::pow(s.integrator.dt_s / h_ref, method_order(m));
    }
    return s;
  }

  MeasuredRun reference_run(long long steps_per_frame) const {
    const double h = frame_aligned_step(scene_, steps_per_frame);
    MeasuredRun run = measure_run(fixed_step_variant(scene_, Method::kRk4, h), 1, true);
    if (!run.ok()) {
      throw std::runtime_error("work-precision reference (RK4 at h = " + std::to_string(h) +
                               " s) diverged: " + run.reason);
    }
    return run;
  }

  // How far the skin moved: RMS over nodes and frames 1..K of |x(t_k) - x(0)|.
  static double motion_rms_m(const Trajectory& t) {
    Trajectory still;
    for (int k = 0; k < t.frames(); ++k) still.x_W.push_back(t.x_W.front());
    return trajectory_error(t, still).rms_m;
  }

  bool over_budget(double predicted_s) const {
    return config_.max_run_s > 0.0 && predicted_s > config_.max_run_s;
  }

  WorkPrecisionRow skipped(const std::string& name, bool adaptive, double setting,
                           double predicted_s) const {
    WorkPrecisionRow row;
    row.method = name;
    row.adaptive = adaptive;
    row.setting = setting;
    row.status = kStatusSkippedBudget;
    char why[128];
    std::snprintf(why, sizeof why, "predicted %.3g s > --max-run-s %.3g s", predicted_s,
                  config_.max_run_s);
    row.reason = why;
    return row;
  }

  WorkPrecisionRow measure(const std::string& name, bool adaptive, double setting,
                           const Scene& variant) const {
    const MeasuredRun run = measure_run(variant, config_.repeats, true, config_.repeat_budget_s);
    WorkPrecisionRow row;
    row.method = name;
    row.adaptive = adaptive;
    row.setting = setting;
    row.status = run.status;
    row.reason = run.reason;
    row.steps = run.steps;
    row.repeats = run.repeats;
    if (run.status == kStatusUnavailable) return row;
    row.wall_s = run.wall_s;
    row.cpu_s = run.cpu_s;
    row.force_evals = run.force_evals;
    row.newton_iterations = run.newton_iterations;
    row.linear_solves = run.linear_solves;
    row.factorizations = run.factorizations;
    if (run.ok()) {
      const TrajectoryError e = trajectory_error(run.trajectory, study_.reference_trajectory);
      row.error_rms_mm = 1e3 * e.rms_m;
      row.error_max_mm = 1e3 * e.max_m;
    }
    return row;
  }

  void record(const WorkPrecisionRow& row) {
    study_.rows.push_back(row);
    if (progress_) progress_(row);
  }

  const Scene& scene_;
  const WorkPrecisionConfig& config_;
  WorkPrecisionStudy& study_;
  const WorkPrecisionProgress& progress_;
};

std::vector<long long> explicit_steps(const WorkPrecisionConfig& c, Method m) {
  const auto it = c.steps_per_frame.find(m);
  return it == c.steps_per_frame.end() ? std::vector<long long>{} : it->second;
}

// An implicit method has no stability limit: without a given start it starts at the
// frame interval, the longest frame-aligned step.
double start_step(const WorkPrecisionConfig& c, const Scene& scene, Method m) {
  const auto it = c.start_step_s.find(m);
  if (it != c.start_step_s.end()) return it->second;
  return method_is_implicit(m) ? frame_aligned_step(scene, 1) : 0.0;
}

// A cost estimate per fixed step in force evaluations, only to predict a sweep's first
// run against the budget (later runs use the measured cost per step). Implicit: about 4
// Newton iterations, each a force evaluation and a solve, and a factorization now and
// then (~14 solves) on the face.
double evals_per_step(Method m) {
  return method_is_implicit(m) ? 12.0 : static_cast<double>(method_stages(m));
}

}  // namespace

WorkPrecisionStudy run_work_precision(const Scene& scene, const WorkPrecisionConfig& config,
                                      const WorkPrecisionProgress& progress,
                                      const ReferenceProgress& reference_progress) {
  if (!scene.has_skin()) throw std::invalid_argument("work-precision: the scene has no skin");
  WorkPrecisionStudy study;
  Sweeper sweeper(scene, config, study, progress);
  sweeper.run_reference(reference_progress);
  for (Method m : config.methods) {
    sweeper.fixed_sweep(method_name(m), evals_per_step(m), explicit_steps(config, m),
                        start_step(config, scene, m),
                        method_is_implicit(m) ? config.implicit_step_ratio : config.step_ratio);
  }
  for (Method m : config.methods) sweeper.adaptive_sweep(m);
  sweeper.fixed_sweep(kBulletMethodName, kBulletStepInForceEvals, config.bullet_steps_per_frame,
                      config.bullet_start_step_s, config.step_ratio);
  return study;
}

void write_work_precision_csv(const std::vector<WorkPrecisionRow>& rows, const std::string& path) {
  OutputFile f(path);
  f.print("%s\n", kWorkPrecisionHeader);
  for (const WorkPrecisionRow& r : rows) {
    f.print("%s,%d,%.9g,%.9g,%.9g,%.6g,%lld,%s,%lld,%lld,%lld\n", r.method.c_str(),
            r.adaptive ? 1 : 0, r.setting, r.error_rms_mm, r.error_max_mm, r.wall_s, r.force_evals,
            r.status.c_str(), r.newton_iterations, r.linear_solves, r.factorizations);
  }
  f.close();
}

OrderFit fitted_order(const std::vector<WorkPrecisionRow>& rows, const std::string& method,
                      int smallest_steps) {
  std::vector<std::pair<double, double>> points;  // (step, error)
  for (const WorkPrecisionRow& r : rows) {
    if (r.method == method && !r.adaptive && r.ok()) points.emplace_back(r.setting, r.error_rms_mm);
  }
  std::sort(points.begin(), points.end());
  if (smallest_steps > 0 && points.size() > static_cast<std::size_t>(smallest_steps)) {
    points.resize(static_cast<std::size_t>(smallest_steps));
  }
  std::vector<double> h, e;
  for (const auto& [step, error] : points) {
    h.push_back(step);
    e.push_back(error);
  }
  const LogLogFit fit = fit_loglog(h, e);
  return OrderFit{fit.slope, fit.r_squared, fit.points};
}

CostAtError cost_at_error(const std::vector<WorkPrecisionRow>& rows, const std::string& method,
                          bool adaptive, double target_rms_mm) {
  CostAtError out;
  out.method = method;
  out.adaptive = adaptive;
  std::vector<const WorkPrecisionRow*> curve;
  bool any_failed = false;
  for (const WorkPrecisionRow& r : rows) {
    if (r.method != method || r.adaptive != adaptive) continue;
    if (r.ok() && r.error_rms_mm > 0.0) curve.push_back(&r);
    if (r.status == kStatusDiverged) any_failed = true;
  }
  std::sort(curve.begin(), curve.end(), [](const WorkPrecisionRow* a, const WorkPrecisionRow* b) {
    return a->wall_s < b->wall_s;
  });
  // The cheapest run that meets the target; every cheaper one misses it.
  const auto meets = std::find_if(curve.begin(), curve.end(), [&](const WorkPrecisionRow* r) {
    return r->error_rms_mm <= target_rms_mm;
  });
  if (meets == curve.end()) {
    out.basis = "unreached";
    return out;
  }
  const WorkPrecisionRow& hit = **meets;
  out.setting = hit.setting;
  if (meets == curve.begin()) {
    out.basis = (!adaptive && any_failed) ? "stability_limited" : "cheapest_run";
    out.wall_s = hit.wall_s;
    out.cpu_s = hit.cpu_s;
    out.force_evals = static_cast<double>(hit.force_evals);
    out.newton_iterations = static_cast<double>(hit.newton_iterations);
    out.linear_solves = static_cast<double>(hit.linear_solves);
    out.factorizations = static_cast<double>(hit.factorizations);
    return out;
  }
  const WorkPrecisionRow& miss = **(meets - 1);
  out.basis = "interpolated";
  // Along the segment, cost as a function of error, straight on log-log axes.
  out.wall_s = interpolate_loglog(miss.error_rms_mm, miss.wall_s, hit.error_rms_mm, hit.wall_s,
                                  target_rms_mm);
  out.cpu_s =
      interpolate_loglog(miss.error_rms_mm, miss.cpu_s, hit.error_rms_mm, hit.cpu_s, target_rms_mm);
  // A count, log-log along the same segment; a zero count (explicit curves' Newton
  // work) stays zero.
  auto count_at_target = [&](long long at_miss, long long at_hit) {
    if (at_miss <= 0 || at_hit <= 0) return static_cast<double>(at_hit);
    return interpolate_loglog(miss.error_rms_mm, static_cast<double>(at_miss), hit.error_rms_mm,
                              static_cast<double>(at_hit), target_rms_mm);
  };
  out.force_evals = count_at_target(miss.force_evals, hit.force_evals);
  out.newton_iterations = count_at_target(miss.newton_iterations, hit.newton_iterations);
  out.linear_solves = count_at_target(miss.linear_solves, hit.linear_solves);
  out.factorizations = count_at_target(miss.factorizations, hit.factorizations);
  return out;
}

}  // namespace jawsim
