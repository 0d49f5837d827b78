#include "jawsim/run/simulation.hpp"

#include "jawsim/base/run_limits.hpp"
#include "jawsim/run/skin_stepper.hpp"

#include <algorithm>
#include <chrono>
#include <optional>
#include <stdexcept>

namespace jawsim {

std::unique_ptr<BodyMotion> make_body_motion(const Scene& scene, double frame_period_s) {
  std::unique_ptr<BodyMotion> m;
  if (scene.jaw) {
    m = std::make_unique<JawRig>(*scene.jaw,
                                 frame_period_s > 0.0 ? frame_period_s : 1.0 / scene.fps);
  } else if (scene.kinematic_motion) {
    m = std::make_unique<SinusoidalMotion>(*scene.kinematic_motion);
  } else {
    m = std::make_unique<StaticBodies>();
  }
  // The face's translating frames follow its chin point (FaceSkinParams::chin_point_m).
  if (scene.face) {
    m->set_translate_point_S(scene.face->translate_point_S);
    m->set_neck_scale_S(scene.face->neck_scale_S);
  }
  return m;
}

namespace {

// Frame k sits at exactly k / fps (not an accumulated sum), so frame times are
// reproducible and match the contract's "exact times k/fps".
double frame_time(const Scene& scene, int k) {
  return static_cast<double>(k) / scene.fps;
}

// The rig's frame at t_k (its Bullet step lands on t_k: the step divides 1/fps),
// folded into the run's statistics and handed to the sink.
void record_jaw_frame(int k, double t_k, const JawRig& rig, JawStats& stats, FrameSink* sink) {
  JawFrame f = rig.frame();
  f.t_s = t_k;
  if (k == 0) {
    stats.max_opening_rad = f.q.rot_x_rad;
    stats.min_teeth_gap_m = f.teeth_gap_m;
  }
  stats.max_opening_rad = std::max(stats.max_opening_rad, f.q.rot_x_rad);
  stats.min_teeth_gap_m = std::min(stats.min_teeth_gap_m, f.teeth_gap_m);
  if (sink) sink->on_jaw(k, f);
}

// The skin's static equilibrium with the bodies at their t = 0 pose (the rig has
// settled before its clock started), by rest mode's static Newton solve to
// kStartForceTolN: the run then starts at rest, so its first frames carry no start-up
// transient. It is the lattice model's equilibrium whichever backend steps it
// afterwards, so the Bullet skin, which can only relax in pseudo-time (not to 1e-4 N on
// a face within its step cap), gets it from our solve on the same model.
RelaxResult start_from_rest(const Scene& scene, SkinStepper& skin, BodyMotion& bodies,
                            SkinState& state) {
  bodies.prepare(0.0);
  state.t_s = 0.0;
  RelaxConfig config;
  config.force_tol_N = kStartForceTolN;
  if (scene.skin_backend == SkinBackend::kLattice) return skin.relax(state, bodies, config);
  IntegratorConfig statics_config = scene.integrator;
  statics_config.method = Method::kBackwardEuler;
  statics_config.adaptive = false;
  statics_config.activity.enabled = false;
  statics_config.linear_solver = LinearSolverKind::kCholmod;
  Integrator statics(*scene.skin, statics_config);
  statics.reset(state);
  return statics.relax(state, bodies, config);
}

AdvanceResult start_rest_failure(const RelaxResult& r) {
  if (!r.advance.ok()) return r.advance;
  return diverged(0.0, -1,
                  "start_at_rest: the skin's static solve at t = 0 did not converge (largest net "
                  "force %.3g N after %lld iterations)",
                  r.max_force_N, r.steps);
}

}  // namespace

SimulationResult simulate(const Scene& scene, FrameSink* sink) {
  check_bullet_can_express(scene);  // before the rig is built: invalid input fails fast
  const auto wall_start = std::chrono::steady_clock::now();
  const std::unique_ptr<BodyMotion> bodies = make_body_motion(scene);
  JawRig* const rig = dynamic_cast<JawRig*>(bodies.get());
  // A rig-only scene has no skin to integrate: its frames are the rig's.
  // Our integrator or the Bullet soft body, as the scene's skin backend says.
  std::unique_ptr<SkinStepper> integrator;
  if (scene.has_skin()) integrator = make_skin_stepper(scene);
  SkinState state = scene.initial;
  if (integrator) integrator->reset(state);

  // The food is a soft body in the rig's own Bullet world (two-way contact).
  std::unique_ptr<FoodBody> food;
  if (rig && scene.food) {
    food = std::make_unique<FoodBody>(*scene.food, *scene.jaw);
    food->attach(*rig);
  }
  SimulationResult result;
  if (rig) result.jaw.emplace();
  if (integrator && scene.start_at_rest) {
    result.start_rest = start_from_rest(scene, *integrator, *bodies, state);
    if (result.start_rest->converged) {
      integrator->begin_at_rest(state);
    } else {
      result.outcome = start_rest_failure(*result.start_rest);
    }
  }
  const int frames = scene.frame_count();
  AllBodyKinematics kinematics;
  // Once per frame as well as inside the step loops: a rig-only scene has no steps.
  RunClock clock(scene.integrator.max_wall_s);
  for (int k = 0; k < frames && result.outcome.ok(); ++k) {
    const double t_k = frame_time(scene, k);
    if (const StopReason stop = clock.poll_now(); stop != StopReason::kNone) {
      result.outcome = stop_result(stop, clock, state.t_s);
      break;
    }
    bodies->prepare(t_k);
    if (rig && !rig->healthy()) {
      result.outcome = AdvanceResult{
          RunStatus::kDiverged, "jaw rig: the mandible's state is not finite", rig->time_s(), -1};
      break;
    }
    if (food && food->divergence()) {
      const FoodDivergence& d = *food->divergence();
      result.outcome = AdvanceResult{RunStatus::kDiverged, d.reason, d.t_s, -1};
      result.sim_time_s = d.t_s;
      break;
    }
    if (!integrator) {
      state.t_s = t_k;
    } else if (scene.rest.enabled) {
      state.t_s = t_k;
      const RelaxResult rest = integrator->relax(state, *bodies, scene.rest.relax);
      result.rest_steps += rest.steps;
      result.rest_not_converged += rest.converged ? 0 : 1;
      if (sink) sink->on_rest(k, rest);
      result.outcome = rest.advance;
    } else if (k > 0) {
      result.outcome = integrator->advance_to(state, *bodies, t_k);
    }
    result.sim_time_s = state.t_s;
    if (!result.outcome.ok()) break;
    if (sink) {
      bodies->kinematics(t_k, kinematics);
      sink->on_bodies(k, kinematics);
      sink->on_frame(k, state);
    }
    if (rig) record_jaw_frame(k, t_k, *rig, *result.jaw, sink);
    if (food && sink) sink->on_food(k, food->frame(t_k), *food);
    ++result.frames;
  }
  // The run ends at duration_s even when that is not a frame time.
  if (result.outcome.ok() && !scene.rest.enabled && state.t_s < scene.duration_s) {
    bodies->prepare(scene.duration_s);
    if (integrator) {
      result.outcome = integrator->advance_to(state, *bodies, scene.duration_s);
    } else {
      state.t_s = scene.duration_s;
    }
    result.sim_time_s = state.t_s;
  }
  // A signal abandons the run: the caller's staged output is never committed.
  if (result.outcome.status == RunStatus::kInterrupted) throw Interrupted(stop_signal());
  if (integrator) {
    result.stats = integrator->stats();
    result.scheme = integrator->scheme();
  }
  if (rig) {
    result.jaw->bullet_steps = rig->steps();
    result.jaw->bullet_dt_s = rig->step_s();
    rig->set_member(nullptr);
  }
  if (food) result.food = food->stats();
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace jawsim
