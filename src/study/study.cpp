// `jawsim study`: the sweeps of work_precision.hpp, stability_sweep.hpp and scaling.hpp
// on one scene, the headline figures in study_summary.json, the charts by
// tools/plot_study.py.

#include "jawsim/study/study.hpp"

#include "jawsim/base/output_file.hpp"

#include "jawsim/base/errors.hpp"
#include "jawsim/run/output_dir.hpp"
#include "jawsim/study/charts.hpp"
#include "jawsim/study/measured_run.hpp"
#include "jawsim/study/scaling.hpp"
#include "jawsim/study/spectrum.hpp"
#include "jawsim/study/stability_sweep.hpp"
#include "jawsim/study/stability_theory.hpp"
#include "jawsim/study/work_precision.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <fstream>
#include <limits>
#include <map>
#include <thread>

namespace jawsim {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kSqrt8 = 2.8284271247461903;  // RK4's limit h omega, undamped
/// Equal-error targets of the summary, mm RMS; the first is the headline.
constexpr double kTargetsMm[] = {0.1, 1e-2, 1e-3, 1e-4, 1e-5};
constexpr const char* kCurveNames[] = {"euler",          "midpoint", "rk4",
                                       "backward_euler", "bdf2",     kBulletMethodName};
constexpr const char* kImplicitNames[] = {"backward_euler", "bdf2"};

bool is_implicit_name(const std::string& name) {
  const std::optional<Method> m = method_from_name(name);
  return m && method_is_implicit(*m);
}

/// The options with the defaults of the chosen mode filled in.
struct Plan {
  bool quick = false;
  int repeats = 3;
  double repeat_budget_s = 15.0;
  /// Work-precision window; unset: the scene's whole duration (quick: 0.6 s). The
  /// question the study answers is the cost of the scene at a tolerance, and a window
  /// weights the fixed costs (the start at rest, the analysis) more than the scene does:
  /// on chew.json the implicit-to-Bullet ratio is 0.136 over 0.6 s and 0.054 over 3.2 s.
  std::optional<double> duration_s;
  StudyMesh mesh = StudyMesh::kScene;
  bool mesh_given = false;  // --mesh (quick's coarse default applies to face scenes only)
  double max_run_s = 40.0;
  std::vector<double> rtols = {1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8};
  int max_fixed_runs = 8;
  int bisections = 6;
  int scaling_frames = 3;
  double scaling_implicit_duration_s = 0.6;  ///< the implicit scaling runs' span
};

Plan make_plan(const StudyOptions& o) {
  Plan p;
  p.quick = o.quick;
  if (o.quick) {
    p.repeats = 1;
    p.mesh = StudyMesh::kCoarse;
    p.max_run_s = 20.0;
    p.rtols = {1e-2, 1e-4, 1e-6, 1e-8};
    p.max_fixed_runs = 5;
    p.bisections = 4;
    p.scaling_frames = 2;
    p.scaling_implicit_duration_s = 0.2;
    p.duration_s = 0.6;
  }
  if (o.repeats) p.repeats = *o.repeats;
  if (o.duration_s) p.duration_s = *o.duration_s;
  if (o.mesh) {
    p.mesh = *o.mesh;
    p.mesh_given = true;
  }
  if (o.max_run_s) p.max_run_s = *o.max_run_s;
  return p;
}

void check_plan(const Plan& p) {
  if (p.repeats < 1) throw InputError("command line", "--repeats", "must be an integer >= 1");
  if (p.duration_s && !(std::isfinite(*p.duration_s) && *p.duration_s > 0.0)) {
    throw InputError("command line", "--duration", "must be a finite number > 0");
  }
  if (!(p.max_run_s > 0.0)) throw InputError("command line", "--max-run-s", "must be > 0");
}

/// Progress lines: "study [  12.3 s] ...".
class Log {
 public:
  explicit Log(std::FILE* out) : out_(out), start_(std::chrono::steady_clock::now()) {}
  double elapsed_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
#if defined(__GNUC__)
  __attribute__((format(printf, 2, 3)))
#endif
  void
  line(const char* format, ...) const {
    if (out_ == nullptr) return;
    std::fprintf(out_, "study [%7.1f s] ", elapsed_s());
    va_list args;
    va_start(args, format);
    std::vfprintf(out_, format, args);
    va_end(args);
    std::fputc('\n', out_);
    std::fflush(out_);
  }

 private:
  std::FILE* out_;
  std::chrono::steady_clock::time_point start_;
};

std::string read_first_line_with(const char* file, const std::string& key) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) != 0) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    const auto begin = line.find_first_not_of(" \t", colon + 1);
    return begin == std::string::npos ? "" : line.substr(begin);
  }
  return "";
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

json machine_json() {
  return {{"cpu", read_first_line_with("/proc/cpuinfo", "model name")},
          {"cores", std::thread::hardware_concurrency()},
          {"load_average_at_start", load_average()}};
}

// Numbers that may be NaN become null in JSON.
json number(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

// ---------------------------------------------------------------------------------------
// Spectrum

json mode_json(const ModeShape& m) {
  return {{"omega_rad_s", m.omega_rad_s},           {"damping_ratio", m.damping_ratio},
          {"damping_rate_1_s", m.damping_rate_1_s}, {"lanczos_iterations", m.iterations},
          {"relative_residual", m.residual},        {"converged", m.converged}};
}

json spectrum_json(const LatticeSpectrum& s, const SkinModel& model) {
  json j;
  j["about"] =
      "Lanczos on K phi = lambda M phi (fastest mode) and K phi = lambda C phi (least damped "
      "for its stiffness), K and C by central differences of compute_net_forces about the "
      "initial state";
  j["omega_max_rad_s"] = s.fastest.omega_rad_s;
  j["omega_max_gershgorin_bound_rad_s"] = gershgorin_omega_max(model);
  j["fastest_mode"] = mode_json(s.fastest);
  if (s.has_damped_bound) {
    j["least_damped_mode"] = mode_json(s.least_damped);
    j["euler_step_bound_s"] = s.euler_step_bound_s;
  }
  if (s.has_most_damped) j["most_damped_mode"] = mode_json(s.most_damped);
  json theory = json::object();
  for (Method m : {Method::kEuler, Method::kMidpoint, Method::kRk4}) {
    theory[method_name(m)] = stable_step_s(m, s);
  }
  j["theory_stable_step_s"] = theory;
  j["rk4_undamped_limit_s"] = kSqrt8 / s.fastest.omega_rad_s;
  return j;
}

// ---------------------------------------------------------------------------------------
// Stability

StabilityConfig stability_config(const Plan& plan) {
  StabilityConfig c;
  c.bisections = plan.bisections;
  c.max_run_s = plan.max_run_s;
  return c;
}

json stability_json(const StabilityStudy& st) {
  json j;
  j["duration_s"] = st.duration_s;
  j["frame_interval_s"] = st.frame_interval_s;
  j["growth_factor"] = st.growth_factor;
  j["criterion"] =
      "failed: the integrator diverged (non-finite state, node past the divergence radius), "
      "or within the fixed time the largest node displacement exceeded growth_factor x, or "
      "the kinetic energy growth_factor^2 x, that of the reference run (RK4 at half its "
      "theoretical limit)";
  j["reference_dt_s"] = st.reference_dt_s;
  j["reference_max_displacement_m"] = st.reference_displacement_m;
  j["reference_max_kinetic_energy_J"] = st.reference_kinetic_J;
  json limits = json::object();
  for (const StabilityLimit& l : st.limits) {
    json m;
    m["bracketed"] = l.bracketed;
    m["measured_failure_step_s"] = l.bracketed ? json(l.measured_s) : json(nullptr);
    m["last_stable_step_s"] = l.last_stable_s > 0.0 ? json(l.last_stable_s) : json(nullptr);
    m["first_failed_step_s"] = l.first_failed_s > 0.0 ? json(l.first_failed_s) : json(nullptr);
    // Infinite for the L-stable methods: null in JSON, with theory_unbounded saying why.
    m["theory_undamped_step_s"] = number(l.theory_undamped_s);
    m["theory_damped_step_s"] = number(l.theory_damped_s);
    m["theory_growth_within_fixed_time_step_s"] = number(l.theory_growth_s);
    if (method_is_implicit(l.method)) {
      m["theory_unbounded"] = true;
      m["no_failure_up_to_s"] =
          l.no_failure_up_to_s > 0.0 ? json(l.no_failure_up_to_s) : json(nullptr);
      m["no_failure_up_to_frame_intervals"] = l.no_failure_up_to_s / st.frame_interval_s;
      m["steps_probed"] = std::count_if(st.runs.begin(), st.runs.end(), [&](const StabilityRun& r) {
        return r.method == l.method;
      });
      if (l.no_failure_up_to_s > 0.0) {
        char text[160];
        std::snprintf(text, sizeof text, "no failure up to %.4g ms (%.3g frame intervals)",
                      1e3 * l.no_failure_up_to_s, l.no_failure_up_to_s / st.frame_interval_s);
        m["summary"] = text;
      }
    }
    if (l.bracketed && l.theory_damped_s > 0.0) {
      m["measured_over_theory_damped"] = l.measured_s / l.theory_damped_s;
    }
    if (l.bracketed && l.theory_undamped_s > 0.0) {
      m["measured_over_theory_undamped"] = l.measured_s / l.theory_undamped_s;
    }
    m["meaning"] = l.meaning;
    limits[method_name(l.method)] = m;
  }
  j["limits"] = limits;
  return j;
}

void log_stability_table(const Log& log, const StabilityStudy& st) {
  log.line("stability: omega_max = %.6g rad/s; fixed time %.4g s; growth factor %g",
           st.spectrum.fastest.omega_rad_s, st.duration_s, st.growth_factor);
  for (const StabilityLimit& l : st.limits) {
    if (method_is_implicit(l.method) && l.no_failure_up_to_s > 0.0) {
      log.line("stability: %-8s no failure up to %.4g ms (%.3g frame intervals, h omega_max %.0f)",
               method_name(l.method), 1e3 * l.no_failure_up_to_s,
               l.no_failure_up_to_s / st.frame_interval_s,
               l.no_failure_up_to_s * st.spectrum.fastest.omega_rad_s);
    } else if (l.bracketed) {
      log.line(
          "stability: %-8s measured failure step %.4g ms (stable %.4g, failed %.4g); theory: "
          "undamped %.4g ms, with damping %.4g ms, growth x%g within the fixed time %.4g ms",
          method_name(l.method), 1e3 * l.measured_s, 1e3 * l.last_stable_s, 1e3 * l.first_failed_s,
          1e3 * l.theory_undamped_s, 1e3 * l.theory_damped_s, st.growth_factor,
          1e3 * l.theory_growth_s);
    } else {
      log.line("stability: %-8s not bracketed (stable up to %.4g ms, failed from %.4g ms)",
               method_name(l.method), 1e3 * l.last_stable_s, 1e3 * l.first_failed_s);
    }
    log.line("stability: %-8s meaning: %s", method_name(l.method), l.meaning.c_str());
  }
}

// ---------------------------------------------------------------------------------------
// Work-precision

long long steps_per_frame_below(const Scene& scene, double h) {
  return std::max(1LL, static_cast<long long>(std::ceil(1.0 / (scene.fps * h) - 1e-9)));
}

// Each fixed sweep starts at 1.8 x the method's failure step, from the stability sweep
// when it ran, else from theory: with steps falling by sqrt(2) its first two runs show
// the failure and its third is at 0.9 x the limit, about the cheapest stable run the
// method has, the fair comparison where every method is limited by stability.
constexpr double kSweepStartFactor = 1.8;

double sweep_start_step_s(Method m, const LatticeSpectrum& sp, const StabilityStudy* st) {
  if (st) {
    for (const StabilityLimit& l : st->limits) {
      if (l.method == m && l.bracketed) return kSweepStartFactor * l.measured_s;
    }
  }
  const double damped = stable_step_s(m, sp);
  return kSweepStartFactor * (damped > 0.0 ? damped : kSqrt8 / sp.fastest.omega_rad_s);
}

WorkPrecisionConfig work_precision_config(const Scene& scene, const Plan& plan,
                                          const LatticeSpectrum& sp, const StabilityStudy* st) {
  WorkPrecisionConfig c;
  // Explicit methods start past their failure step; implicit ones at the frame interval
  // (run_work_precision's default for them: they have no failure step).
  for (Method m : c.methods) {
    if (!method_is_implicit(m)) c.start_step_s[m] = sweep_start_step_s(m, sp, st);
  }
  // Implicit runs keep the scene's Newton tolerance at the step it was set for (the
  // scene's dt_s when its method is implicit, else the frame interval) and tighten it
  // below (work_precision.hpp).
  c.implicit_newton_tol_step_s =
      method_is_implicit(scene.integrator.method) ? scene.integrator.dt_s : 1.0 / scene.fps;
  // Bullet integrates symplectic Euler: stable for undamped modes while h omega < 2.
  c.bullet_start_step_s = kSweepStartFactor * 2.0 / sp.fastest.omega_rad_s;
  c.rtols = plan.rtols;
  c.max_fixed_runs = plan.max_fixed_runs;
  c.repeats = plan.repeats;
  c.repeat_budget_s = plan.repeat_budget_s;
  c.max_run_s = plan.max_run_s;
  // Reference: RK4 at 0.14 of its limit: its error ~ (h omega)^4 is then ~1e-3 of that of
  // RK4 at half its limit, the sweeps' most accurate fixed run; and at least 16 steps per
  // frame, for lattices so soft that the frame interval caps every sweep's step.
  c.reference_steps_per_frame =
      std::max(16LL, steps_per_frame_below(scene, 0.14 * stable_step_s(Method::kRk4, sp)));
  c.floor_factor = 10.0;
  return c;
}

void log_row(const Log& log, const WorkPrecisionRow& r) {
  char what[64];
  if (r.adaptive)
    std::snprintf(what, sizeof what, "adaptive rtol %.0e", r.setting);
  else
    std::snprintf(what, sizeof what, "fixed h %.4g ms", 1e3 * r.setting);
  if (r.ok() && r.newton_iterations > 0) {
    log.line(
        "work-precision %-8s %-20s ok: error %.3g mm RMS (max %.3g), %.3g s, %lld force "
        "evaluations, %lld Newton iterations, %lld solves, %lld factorizations, %d repeat(s)",
        r.method.c_str(), what, r.error_rms_mm, r.error_max_mm, r.wall_s, r.force_evals,
        r.newton_iterations, r.linear_solves, r.factorizations, r.repeats);
  } else if (r.ok()) {
    log.line(
        "work-precision %-8s %-20s ok: error %.3g mm RMS (max %.3g), %.3g s, %lld force "
        "evaluations, %d repeat(s)",
        r.method.c_str(), what, r.error_rms_mm, r.error_max_mm, r.wall_s, r.force_evals, r.repeats);
  } else {
    log.line("work-precision %-8s %-20s %s: %s", r.method.c_str(), what, r.status.c_str(),
             r.reason.c_str());
  }
}

json cost_json(const CostAtError& c) {
  json j = {{"wall_s", number(c.wall_s)},
            {"cpu_s", number(c.cpu_s)},
            {"force_evals", number(c.force_evals)},
            {"basis", c.basis},
            {"setting", number(c.setting)}};
  if (is_implicit_name(c.method)) {
    j["newton_iterations"] = number(c.newton_iterations);
    j["linear_solves"] = number(c.linear_solves);
    j["factorizations"] = number(c.factorizations);
  }
  return j;
}

// An implicit method's cheapest fixed run at the frame interval: it meets the target
// with the longest frame-aligned step there is, so its cost there is set by the frames
// (fixed steps land on them), not by stability or accuracy.
void mark_frame_limited(CostAtError& c, double frame_interval_s) {
  if (!c.adaptive && c.basis == "cheapest_run" && is_implicit_name(c.method) &&
      std::abs(c.setting - frame_interval_s) <= 1e-9 * frame_interval_s) {
    c.basis = "frame_limited";
  }
}

// For one target: each curve's cost, each method's best curve, ratios to the fastest.
json equal_error_json(const std::vector<WorkPrecisionRow>& rows, double target_mm,
                      double frame_interval_s) {
  json j;
  j["target_rms_mm"] = target_mm;
  json methods = json::object();
  std::string fastest;
  double fastest_s = std::numeric_limits<double>::infinity();
  std::map<std::string, double> best_s, best_cpu_s;
  for (const char* name : kCurveNames) {
    CostAtError fixed = cost_at_error(rows, name, false, target_mm);
    const CostAtError adaptive = cost_at_error(rows, name, true, target_mm);
    mark_frame_limited(fixed, frame_interval_s);
    const bool any_rows = std::any_of(rows.begin(), rows.end(),
                                      [&](const WorkPrecisionRow& r) { return r.method == name; });
    if (!any_rows) continue;
    json m;
    m["fixed"] = cost_json(fixed);
    if (std::string(name) != kBulletMethodName) m["adaptive"] = cost_json(adaptive);
    const bool use_adaptive = std::isfinite(adaptive.wall_s) && !(fixed.wall_s <= adaptive.wall_s);
    const CostAtError& best = use_adaptive ? adaptive : fixed;
    m["wall_s"] = number(best.wall_s);
    m["cpu_s"] = number(best.cpu_s);
    m["force_evals"] = number(best.force_evals);
    if (is_implicit_name(name)) {
      m["newton_iterations"] = number(best.newton_iterations);
      m["linear_solves"] = number(best.linear_solves);
      m["factorizations"] = number(best.factorizations);
    }
    m["curve"] = std::isfinite(best.wall_s) ? (use_adaptive ? "adaptive" : "fixed") : "none";
    m["basis"] = best.basis;
    methods[name] = m;
    if (std::isfinite(best.wall_s)) {
      best_s[name] = best.wall_s;
      best_cpu_s[name] = best.cpu_s;
      if (best.wall_s < fastest_s && std::string(name) != kBulletMethodName) {
        fastest_s = best.wall_s;
        fastest = name;
      }
    }
  }
  j["methods"] = methods;
  j["fastest_lattice_method"] = fastest.empty() ? json(nullptr) : json(fastest);
  json ratios = json::object();
  for (const auto& [name, s] : best_s) {
    if (!fastest.empty()) ratios[name] = s / fastest_s;
  }
  j["time_over_fastest_lattice_method"] = ratios;
  // The same in CPU time of the fastest (by wall time) lattice method: steadier on a
  // shared machine, where wall time also counts other processes.
  json cpu_ratios = json::object();
  for (const auto& [name, s] : best_cpu_s) {
    if (!fastest.empty()) cpu_ratios[name] = s / best_cpu_s[fastest];
  }
  j["cpu_time_over_fastest_lattice_method"] = cpu_ratios;
  if (best_s.count(kBulletMethodName) && !fastest.empty()) {
    j["bullet_time_over_fastest_lattice_method"] = best_s[kBulletMethodName] / fastest_s;
    j["bullet_cpu_time_over_fastest_lattice_method"] =
        best_cpu_s[kBulletMethodName] / best_cpu_s[fastest];
  }
  // The issue-14 figure: the best implicit method against the Bullet skin, same run.
  std::string best_implicit;
  for (const char* name : kImplicitNames) {
    if (best_s.count(name) && (best_implicit.empty() || best_s[name] < best_s[best_implicit])) {
      best_implicit = name;
    }
  }
  j["best_implicit_method"] = best_implicit.empty() ? json(nullptr) : json(best_implicit);
  if (!best_implicit.empty() && best_s.count(kBulletMethodName)) {
    j["best_implicit_time_over_bullet"] = best_s[best_implicit] / best_s[kBulletMethodName];
    j["best_implicit_cpu_time_over_bullet"] =
        best_cpu_s[best_implicit] / best_cpu_s[kBulletMethodName];
  }
  return j;
}

json work_precision_json(const WorkPrecisionStudy& wp, const Scene& base) {
  json j;
  const ReferenceCheck& ref = wp.reference;
  j["duration_s"] = base.duration_s;
  j["fps"] = base.fps;
  j["frames_compared"] = base.frame_count() - 1;
  j["error"] = "RMS over nodes and frames 1..K of |x - x_ref| (and the max node error), mm";
  j["cost"] =
      "median wall time of simulate() over the repeats (jaw rig included), force evaluations "
      "(the Bullet skin counts its steps); at_equal_error also gives the median CPU time of "
      "the thread, which on a shared machine leaves out the time other processes held the "
      "core";
  j["adaptive_atol"] = "atol_m = rtol * 0.01 m";
  j["sleeping"] =
      "disabled in every run: sleeping lets a node at rest stand still with an error up to "
      "sleep_force_N / k_node, a floor independent of step and tolerance that would flatten "
      "the convergence curves (see scene_as_configured for the scene's own settings)";
  j["reference"] = {{"method", "rk4"},
                    {"dt_s", ref.dt_s},
                    {"refined_dt_s", ref.refined_dt_s},
                    {"change_rms_mm", ref.change_rms_mm},
                    {"change_max_mm", ref.change_max_mm},
                    {"skin_motion_rms_mm", ref.motion_rms_mm},
                    {"extra_halvings", ref.halvings},
                    {"wall_s", ref.wall_s}};
  double smallest = std::numeric_limits<double>::infinity();
  for (const WorkPrecisionRow& r : wp.rows) {
    if (r.ok()) smallest = std::min(smallest, r.error_rms_mm);
  }
  j["smallest_error_plotted_mm"] = number(smallest);
  if (std::isfinite(smallest) && ref.change_rms_mm > 0.0) {
    j["smallest_error_over_reference_change"] = smallest / ref.change_rms_mm;
  }
  json orders = json::object();
  for (const char* name : kCurveNames) {
    const OrderFit all = fitted_order(wp.rows, name);
    const OrderFit small = fitted_order(wp.rows, name, 3);
    if (all.points >= 2) {
      orders[name] = {{"order_all_steps", all.order},
                      {"r_squared_all_steps", all.r_squared},
                      {"points", all.points},
                      {"order_3_smallest_steps", small.order},
                      {"r_squared_3_smallest_steps", small.r_squared}};
    }
  }
  j["fitted_orders_fixed_steps"] = orders;
  j["fitted_orders_about"] =
      "slope of log error_rms against log h over the ok fixed-step runs; near the stability "
      "limit the error is transient growth, not truncation, so the 3 smallest steps show "
      "the order";
  json targets = json::array();
  for (double t : kTargetsMm) targets.push_back(equal_error_json(wp.rows, t, 1.0 / base.fps));
  j["at_equal_error"] = targets;
  // What the CSV's fixed columns leave out: repeats, CPU time, steps, why a run failed.
  json runs = json::array();
  for (const WorkPrecisionRow& r : wp.rows) {
    runs.push_back({{"method", r.method},
                    {"adaptive", r.adaptive},
                    {"setting", r.setting},
                    {"status", r.status},
                    {"repeats", r.repeats},
                    {"wall_s", number(r.wall_s)},
                    {"cpu_s", number(r.cpu_s)},
                    {"steps", r.steps},
                    {"newton_iterations", r.newton_iterations},
                    {"linear_solves", r.linear_solves},
                    {"factorizations", r.factorizations},
                    {"reason", r.reason}});
  }
  j["runs"] = runs;
  json statuses = json::object();
  for (const WorkPrecisionRow& r : wp.rows) {
    if (!r.ok())
      statuses[r.method + (r.adaptive ? " adaptive " : " fixed ") + std::to_string(r.setting)] =
          r.status + ": " + r.reason;
  }
  j["runs_not_ok"] = statuses;
  return j;
}

void log_equal_error(const Log& log, const json& wp) {
  const json& headline = wp["at_equal_error"][0];
  log.line("at %.3g mm RMS:", headline["target_rms_mm"].get<double>());
  for (const auto& [name, m] : headline["methods"].items()) {
    const json ratio = headline["time_over_fastest_lattice_method"].value(name, json(nullptr));
    if (m["wall_s"].is_null()) {
      log.line("  %-8s not reached by any run", name.c_str());
      continue;
    }
    log.line(
        "  %-8s %.4g s wall (%.4g s CPU, %.0f force evaluations; %s steps, %s), %.3g x "
        "the fastest lattice method's wall time",
        name.c_str(), m["wall_s"].get<double>(), m["cpu_s"].get<double>(),
        m["force_evals"].get<double>(), m["curve"].get<std::string>().c_str(),
        m["basis"].get<std::string>().c_str(), ratio.get<double>());
    if (m.contains("newton_iterations") && m["newton_iterations"].is_number()) {
      log.line("  %-8s %.0f Newton iterations, %.0f linear solves, %.0f factorizations",
               name.c_str(), m["newton_iterations"].get<double>(), m["linear_solves"].get<double>(),
               m["factorizations"].get<double>());
    }
  }
  if (headline.contains("best_implicit_time_over_bullet")) {
    log.line("  best implicit method (%s) over the Bullet skin: %.3g x wall time, %.3g x CPU time",
             headline["best_implicit_method"].get<std::string>().c_str(),
             headline["best_implicit_time_over_bullet"].get<double>(),
             headline["best_implicit_cpu_time_over_bullet"].get<double>());
  }
}

// The scene exactly as configured (its method, step control, sleeping, backend) against
// the same reference: what the user's own settings buy.
json scene_as_configured_json(const Scene& base, const WorkPrecisionStudy& wp, const Plan& plan) {
  json j;
  j["method"] = base.skin_backend == SkinBackend::kBullet ? kBulletMethodName
                                                          : method_name(base.integrator.method);
  j["adaptive"] = base.integrator.adaptive;
  j["dt_s"] = base.integrator.dt_s;
  j["sleeping"] = base.integrator.activity.enabled;
  if (base.rest.enabled) {
    j["status"] = "not compared: rest mode integrates pseudo-time";
    return j;
  }
  const MeasuredRun run = measure_run(base, plan.repeats, true, plan.repeat_budget_s);
  j["status"] = run.status;
  j["wall_s"] = number(run.wall_s);
  j["force_evals"] = run.force_evals;
  if (run.ok()) {
    const TrajectoryError e = trajectory_error(run.trajectory, wp.reference_trajectory);
    j["error_rms_mm"] = 1e3 * e.rms_m;
    j["error_max_mm"] = 1e3 * e.max_m;
  } else {
    j["reason"] = run.reason;
  }
  return j;
}

// ---------------------------------------------------------------------------------------
// Scaling

json scaling_json(const ScalingStudy& sc) {
  json j;
  j["cost"] =
      "RK4 fixed steps: 'own' at 0.8 of each mesh's theoretical RK4 limit (halved "
      "while a run diverges), 'common' at the smallest own step; wall time per "
      "simulated second, the jaw rig's (rig-only run) subtracted before fitting "
      "cost ~ nodes^alpha";
  j["common_dt_s"] = sc.common_dt_s;
  j["exponent_common_step"] = sc.common_fit.slope;
  j["exponent_common_step_r_squared"] = sc.common_fit.r_squared;
  j["exponent_own_step"] = sc.own_fit.slope;
  j["exponent_own_step_r_squared"] = sc.own_fit.r_squared;
  json rows = json::array();
  for (const ScalingRow& r : sc.rows) {
    rows.push_back({{"mesh", r.mesh},
                    {"step_basis", r.step_basis},
                    {"method", r.method},
                    {"newton_iterations", r.newton_iterations},
                    {"factorizations", r.factorizations},
                    {"nodes", r.nodes},
                    {"dt_s", r.dt_s},
                    {"omega_max_rad_s", r.omega_max_rad_s},
                    {"wall_s_per_sim_s", r.wall_s_per_sim_s},
                    {"skin_wall_s_per_sim_s", r.skin_wall_s_per_sim_s},
                    {"status", r.status}});
  }
  j["rows"] = rows;
  json implicit = json::object();
  for (const ImplicitScalingFit& f : sc.implicit_fits) {
    implicit[method_name(f.method)] = {{"dt_s", f.dt_s},
                                       {"exponent_common_step", number(f.fit.slope)},
                                       {"r_squared", number(f.fit.r_squared)},
                                       {"points", f.fit.points},
                                       {"exponent_coarse_to_fine", number(f.coarse_to_fine)}};
  }
  j["implicit"] = implicit;
  j["implicit_cost"] =
      "each implicit method on every mesh at one common fixed step (the scene's dt_s when "
      "its method is implicit, else the frame interval), the scene's Newton settings, "
      "over implicit_duration_s; wall time per simulated second with the jaw rig's "
      "subtracted; exponent by log-log least squares over the meshes and from the "
      "coarsest to the finest alone";
  j["implicit_duration_s"] = sc.implicit_duration_s;
  return j;
}

// ---------------------------------------------------------------------------------------

Scene study_base_scene(const Scene& scene, double duration_s) {
  // A whole number of frames, at least one.
  const double frames = std::max(1.0, std::round(duration_s * scene.fps));
  return duration_variant(scene, frames / scene.fps);
}

void write_json(const fs::path& file, const json& j) {
  write_text_file(file, j.dump(2) + "\n");
}

std::string charts_step(const StudyOptions& options, const fs::path& dir, const Log& log) {
  if (!options.charts) return "skipped (--no-charts)";
  const std::optional<std::string> python = find_python_with_matplotlib(options.python);
  if (!python) {
    log.line(
        "charts: no Python with matplotlib found (Debian: apt-get install "
        "python3-matplotlib, or --python PATH); the CSVs are written, draw the charts "
        "later with: python3 %s DIR",
        plot_script().c_str());
    return "skipped: no Python with matplotlib (Debian package python3-matplotlib)";
  }
  log.line("charts: %s %s", python->c_str(), plot_script().c_str());
  const int status = run_plot_script(*python, dir);
  if (status != 0) {
    log.line("charts: plot_study.py failed (exit %d); the CSVs are written", status);
    return "failed: plot_study.py exit " + std::to_string(status);
  }
  return "written by " + plot_script().string();
}

}  // namespace

void run_study(const fs::path& scene_file, const fs::path& out_dir, const StudyOptions& options) {
  const Plan plan = make_plan(options);
  check_plan(plan);
  const Log log(options.log);
  Scene scene = load_study_scene(scene_file, StudyMesh::kScene);
  if (plan.mesh != StudyMesh::kScene && (scene.face || plan.mesh_given)) {
    scene = load_study_scene(scene_file, plan.mesh);
  }
  if (!scene.has_skin()) {
    throw InputError(scene.file, "skin", "the study integrates a skin; the scene has none");
  }
  StagedOutputDir out(out_dir);
  const Scene base = study_base_scene(scene, plan.duration_s.value_or(scene.duration_s));
  json summary;
  summary["scene"] = scene.file;
  summary["mesh"] = scene.face ? study_mesh_name(plan.mesh) : "scene (no face)";
  summary["nodes"] = scene.skin->node_count();
  summary["springs"] = scene.skin->spring_count();
  summary["anchors"] = scene.skin->anchor_count();
  summary["machine"] = machine_json();
  summary["options"] = {{"quick", plan.quick},
                        {"repeats", plan.repeats},
                        {"repeat_budget_s", plan.repeat_budget_s},
                        {"duration_s", base.duration_s},
                        {"max_run_s", plan.max_run_s},
                        {"rtols", plan.rtols}};
  log.line(
      "%s: %d nodes, %d springs, %d anchors (mesh: %s); work-precision over %.4g s, "
      "up to %d repeat(s), runs predicted over %.0f s skipped",
      scene.file.c_str(), scene.skin->node_count(), scene.skin->spring_count(),
      scene.skin->anchor_count(), study_mesh_name(plan.mesh), base.duration_s, plan.repeats,
      plan.max_run_s);

  const LatticeSpectrum spectrum =
      lattice_spectrum(*scene.skin, scene.initial, AllBodyKinematics{});
  log.line(
      "spectrum: omega_max = %.6g rad/s (zeta %.3g, Lanczos %d steps, residual %.1e; "
      "Gershgorin bound %.6g); RK4 limit 2 sqrt(2)/omega_max = %.4g ms",
      spectrum.fastest.omega_rad_s, spectrum.fastest.damping_ratio, spectrum.fastest.iterations,
      spectrum.fastest.residual, gershgorin_omega_max(*scene.skin),
      1e3 * kSqrt8 / spectrum.fastest.omega_rad_s);
  if (spectrum.has_damped_bound) {
    log.line(
        "spectrum: least damped for its stiffness: omega %.6g rad/s, zeta %.3g: Euler "
        "stable below 2 zeta/omega = %.4g ms",
        spectrum.least_damped.omega_rad_s, spectrum.least_damped.damping_ratio,
        1e3 * spectrum.euler_step_bound_s);
  }
  if (spectrum.has_most_damped) {
    log.line(
        "spectrum: most damped: damping rate %.6g 1/s (omega %.6g rad/s): on the real axis "
        "RK4 needs h < 2.785/rate = %.4g ms",
        spectrum.most_damped.damping_rate_1_s, spectrum.most_damped.omega_rad_s,
        1e3 * stable_h_omega(Method::kRk4, 1.0) / spectrum.most_damped.damping_rate_1_s);
  }
  summary["spectrum"] = spectrum_json(spectrum, *scene.skin);

  std::optional<StabilityStudy> stability;
  if (options.stability) {
    stability =
        run_stability_study(scene, spectrum, stability_config(plan), [&](const StabilityRun& r) {
          log.line(
              "stability %-8s h %.5g ms (h omega_max %.3f) %s: %s "
              "%s(%.2f s)",
              method_name(r.method), 1e3 * r.dt_s, r.h_omega_max, r.phase.c_str(), r.status.c_str(),
              r.criterion.c_str(), r.wall_s);
        });
    write_stability_csv(*stability, (out.staging() / "stability.csv").string());
    log_stability_table(log, *stability);
    summary["stability"] = stability_json(*stability);
  }

  if (options.work_precision) {
    const WorkPrecisionConfig config =
        work_precision_config(base, plan, spectrum, stability ? &*stability : nullptr);
    const WorkPrecisionStudy wp = run_work_precision(
        base, config, [&](const WorkPrecisionRow& r) { log_row(log, r); },
        [&](const ReferenceCheck& ref) {
          log.line(
              "work-precision reference: RK4 h %.4g ms; refined to %.4g ms it changes by "
              "%.3g mm RMS (max %.3g), against %.3g mm RMS of skin motion (%.1f s)",
              1e3 * ref.dt_s, 1e3 * ref.refined_dt_s, ref.change_rms_mm, ref.change_max_mm,
              ref.motion_rms_mm, ref.wall_s);
        });
    write_work_precision_csv(wp.rows, (out.staging() / "work_precision.csv").string());
    summary["work_precision"] = work_precision_json(wp, base);
    log_equal_error(log, summary["work_precision"]);
    summary["scene_as_configured"] = scene_as_configured_json(base, wp, plan);
    log.line("scene as configured: %s", summary["scene_as_configured"].dump().c_str());
  }

  if (options.scaling && scene.face) {
    ScalingConfig sc;
    sc.frames = plan.scaling_frames;
    sc.target_run_s = plan.quick ? 1.5 : 4.0;
    sc.repeats = plan.repeats;
    sc.repeat_budget_s = plan.repeat_budget_s;
    sc.implicit_dt_s =
        method_is_implicit(scene.integrator.method) ? scene.integrator.dt_s : 1.0 / scene.fps;
    sc.implicit_duration_s = plan.scaling_implicit_duration_s;
    const ScalingStudy scaling = run_scaling(scene_file, sc, [&](const ScalingRow& r) {
      log.line(
          "scaling %-7s %-4s %-15s step: %d nodes, h %.4g ms, %.4g s per simulated second "
          "(skin %.4g) %s",
          r.mesh.c_str(), r.method.c_str(), r.step_basis.c_str(), r.nodes, 1e3 * r.dt_s,
          r.wall_s_per_sim_s, r.skin_wall_s_per_sim_s, r.status.c_str());
    });
    write_scaling_csv(scaling, (out.staging() / "scaling.csv").string());
    summary["scaling"] = scaling_json(scaling);
    log.line("scaling: cost ~ nodes^%.3f at a common step, nodes^%.3f at each mesh's own step",
             scaling.common_fit.slope, scaling.own_fit.slope);
    for (const ImplicitScalingFit& f : scaling.implicit_fits) {
      log.line("scaling: %s at h %.4g ms: cost ~ nodes^%.3f (coarse to fine alone: %.3f)",
               method_name(f.method), 1e3 * f.dt_s, f.fit.slope, f.coarse_to_fine);
    }
  } else if (options.scaling) {
    summary["scaling"] = {{"status", "skipped: scaling needs a skin.face scene"}};
    log.line("scaling: skipped (the scene has no skin.face)");
  }

  summary["machine"]["load_average_at_end"] = load_average();
  summary["wall_time_s"] = log.elapsed_s();
  write_json(out.staging() / "study_summary.json", summary);
  summary["charts"] = charts_step(options, out.staging(), log);
  write_json(out.staging() / "study_summary.json", summary);
  out.commit();
  log.line("done in %.1f s -> %s", log.elapsed_s(), out_dir.c_str());
}

}  // namespace jawsim
