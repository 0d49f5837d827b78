#pragma once
/// \file simulation.hpp
/// Runs a scene frame by frame and hands each frame to a sink: the runner writes
/// files from it, tests and the study keep positions in memory.

#include "jawsim/food/food_body.hpp"
#include "jawsim/lattice/integrator.hpp"
#include "jawsim/rig/jaw_rig.hpp"
#include "jawsim/scene/scene.hpp"

#include <memory>
#include <optional>
#include <string>

namespace jawsim {

/// Receives the state at each output frame t_k = k / fps (and rest-mode reports).
/// A rig-only scene hands an empty skin state (no nodes) to on_frame.
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void on_frame(int frame, const SkinState& state) = 0;
  /// Every body's pose and velocity at frame t_k (called before on_frame; the BodyMotion
  /// convention: X_WB = identity at t = 0). The renderer draws the bones with it.
  virtual void on_bodies(int frame, const AllBodyKinematics& bodies) {
    (void)frame;
    (void)bodies;
  }
  /// Scenes with a jaw: the rig at frame t_k (called after on_frame).
  virtual void on_jaw(int frame, const JawFrame& jaw) {
    (void)frame;
    (void)jaw;
  }
  /// Scenes with food: the food at frame t_k (called after on_jaw). `body` gives the
  /// drawn mesh (FoodBody::base_mesh(), placed by FoodFrame::X_WF).
  virtual void on_food(int frame, const FoodFrame& food, const FoodBody& body) {
    (void)frame;
    (void)food;
    (void)body;
  }
  virtual void on_rest(int frame, const RelaxResult& result) {
    (void)frame;
    (void)result;
  }
};

struct SimulationResult {
  AdvanceResult outcome;     ///< ok, or when/where/why it diverged
  int frames = 0;            ///< frames handed to the sink
  double sim_time_s = 0.0;   ///< simulated time reached
  double wall_time_s = 0.0;  ///< wall-clock time of the integration
  StepStats stats;
  /// The scheme that stepped the skin: the method name, or kBulletSchemeName for the
  /// Bullet skin (whose own scheme replaces the scene's method); empty without a skin.
  std::string scheme;
  long long rest_steps = 0;       ///< rest mode: steps over all frames
  int rest_not_converged = 0;     ///< rest mode: frames that hit max_steps_per_frame
  /// start_at_rest: the t = 0 equilibrium's static solve (steps = Newton iterations).
  std::optional<RelaxResult> start_rest;
  std::optional<JawStats> jaw;    ///< scenes with a jaw
  std::optional<FoodStats> food;  ///< scenes with food
};

/// The body motion a scene asks for: its jaw rig (a JawRig stepping at the scene's
/// frame rate), its kinematic motion, or static bodies when it names none.
/// frame_period_s > 0: a jaw rig with that frame period instead of 1 / fps (the
/// stability sweep's long steps). The face's chin point is set on the motion.
std::unique_ptr<BodyMotion> make_body_motion(const Scene& scene, double frame_period_s = 0.0);

/// Integrates the scene's skin from t = 0 to duration_s, calling sink at every frame
/// (frame 0 included). A diverged run stops at the failing step.
SimulationResult simulate(const Scene& scene, FrameSink* sink);

}  // namespace jawsim
