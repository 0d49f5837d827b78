#include "jawsim/study/scaling.hpp"

#include "jawsim/base/output_file.hpp"
#include "jawsim/lattice/forces.hpp"
#include "jawsim/study/measured_run.hpp"
#include "jawsim/study/spectrum.hpp"
#include "jawsim/study/stability_theory.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>

namespace jawsim {

namespace {

struct MeshScene {
  StudyMesh mesh = StudyMesh::kScene;
  Scene scene;
  double omega_max_rad_s = 0.0;
  double theory_step_s = 0.0;           ///< RK4, over the extremal modes
  double seconds_per_force_eval = 0.0;  ///< measured on this machine now
};

// The scene without its skin: what the jaw rig alone costs.
Scene rig_only(const Scene& scene) {
  Scene s = scene;
  s.skin = std::make_shared<const SkinModel>();
  s.face.reset();
  s.initial = SkinState{};
  return s;
}

// The largest frame-aligned step not above h.
double frame_aligned_below(const Scene& scene, double h) {
  const double n = std::max(1.0, std::ceil(1.0 / (scene.fps * h) - 1e-9));
  return frame_aligned_step(scene, static_cast<long long>(n));
}

// Times net-force evaluations until 0.2 s or 200 of them: the cost model that sizes runs.
double time_force_eval_s(const Scene& scene) {
  const SkinModel& model = *scene.skin;
  Eigen::VectorXd f(scene.initial.x_W.size());
  const AllBodyKinematics bodies{};
  const auto start = std::chrono::steady_clock::now();
  int evals = 0;
  double elapsed = 0.0;
  do {
    compute_net_forces(model, bodies, scene.initial.x_W.data(), scene.initial.v_W.data(), f.data());
    ++evals;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  } while (elapsed < 0.2 && evals < 200);
  return elapsed / evals;
}

MeshScene load_mesh(const std::filesystem::path& file, StudyMesh mesh) {
  MeshScene ms;
  ms.mesh = mesh;
  ms.scene = load_study_scene(file, mesh);
  SpectrumOptions options;
  options.euler_bound = false;  // RK4 needs the fastest and the most damped modes only
  const LatticeSpectrum sp =
      lattice_spectrum(*ms.scene.skin, ms.scene.initial, AllBodyKinematics{}, options);
  ms.omega_max_rad_s = sp.fastest.omega_rad_s;
  ms.theory_step_s = stable_step_s(Method::kRk4, sp);
  ms.seconds_per_force_eval = time_force_eval_s(ms.scene);
  return ms;
}

constexpr const char* kImplicitCommonBasis = "implicit_common";

class ScalingRunner {
 public:
  ScalingRunner(const ScalingConfig& config, ScalingStudy& study, const ScalingProgress& progress)
      : config_(config), study_(study), progress_(progress) {}

  // Simulated time for about target_run_s of wall time at step h.
  double duration_for(const MeshScene& ms, double h) const {
    const double per_sim_s = method_stages(Method::kRk4) / h * ms.seconds_per_force_eval;
    const Scene& s = ms.scene;
    const double longest = std::max(1, config_.frames) / static_cast<double>(s.fps);
    return std::clamp(config_.target_run_s / per_sim_s, config_.min_steps * h, longest);
  }

  ScalingRow run(const MeshScene& ms, double h, const char* basis) {
    return run(ms, Method::kRk4, h, duration_for(ms, h), basis);
  }

  ScalingRow run(const MeshScene& ms, Method method, double h, double duration, const char* basis) {
    const Scene variant = fixed_step_variant(duration_variant(ms.scene, duration), method, h);
    const MeasuredRun run = measure_run(variant, config_.repeats, false, config_.repeat_budget_s);
    ScalingRow row;
    row.mesh = study_mesh_name(ms.mesh);
    row.step_basis = basis;
    row.method = method_name(method);
    row.newton_iterations = run.newton_iterations;
    row.linear_solves = run.linear_solves;
    row.factorizations = run.factorizations;
    row.nodes = ms.scene.skin->node_count();
    row.springs = ms.scene.skin->spring_count();
    row.anchors = ms.scene.skin->anchor_count();
    row.omega_max_rad_s = ms.omega_max_rad_s;
    row.dt_s = h;
    row.sim_time_s = run.sim_time_s;
    row.wall_s = run.wall_s;
    row.rig_wall_s = rig_wall_s(ms.scene, duration);
    row.force_evals = run.force_evals;
    row.status = run.status;
    if (run.sim_time_s > 0.0) {
      row.wall_s_per_sim_s = run.wall_s / run.sim_time_s;
      row.skin_wall_s_per_sim_s = std::max(run.wall_s - row.rig_wall_s, 0.0) / run.sim_time_s;
    }
    study_.rows.push_back(row);
    if (progress_) progress_(row);
    return row;
  }

  // The mesh's own step: a fraction of its theoretical limit, halved while it diverges.
  std::optional<ScalingRow> run_own(const MeshScene& ms) {
    double h = frame_aligned_below(ms.scene, config_.step_fraction * ms.theory_step_s);
    for (int k = 0; k <= config_.max_halvings; ++k) {
      const ScalingRow row = run(ms, h, "own");
      if (row.status == kStatusOk) return row;
      h = frame_aligned_below(ms.scene, 0.5 * h);
    }
    return std::nullopt;
  }

 private:
  double rig_wall_s(const Scene& scene, double duration) {
    const auto it = rig_cache_.find(duration);
    if (it != rig_cache_.end()) return it->second;
    const MeasuredRun rig = measure_run(rig_only(duration_variant(scene, duration)),
                                        config_.repeats, false, config_.repeat_budget_s);
    return rig_cache_[duration] = rig.wall_s;
  }

  const ScalingConfig& config_;
  ScalingStudy& study_;
  const ScalingProgress& progress_;
  std::map<double, double> rig_cache_;
};

LogLogFit fit_rows(const ScalingStudy& study, const std::string& basis,
                   const std::string& method = "rk4") {
  std::vector<double> nodes, cost;
  for (const ScalingRow& r : study.rows) {
    if (r.step_basis == basis && r.method == method && r.status == kStatusOk) {
      nodes.push_back(r.nodes);
      cost.push_back(r.skin_wall_s_per_sim_s);
    }
  }
  return fit_loglog(nodes, cost);
}

// The implicit methods on every mesh at one common step over implicit_duration_s.
void run_implicit(const std::vector<MeshScene>& meshes, const ScalingConfig& config,
                  ScalingRunner& runner, ScalingStudy& study) {
  if (meshes.empty()) return;
  const Scene& first = meshes.front().scene;
  // Whole frames, at least one; the common step lands on them (1 / (fps n)).
  const double duration =
      std::max(1.0, std::round(config.implicit_duration_s * first.fps)) / first.fps;
  const double h = config.implicit_dt_s > 0.0 ? frame_aligned_below(first, config.implicit_dt_s)
                                              : frame_aligned_step(first, 1);
  study.implicit_duration_s = duration;
  for (Method m : config.implicit_methods) {
    ImplicitScalingFit f;
    f.method = m;
    f.dt_s = h;
    for (const MeshScene& ms : meshes) runner.run(ms, m, h, duration, kImplicitCommonBasis);
    f.fit = fit_rows(study, kImplicitCommonBasis, method_name(m));
    // From the smallest to the largest mesh that ran: the goal is stated so.
    const ScalingRow* lo = nullptr;
    const ScalingRow* hi = nullptr;
    for (const ScalingRow& r : study.rows) {
      if (r.step_basis != kImplicitCommonBasis || r.method != method_name(m) ||
          r.status != kStatusOk) {
        continue;
      }
      if (!lo || r.nodes < lo->nodes) lo = &r;
      if (!hi || r.nodes > hi->nodes) hi = &r;
    }
    if (lo && hi && hi->nodes > lo->nodes && lo->skin_wall_s_per_sim_s > 0.0) {
      f.coarse_to_fine = std::log(hi->skin_wall_s_per_sim_s / lo->skin_wall_s_per_sim_s) /
                         std::log(static_cast<double>(hi->nodes) / lo->nodes);
    }
    study.implicit_fits.push_back(f);
  }
}

}  // namespace

ScalingStudy run_scaling(const std::filesystem::path& scene_file, const ScalingConfig& config,
                         const ScalingProgress& progress) {
  std::vector<MeshScene> meshes;
  for (StudyMesh m : config.meshes) meshes.push_back(load_mesh(scene_file, m));
  ScalingStudy study;
  ScalingRunner runner(config, study, progress);
  std::vector<std::optional<ScalingRow>> own;
  double common = std::numeric_limits<double>::infinity();
  for (const MeshScene& ms : meshes) {
    own.push_back(runner.run_own(ms));
    if (own.back()) common = std::min(common, own.back()->dt_s);
  }
  if (!std::isfinite(common)) return study;
  study.common_dt_s = common;
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    if (own[i] && own[i]->dt_s == common) {  // already measured at this step
      ScalingRow row = *own[i];
      row.step_basis = "common";
      study.rows.push_back(row);
      if (progress) progress(row);
    } else {
      runner.run(meshes[i], common, "common");
    }
  }
  study.common_fit = fit_rows(study, "common");
  study.own_fit = fit_rows(study, "own");
  run_implicit(meshes, config, runner, study);
  return study;
}

void write_scaling_csv(const ScalingStudy& study, const std::string& path) {
  OutputFile f(path);
  f.write(
      "mesh,step_basis,nodes,springs,anchors,omega_max_rad_s,dt_s,sim_time_s,wall_s,"
      "rig_wall_s,wall_s_per_sim_s,skin_wall_s_per_sim_s,force_evals,status,method,"
      "newton_iterations,linear_solves,factorizations\n");
  for (const ScalingRow& r : study.rows) {
    f.print("%s,%s,%d,%d,%d,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g,%.6g,%lld,%s,%s,%lld,%lld,%lld\n",
            r.mesh.c_str(), r.step_basis.c_str(), r.nodes, r.springs, r.anchors, r.omega_max_rad_s,
            r.dt_s, r.sim_time_s, r.wall_s, r.rig_wall_s, r.wall_s_per_sim_s,
            r.skin_wall_s_per_sim_s, r.force_evals, r.status.c_str(), r.method.c_str(),
            r.newton_iterations, r.linear_solves, r.factorizations);
  }
  f.close();
}

}  // namespace jawsim
