// The two skin backends behind SkinStepper: thin adapters over Integrator and BulletSkin.

#include "jawsim/run/skin_stepper.hpp"

#include "jawsim/base/errors.hpp"
#include "jawsim/bullet/bullet_skin.hpp"

namespace jawsim {

namespace {

class IntegratorStepper final : public SkinStepper {
 public:
  IntegratorStepper(const SkinModel& model, const IntegratorConfig& config)
      : integrator_(model, config) {}
  void reset(const SkinState& initial) override { integrator_.reset(initial); }
  AdvanceResult advance_to(SkinState& state, const BodyMotion& bodies, double t_end_s) override {
    return integrator_.advance_to(state, bodies, t_end_s);
  }
  RelaxResult relax(SkinState& state, const BodyMotion& bodies,
                    const RelaxConfig& config) override {
    return integrator_.relax(state, bodies, config);
  }
  void begin_at_rest(const SkinState& state) override { integrator_.begin_at_rest(state); }
  const StepStats& stats() const override { return integrator_.stats(); }
  const char* scheme() const override { return method_name(integrator_.config().method); }

 private:
  Integrator integrator_;
};

class BulletStepper final : public SkinStepper {
 public:
  BulletStepper(const SkinModel& model, const BulletSkinConfig& config) : skin_(model, config) {}
  void reset(const SkinState& initial) override { skin_.reset(initial); }
  AdvanceResult advance_to(SkinState& state, const BodyMotion& bodies, double t_end_s) override {
    return skin_.advance_to(state, bodies, t_end_s);
  }
  RelaxResult relax(SkinState& state, const BodyMotion& bodies,
                    const RelaxConfig& config) override {
    return skin_.relax(state, bodies, config);
  }
  const StepStats& stats() const override { return skin_.stats(); }
  const char* scheme() const override { return kBulletSchemeName; }

 private:
  BulletSkin skin_;
};

}  // namespace

// Bullet's deformable solver steps at the one h it is given and integrates every node.
// A scene that asks for error-controlled steps or for sleeping nodes would get
// something else from it, so it is refused (exit 2) rather than run differently.
void check_bullet_can_express(const Scene& scene) {
  if (scene.skin_backend != SkinBackend::kBullet || !scene.has_skin()) return;
  const IntegratorConfig& c = scene.integrator;
  if (c.adaptive) {
    throw InputError(scene.file, "integrator.adaptive",
                     "the Bullet skin (skin 'bullet') steps at the fixed dt_s; Bullet's "
                     "deformable solver has no step-size control: set \"adaptive\": false or "
                     "run with --fixed");
  }
  if (c.activity.enabled) {
    throw InputError(scene.file, "integrator.sleeping",
                     "the Bullet skin (skin 'bullet') integrates every node; Bullet's "
                     "deformable solver cannot let single nodes sleep: remove \"sleeping\", "
                     "set its \"enabled\" to false or run with --no-sleep");
  }
}

IntegratorConfig skin_integrator_config(const Scene& scene) {
  IntegratorConfig c = scene.integrator;
  c.linear_solver =
      resolve_linear_solver(c.linear_solver, scene.skin->node_count(), scene.rest.enabled);
  return c;
}

std::unique_ptr<SkinStepper> make_skin_stepper(const Scene& scene) {
  check_bullet_can_express(scene);
  if (scene.skin_backend == SkinBackend::kBullet) {
    return std::make_unique<BulletStepper>(*scene.skin, bullet_skin_config(scene.integrator));
  }
  return std::make_unique<IntegratorStepper>(*scene.skin, skin_integrator_config(scene));
}

}  // namespace jawsim
