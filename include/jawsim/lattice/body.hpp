#pragma once
/// \file body.hpp
/// The rigid bodies that skin anchors can be fixed in, and the interface through
/// which the skin asks where they are at any time inside a step.

#include <Eigen/Geometry>

#include <array>
#include <optional>
#include <string_view>

namespace jawsim {

using Vec3 = Eigen::Vector3d;
using Iso3 = Eigen::Isometry3d;

/// The bodies an anchor may name. `kWorld` never moves; `kSkull` is static in the
/// head frame but named separately so a future moving head needs no scene change;
/// `kMandible` moves with the jaw. Values from 3 on are the blend frames between skull
/// and mandible (blend_frames.hpp), which only the face skin's inner layer uses: first
/// the kBlendSteps - 1 that turn about the hinge, then the kBlendSteps that only
/// translate with a point of the jaw (the chin), for the skin under the mandible, then
/// the kBlendSteps neck frames that translate with a scaled copy of that displacement
/// (its descent without its backward swing), for the neck's front.
enum class BodyId : int { kWorld = 0, kSkull = 1, kMandible = 2 };
/// Intervals between the skull (blend weight 0) and the mandible (1): kBlendSteps - 1
/// blend frames lie between them (blend_frames.hpp).
inline constexpr int kBlendSteps = 8;
/// The lowest blend level: one frame at w = -1 / kBlendSteps turns the other way, for
/// the upper lip's lift as the mouth opens wide (FaceSkinParams::lip_weights).
inline constexpr int kLowestBlendLevel = -1;
inline constexpr int kBodyCount = 3 + (kBlendSteps - 1) + 2 * kBlendSteps - kLowestBlendLevel;

/// Scene-file name of a body ("world", "skull", "mandible"; "blend_K_of_8" for blend
/// frame K, which scene files cannot name).
const char* body_name(BodyId body);
/// Inverse of body_name for the scene-file bodies (world, skull, mandible); empty
/// otherwise.
std::optional<BodyId> body_from_name(std::string_view name);

/// Pose and velocity of one body B in the world frame W at one instant.
struct BodyKinematics {
  Iso3 X_WB = Iso3::Identity();  ///< world-from-body transform
  Vec3 w_WB = Vec3::Zero();      ///< angular velocity of B in W, rad/s
  Vec3 v_WBo = Vec3::Zero();     ///< velocity of B's origin in W, m/s

  /// Position in W of a point fixed in B, given in B (p_BQ -> p_WQ).
  Vec3 point_position(const Vec3& p_BQ) const { return X_WB * p_BQ; }
  /// Velocity in W of a point fixed in B: v_WBo + w_WB x (R_WB p_BQ).
  Vec3 point_velocity(const Vec3& p_BQ) const { return v_WBo + w_WB.cross(X_WB.linear() * p_BQ); }
  /// Both at once, R_WB p_BQ formed once: bit for bit point_position and point_velocity
  /// (Forces.PairedAnchorKernelMatchesTheScalarLawBitwise).
  void point_motion(const Vec3& p_BQ, Vec3& p_WQ, Vec3& v_WQ) const {
    const Vec3 r_W = X_WB.linear() * p_BQ;  // Bo to Q, in W
    p_WQ = r_W + X_WB.translation();
    v_WQ = v_WBo + w_WB.cross(r_W);
  }
};

using AllBodyKinematics = std::array<BodyKinematics, kBodyCount>;

/// Where the bodies are. The skin integrators query it at arbitrary stage times
/// inside [t_prepared_from, t_prepared_to]; a simulated rig (Bullet) steps ahead in
/// prepare() and interpolates, a prescribed motion answers analytically.
///
/// Convention: every body frame B coincides with the world frame at t = 0
/// (X_WB(0) = identity), so a point given in world coordinates at t = 0 (an anchor's
/// `point`) is also its body-frame coordinate. A rig whose solver uses another body
/// frame (Bullet's centre of mass) reports X_WB(t) = X_WS(t) X_WS(0)^-1.
///
/// An implementation gives world, skull and mandible (rigid_kinematics); kinematics()
/// derives the blend frames from those two about blend_pivot_S(), so every motion
/// provides them the same way.
class BodyMotion {
 public:
  virtual ~BodyMotion() = default;
  /// Make kinematics() valid for every t up to t_s (a rig steps its world here).
  virtual void prepare(double t_s) { (void)t_s; }
  /// Kinematics of every body at time t_s, blend frames included. No allocation.
  void kinematics(double t_s, AllBodyKinematics& out) const;
  /// Pivot of the blend frames in the skull frame, m: the jaw's hinge (the condyle
  /// midpoint, the head-frame origin by the asset convention).
  virtual Vec3 blend_pivot_S() const { return Vec3::Zero(); }
  /// The jaw point whose displacement the translating blend frames take a fraction of
  /// (translate_body, blend_frames.hpp), in the skull frame, m: the face skin's
  /// `chin_point_m`. Set once by whoever builds the motion; the origin by default.
  void set_translate_point_S(const Vec3& p_SC) { translate_point_S_ = p_SC; }
  const Vec3& translate_point_S() const { return translate_point_S_; }
  /// The factor on each skull-frame component of the chin's displacement that the neck
  /// frames take (neck_body, FaceSkinParams::neck_scale); all of it by default.
  void set_neck_scale_S(const Vec3& scale_S) { neck_scale_S_ = scale_S; }
  const Vec3& neck_scale_S() const { return neck_scale_S_; }

 protected:
  /// World, skull and mandible at t_s (the blend frames' entries are overwritten).
  virtual void rigid_kinematics(double t_s, AllBodyKinematics& out) const = 0;

 private:
  Vec3 translate_point_S_ = Vec3::Zero();
  Vec3 neck_scale_S_ = Vec3::Ones();
};

/// Every body at rest at the identity pose.
class StaticBodies final : public BodyMotion {
 protected:
  void rigid_kinematics(double t_s, AllBodyKinematics& out) const override;
};

/// A prescribed (kinematic) sinusoidal motion of one body, the others static: with
/// s(t) = sin(2 pi f t + phase) - sin(phase), a rotation by amplitude_rad * s(t) about
/// the axis through pivot_W plus a translation translation_W * s(t). s(0) = 0 keeps the
/// body at the identity at t = 0 (the BodyMotion convention). Used by tests and
/// lattice scenes; its velocities are exact derivatives.
struct SinusoidalMotionSpec {
  BodyId body = BodyId::kMandible;
  Vec3 pivot_W = Vec3::Zero();        ///< point on the rotation axis, m
  Vec3 axis_W = Vec3::UnitX();        ///< rotation axis (unit), world frame
  double amplitude_rad = 0.0;         ///< rotation amplitude, rad
  Vec3 translation_W = Vec3::Zero();  ///< translation amplitude, m
  double frequency_hz = 1.0;          ///< > 0
  double phase_rad = 0.0;
};

class SinusoidalMotion final : public BodyMotion {
 public:
  explicit SinusoidalMotion(const SinusoidalMotionSpec& spec);
  const SinusoidalMotionSpec& spec() const { return spec_; }
  /// The rotation's pivot.
  Vec3 blend_pivot_S() const override { return spec_.pivot_W; }

 protected:
  void rigid_kinematics(double t_s, AllBodyKinematics& out) const override;

 private:
  SinusoidalMotionSpec spec_;
};

/// Every body held at the pose another motion gives at t_frozen_s, at rest.
/// Rest mode relaxes the skin against this while pseudo-time runs.
class FrozenMotion final : public BodyMotion {
 public:
  FrozenMotion(const BodyMotion& source, double t_frozen_s);
  Vec3 blend_pivot_S() const override { return pivot_S_; }

 protected:
  void rigid_kinematics(double t_s, AllBodyKinematics& out) const override;

 private:
  AllBodyKinematics frozen_{};
  Vec3 pivot_S_ = Vec3::Zero();
};

}  // namespace jawsim
