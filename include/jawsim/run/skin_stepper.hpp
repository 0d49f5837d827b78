#pragma once
/// \file skin_stepper.hpp
/// What steps a skin, whichever backend does it: our Integrator (`skin: lattice`) or
/// the Bullet soft body (`skin: bullet`, bullet_skin.hpp). simulate() and compare talk
/// to this interface only.

#include "jawsim/lattice/integrator.hpp"
#include "jawsim/scene/scene.hpp"

#include <memory>

namespace jawsim {

class SkinStepper {
 public:
  virtual ~SkinStepper() = default;
  /// Divergence centre and radius from the initial state; statistics cleared.
  virtual void reset(const SkinState& initial) = 0;
  /// Steps state from state.t_s to exactly t_end_s.
  virtual AdvanceResult advance_to(SkinState& state, const BodyMotion& bodies, double t_end_s) = 0;
  /// Rest mode: relaxes with the bodies frozen at state.t_s.
  virtual RelaxResult relax(SkinState& state, const BodyMotion& bodies,
                            const RelaxConfig& config) = 0;
  /// The state is a rest that has lasted (Integrator::begin_at_rest); a backend without
  /// a use for it ignores it.
  virtual void begin_at_rest(const SkinState& state) { (void)state; }
  virtual const StepStats& stats() const = 0;
  /// The scheme that integrates: "euler", "midpoint", "rk4" or kBulletSchemeName.
  virtual const char* scheme() const = 0;
};

/// Throws InputError (exit 2) naming the scene key when the scene asks the Bullet skin
/// for something Bullet cannot express: adaptive step control (integrator.adaptive) or
/// per-node sleeping (integrator.sleeping). Does nothing for the lattice backend.
void check_bullet_can_express(const Scene& scene);

/// The scene's integrator settings for its lattice skin, with `integrator.linear_solver`
/// "auto" resolved (resolve_linear_solver: by the lattice's node count, CHOLMOD in rest
/// mode). summary.json reports the resolved solver.
IntegratorConfig skin_integrator_config(const Scene& scene);

/// The stepper for the scene's skin backend, over *scene.skin (which must outlive it).
/// Checks check_bullet_can_express first.
std::unique_ptr<SkinStepper> make_skin_stepper(const Scene& scene);

}  // namespace jawsim
