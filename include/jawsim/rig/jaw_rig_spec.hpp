#pragma once
/// \file jaw_rig_spec.hpp
/// The immutable description of the jaw rig (MuJoCo's mjModel role for the bones):
/// geometry, mass, joint, servos, motion and Bullet settings. The scene loader fills
/// it from the scene's "jaw" object; JawRig simulates it.

#include "jawsim/mesh/triangle_mesh.hpp"
#include "jawsim/rig/jaw_joint.hpp"
#include "jawsim/rig/jaw_motion.hpp"

#include <memory>
#include <string>
#include <vector>

namespace jawsim {

/// The rig's meshes, in the head frame S (metres). Teeth: one convex object per tooth.
struct JawGeometry {
  std::vector<TriangleMesh> skull;        ///< not simulated (bone does not collide); for views
  std::vector<TriangleMesh> mandible;     ///< bone: mass and inertia only
  std::vector<TriangleMesh> upper_teeth;  ///< collide, fixed to the skull
  std::vector<TriangleMesh> lower_teeth;  ///< collide, move with the mandible; mass too
  std::string skull_file, mandible_file, upper_teeth_file, lower_teeth_file;  ///< as resolved
};

/// The servo motors of the joint (Bullet servo mode: the motor drives the axis toward
/// its target at up to the approach speed, with at most the given force or torque).
struct JawServoSpec {
  double max_torque_Nm = 3.0;  ///< per rotational axis, N m, > 0
  double max_force_N = 50.0;   ///< per translational axis, N, > 0
  /// Approach speeds (Bullet's target velocity in servo mode): must exceed the
  /// motion's peak target rate or the servo lags behind its target.
  double rotation_speed_rad_s = 6.0;    ///< about 340 deg/s
  double translation_speed_m_s = 0.15;  ///< 150 mm/s
  /// Servo gain as Bullet's motor ERP (setParam(BT_CONSTRAINT_ERP) per axis): within
  /// one step's travel of its target a servo commands erp * error / h, so an error
  /// decays by (1 - erp) per step. 0.9: nearly deadbeat, a lag of about
  /// rate * h / erp behind a moving target.
  double erp = 0.9;
};

/// How Bullet steps the rig.
struct JawBulletSpec {
  /// Largest Bullet step, s. The rig uses the largest step <= dt_s that divides the
  /// output frame period, so every frame falls on a Bullet step.
  double dt_s = 1e-3;
  int solver_iterations = 50;
  /// Early end of the solver's iterations (Bullet's btContactSolverInfo::
  /// m_leastSquaresResidualThreshold): the sequential-impulse solver stops before
  /// solver_iterations once, in one iteration, no constraint row's velocity changed by
  /// more than sqrt(solver_residual). In the rig's Bullet units: (mm/s)^2 on linear rows
  /// (tooth contacts, their friction, the joint's translations), (rad/s)^2 on angular
  /// rows (the joint's rotations). >= 0; 0 (default) runs every iteration, as before.
  double solver_residual = 0.0;
  /// Collision margin of every tooth hull, m. Hulls are shrunk by it first
  /// (btConvexHullComputer), so hull + margin is the tooth's surface with edges
  /// rounded by the margin radius and contact happens at the tooth surface.
  double margin_m = 3e-4;
  /// Coulomb friction coefficient between teeth (enamel on enamel, wet). Bullet
  /// multiplies the two bodies' coefficients, so each body gets its square root.
  double friction = 0.1;
  /// Build the world as Bullet's deformable world (btDeformableMultiBodyDynamicsWorld)
  /// so that deformable bodies (the food) can join it, instead of the plain rigid
  /// btDiscreteDynamicsWorld. Set by the scene when it has food; not a scene key.
  bool deformable_world = false;
};

struct JawRigSpec {
  std::shared_ptr<const JawGeometry> geometry;
  double mass_kg = 0.2;           ///< mandible with lower teeth, ArtiSynth dynjaw
  Vec3 gravity_W = Vec3::Zero();  ///< m/s^2, the scene's gravity
  JawJointSpec joint;
  JawServoSpec servo;
  JawMotionSpec motion;
  JawBulletSpec bullet;
  /// The lower incisal point in M (for gapes given in mm and lateral shifts at the
  /// incisors): by default the most anterior (largest z) vertex of the lower teeth.
  Vec3 incisal_point_M = Vec3::Zero();
  /// Settling before t = 0, s, >= 0 (the scene's `start_at_rest`): the rig steps this
  /// long with the servos held on their t = 0 targets, then its velocities are zeroed
  /// and its clock starts. Why: the meshes' pose is not the pose the t = 0 targets hold
  /// (the bundled teeth stand 0.25 mm apart there and the servos close them into
  /// contact within about 20 ms), and a run that starts with that snap starts with a
  /// transient no chewing has. 0: the rig starts at initial_mandible_pose().
  double settle_s = 0.0;

  /// Joint coordinates at t = 0: the motion's first targets, not closed past rest
  /// (opening >= 0: at rest the assets' teeth are in occlusion, and a mandible placed
  /// past it would start interpenetrating), then moved inside the limits.
  JointCoordinates initial_coordinates() const;
  /// X_SM at t = 0.
  Iso3 initial_mandible_pose() const;
};

}  // namespace jawsim
