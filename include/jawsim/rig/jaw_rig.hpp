#pragma once
/// \file jaw_rig.hpp
/// The jaw rig simulated in Bullet: a static skull with the upper teeth, a dynamic
/// mandible with the lower teeth, one 6-DoF joint driven by servos. Bullet itself
/// stays behind this interface (src/rig/).
///
/// Time. Bullet steps at its own fixed step h (JawBulletSpec::dt_s, adjusted to divide
/// the frame period). prepare(t) steps until Bullet's time >= t and records the
/// mandible's pose and velocity after every step in a ring buffer; kinematics(t)
/// interpolates between the two recorded steps that bracket t:
///  - centre of mass: cubic Hermite on position with the recorded linear velocities;
///  - orientation: cubic Hermite on the rotation vector theta(s) of R_0^T R(t), with
///    end slopes from the recorded angular velocities (through the inverse right
///    Jacobian of SO(3)), R(t) = R_0 Exp(theta), w(t) = R(t) J_r(theta) theta_dot.
/// Both are C1 across steps and the velocities returned are the exact time
/// derivatives of the poses returned. No allocation in kinematics().
///
/// Units. Everything here is SI; inside, Bullet's world is built in millimetres
/// (lengths x 1000, inertia x 1e6, forces x 1000, torques x 1e6), because Bullet's GJK
/// and EPA tolerances assume objects about a metre across: in metres they misjudged
/// tooth distances by tens of micrometres and missed overlaps of a few tenths of a mm.

#include "jawsim/lattice/body.hpp"
#include "jawsim/rig/jaw_rig_spec.hpp"
#include "jawsim/rig/mandible_load.hpp"
#include "jawsim/rig/mass_properties.hpp"
#include "jawsim/rig/rig_world_member.hpp"

#include <memory>

namespace jawsim {

/// The rig at one output frame (jaw.csv).
struct JawFrame {
  double t_s = 0.0;
  JointCoordinates q;        ///< Bullet's joint coordinates, read after calculateTransforms()
  double teeth_gap_m = 0.0;  ///< smallest signed distance between the arches, < 0 = overlap
};

/// Run statistics (summary.json).
struct JawStats {
  long long bullet_steps = 0;
  double bullet_dt_s = 0.0;
  double max_opening_rad = 0.0;  ///< over recorded frames
  double min_teeth_gap_m = 0.0;  ///< over recorded frames
};

class JawRig final : public BodyMotion {
 public:
  /// Builds the Bullet world. frame_period_s > 0 sets the step (see JawBulletSpec)
  /// and the ring buffer, which keeps about two frame periods of steps.
  JawRig(const JawRigSpec& spec, double frame_period_s);
  ~JawRig() override;
  JawRig(const JawRig&) = delete;
  JawRig& operator=(const JawRig&) = delete;

  /// Steps Bullet until its time >= t_s (never backwards).
  void prepare(double t_s) override;
  /// The joint origin (condyle midpoint) in the skull frame: the blend frames turn
  /// about the hinge.
  Vec3 blend_pivot_S() const override;

  double time_s() const;  ///< Bullet's time after the last step, s
  double step_s() const;  ///< Bullet's step h, s
  long long steps() const;
  /// Oldest time kinematics() accepts, s.
  double oldest_time_s() const;

  /// Joint coordinates at time_s(), from Bullet's constraint after calculateTransforms().
  JointCoordinates joint_coordinates() const;
  /// Smallest signed distance between any upper and any lower tooth at time_s(), m:
  /// GJK distance (EPA depth when overlapping) between the collision hulls with their
  /// margins, i.e. the surfaces the contacts use. +infinity for an arch without teeth.
  double teeth_gap_m() const;
  /// The servo targets at time t_s (the motion, before Bullet's limits clamp it).
  JointCoordinates target(double t_s) const;
  /// Mandible pose X_SM at time_s(), straight from Bullet (no interpolation).
  Iso3 mandible_pose() const;
  /// Joint coordinates, gap and time at time_s().
  JawFrame frame() const;
  /// False once the mandible's state stops being finite.
  bool healthy() const;

  /// An external torque (N m, world frame) and force (N, world frame, at the joint
  /// origin fixed in the mandible) applied at every following step: disturbances for
  /// tests and studies. Zero by default.
  void set_disturbance(const Vec3& torque_W, const Vec3& force_W);
  /// A load asked for its wrench before every following step (the food in the mouth);
  /// null removes it. Not owned: it must outlive the rig's steps.
  void set_load(MandibleLoad* load);
  /// The rig's Bullet objects for a body that joins its world (JawBulletSpec::
  /// deformable_world must be set; throws std::logic_error otherwise).
  RigBulletHandles bullet_handles();
  /// A member called around every following Bullet step; null removes it. Not owned.
  void set_member(RigWorldMember* member);

  /// Mass properties of the mandible with its lower teeth, in M.
  const MassProperties& mandible_mass() const;
  const JawRigSpec& spec() const;

 protected:
  /// World, skull (both identity, at rest) and mandible at t_s, interpolated. Valid for
  /// t_s in [oldest recorded step, time_s()]; throws std::out_of_range outside.
  /// By the BodyMotion convention the mandible's reported frame B is M at its initial
  /// pose: X_WB(t) = X_SM(t) X_SM(0)^-1, the identity at t = 0 (and B = M whenever the
  /// motion starts at rest, as the bundled scenes do). Mesh vertices p_M are drawn at
  /// X_WB(t) X_SM(0) p_M, X_SM(0) = spec().initial_mandible_pose().
  void rigid_kinematics(double t_s, AllBodyKinematics& out) const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace jawsim
