#include "run_summary.hpp"

#include "jawsim/run/skin_stepper.hpp"

#include <cmath>

namespace jawsim {

nlohmann::json run_summary_json(const Scene& scene, const SimulationResult& r) {
  const SkinModel& m = *scene.skin;
  const IntegratorConfig& c = scene.integrator;
  nlohmann::json j;
  j["status"] = r.outcome.ok() ? "ok" : "diverged";
  j["method"] = r.scheme.empty() ? method_name(c.method) : r.scheme;  // bullet: its own scheme
  j["adaptive"] = c.adaptive;
  j["skin"] = skin_backend_name(scene.skin_backend);
  j["nodes"] = m.node_count();
  j["springs"] = m.spring_count();
  j["anchors"] = m.anchor_count();
  j["frames"] = r.frames;
  j["sim_time_s"] = r.sim_time_s;
  j["wall_time_s"] = r.wall_time_s;
  j["steps_accepted"] = r.stats.steps_accepted;
  j["steps_rejected"] = r.stats.steps_rejected;
  j["force_evals"] = r.stats.force_evals;
  // Implicit methods and the static rest solve (0 for the explicit methods).
  j["newton_iterations"] = r.stats.newton_iterations;
  j["linear_solves"] = r.stats.linear_solves;
  j["factorizations"] = r.stats.factorizations;
  j["cg_iterations"] = r.stats.cg_iterations;
  j["linear_solver"] = linear_solver_name(skin_integrator_config(scene).linear_solver);
  // Sleeping skin: node-steps integrated against what integrating every node would cost.
  j["node_steps"] = r.stats.node_steps;
  j["node_steps_full"] = r.stats.node_steps_full;
  j["sleeping"] = c.activity.enabled;
  if (scene.face) {
    j["face"] = {{"vertices", scene.face->model.node_count()},
                 {"triangles", scene.face->triangles.size()},
                 {"edge_springs", scene.face->edge_springs},
                 {"flap_springs", scene.face->flap_springs},
                 {"lip_seal_springs", scene.face->seal_springs}};
  }
  j["dt_min_s"] = r.stats.steps_accepted > 0 ? nlohmann::json(r.stats.dt_min_s) : nlohmann::json();
  j["dt_max_s"] = r.stats.steps_accepted > 0 ? nlohmann::json(r.stats.dt_max_s) : nlohmann::json();
  j["scene"] = scene.file;
  j["name"] = scene.name;
  j["duration_s"] = scene.duration_s;
  j["fps"] = scene.fps;
  j["dt_s"] = c.dt_s;
  j["rtol"] = c.rtol;
  j["atol_m"] = c.atol_m;
  j["omega_max_gershgorin_rad_s"] = gershgorin_omega_max(m);
  j["warnings"] = scene.warnings;
  if (!r.outcome.ok()) {
    j["reason"] = r.outcome.reason;
    j["diverged_at_s"] = r.outcome.t_s;
    j["diverged_node"] = r.outcome.node >= 0 ? nlohmann::json(r.outcome.node) : nlohmann::json();
  }
  if (r.jaw) {
    j["jaw"] = {{"bullet_steps", r.jaw->bullet_steps},
                {"bullet_dt_s", r.jaw->bullet_dt_s},
                {"max_opening_deg", r.jaw->max_opening_rad * 180.0 / M_PI},
                {"min_teeth_gap_m", r.jaw->min_teeth_gap_m},
                {"mass_kg", scene.jaw->mass_kg}};
  }
  if (r.food) {
    const FoodStats& f = *r.food;
    j["food"] = {{"initial_mass_kg", f.initial_mass_kg},
                 {"final_mass_kg", f.final_mass_kg},
                 {"swallowed_mass_kg", f.swallowed_mass_kg},
                 {"chews", f.chews},
                 {"breaking_strokes", f.breaking_strokes},
                 {"peak_bite_force_N", f.peak_bite_force_N},
                 {"peak_pull_N", f.peak_pull_N},
                 {"max_penetration_m", f.max_penetration_m},
                 {"median_particle_size_m", f.median_particle_size_m},
                 {"pieces", f.pieces},
                 {"inertia_scale", f.inertia_scale}};
  }
  if (r.start_rest) {
    j["start_at_rest"] = {{"settle_s", scene.jaw ? scene.jaw->settle_s : 0.0},
                          {"newton_iterations", r.start_rest->steps},
                          {"converged", r.start_rest->converged},
                          {"max_force_N", r.start_rest->max_force_N}};
  }
  if (scene.rest.enabled) {
    const bool newton = scene.rest.relax.solver == RestSolver::kNewton &&
                        scene.skin_backend == SkinBackend::kLattice;
    j["rest_mode"] = {{"solver", newton ? "newton" : "relax"},
                      {"steps", r.rest_steps},
                      {"frames_not_converged", r.rest_not_converged},
                      {"speed_tol_mps", scene.rest.relax.speed_tol_mps},
                      {"force_tol_N", scene.rest.relax.force_tol_N}};
  }
  return j;
}

}  // namespace jawsim
