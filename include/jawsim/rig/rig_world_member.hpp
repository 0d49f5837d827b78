#pragma once
/// \file rig_world_member.hpp
/// A body that lives inside the jaw rig's Bullet world next to the skull and the
/// mandible (the food stage's soft body): the rig hands it the world once, and calls it
/// around every Bullet step. Only stages allowed to include Bullet (food) can use the
/// handles; the types are forward-declared so this header stays Bullet-free.

class btDeformableBodySolver;
class btDeformableMultiBodyDynamicsWorld;
class btRigidBody;

namespace jawsim {

/// The rig's Bullet objects, valid for the rig's lifetime.
struct RigBulletHandles {
  btDeformableMultiBodyDynamicsWorld* world = nullptr;
  btDeformableBodySolver* solver = nullptr;  ///< the world's deformable solver
  btRigidBody* skull = nullptr;              ///< static, upper teeth (compound of convex hulls)
  btRigidBody* mandible = nullptr;           ///< dynamic, lower teeth (compound of convex hulls)
  double length_per_m = 1000.0;              ///< Bullet's length unit: 1 m = length_per_m units
  double tooth_margin = 0.3;                 ///< collision margin of every tooth hull, Bullet units
};

class RigWorldMember {
 public:
  virtual ~RigWorldMember() = default;
  /// Called before the Bullet step [t_s, t_s + h_s].
  virtual void before_bullet_step(double t_s, double h_s) = 0;
  /// Called after that step; t_s is the step's end.
  virtual void after_bullet_step(double t_s, double h_s) = 0;
};

}  // namespace jawsim
