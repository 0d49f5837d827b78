#include "jawsim/simulation.hpp"

#include <chrono>
#include <stdexcept>

namespace jawsim {

std::unique_ptr<BodyMotion> make_body_motion(const Scene& scene) {
  if (scene.kinematic_motion) return std::make_unique<SinusoidalMotion>(*scene.kinematic_motion);
  return std::make_unique<StaticBodies>();
}

namespace {

// Frame k sits at exactly k / fps (not an accumulated sum), so frame times are
// reproducible and match the contract's "exact times k/fps".
double frame_time(const Scene& scene, int k) {
  return static_cast<double>(k) / scene.fps;
}

}  // namespace

SimulationResult simulate(const Scene& scene, FrameSink* sink) {
  if (scene.skin_backend == SkinBackend::kBullet) {
    throw std::runtime_error(
        "skin backend 'bullet' (the Bullet soft-body cross-check) is not built yet");
  }
  const auto wall_start = std::chrono::steady_clock::now();
  const SkinModel& model = *scene.skin;
  const std::unique_ptr<BodyMotion> bodies = make_body_motion(scene);
  Integrator integrator(model, scene.integrator);
  SkinState state = scene.initial;
  integrator.reset(state);

  SimulationResult result;
  const int frames = scene.frame_count();
  for (int k = 0; k < frames; ++k) {
    const double t_k = frame_time(scene, k);
    bodies->prepare(t_k);
    if (scene.rest.enabled) {
      state.t_s = t_k;
      const RelaxResult rest = integrator.relax(state, *bodies, scene.rest.relax);
      result.rest_steps += rest.steps;
      result.rest_not_converged += rest.converged ? 0 : 1;
      if (sink) sink->on_rest(k, rest);
      result.outcome = rest.advance;
    } else if (k > 0) {
      result.outcome = integrator.advance_to(state, *bodies, t_k);
    }
    result.sim_time_s = state.t_s;
    if (!result.outcome.ok()) break;
    if (sink) sink->on_frame(k, state);
    ++result.frames;
  }
  // The run ends at duration_s even when that is not a frame time.
  if (result.outcome.ok() && !scene.rest.enabled && state.t_s < scene.duration_s) {
    bodies->prepare(scene.duration_s);
    result.outcome = integrator.advance_to(state, *bodies, scene.duration_s);
    result.sim_time_s = state.t_s;
  }
  result.stats = integrator.stats();
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace jawsim
