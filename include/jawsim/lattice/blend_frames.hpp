#pragma once
/// \file blend_frames.hpp
/// Rigid frames part of the way from the skull to the mandible, for the face skin's
/// inner layer near the parting line.
///
/// An inner point shared by the two bodies with mandible weight w used to be tied to
/// both with stiffnesses (1 - w) k and w k, so it sat at the linear blend
/// (1 - w) p + w X_SM p: on the chord between where the skull and the mandible carry
/// it. With the jaw open by theta that chord passes r (1 - cos(theta / 2)) inside the
/// arc at distance r from the hinge (3.8 mm at r = 7 cm and 38 deg), inside the
/// rotated jaw, and the cheek skin showed the molars through it.
///
/// Instead the point is carried by a rigid frame that has moved the fraction w of the
/// way: with X_SM = [R | .] the mandible relative to the skull, P the hinge pivot
/// (the condyle midpoint) and d = X_SM p_P - p_P the pivot's displacement,
///   X_SB(w): p -> exp(w log R) (p - p_P) + p_P + w d,
/// a rotation by the fraction w of the angle about the same axis through the pivot,
/// plus the fraction w of the pivot's glide. For a pure hinge motion the point moves
/// along the arc, at a constant distance from the hinge. X_SB(0) = I (skull),
/// X_SB(1) = X_SM (mandible), and every X_SB(w) is rigid.
///
/// The frames exist at kBlendSteps + 1 weights w_k = k / kBlendSteps: k = 0 is the
/// skull, k = kBlendSteps the mandible, and the kBlendSteps - 1 between them are extra
/// bodies (BodyId values 3, 4, ...). A weight between w_k and w_k+1 is split linearly
/// between those two frames: the chord left over spans an angle theta / kBlendSteps,
/// so its sagitta is r theta^2 / (8 kBlendSteps^2), 85 um at r = 10 cm and 38 deg with
/// 8 steps. Anchors therefore stay plain springs to points fixed in one body.
///
/// The lift frame, at w = kLowestBlendLevel / kBlendSteps = -1/8: the same X_SB(w) with
/// w < 0, an eighth of the jaw's turn and glide the other way. A point of the upper lip
/// on it rises (and comes a little forward) as the mouth opens, which stands for the
/// lip's levator muscles: on weights in [0, 1] alone the corners, carried down with the
/// jaw, drag the upper lip over the incisors (README, "Teeth in the open mouth").
///
/// Translating frames (the skin under the mandible, FaceSkinParams::chin_translate_m):
/// every frame above turns about the hinge, so skin under the chin or on the neck given
/// a weight w > 0 swings back with the jaw into the neck (on the closed head at 38 deg
/// the front of the neck's cut moves 7 cm back at w = 1). The kBlendSteps frames
///   T(w_k): p -> p + w_k d_C,   d_C = X_SM p_SC - p_SC,
/// only translate, by the fraction w_k = k / kBlendSteps of the displacement of one
/// point C of the jaw (the chin): a node anchored to them moves down and back with the
/// chin in proportion to its weight, without the turn that carries it into the neck.
/// Their rotation is the skull's. T(w) for w between two levels is again split
/// linearly, and since the T(w) form a straight line in w that split is exact.
///
/// Neck frames (FaceSkinParams::neck_scale): kBlendSteps more,
///   N(w_k): p -> p + w_k diag(s) d_C,
/// the same translation with each skull-frame component of d_C scaled by s. With
/// s = (1, s_y, 0) the neck's front descends with the chin without its backward swing:
/// the chin goes 57 mm back at 38 deg, and the throat's skin carried back by w times
/// that closed up against the side of the neck, held by the skull, and folded there.
/// Mixing T(w) and N(w) is exact too (both translate linearly in w).

#include "jawsim/lattice/body.hpp"

#include <optional>

namespace jawsim {

/// The body carrying weight k / kBlendSteps, k in [kLowestBlendLevel, kBlendSteps]: the
/// skull for k = 0, the mandible for k = kBlendSteps, a blend frame between, and the
/// lift frame (w < 0, turning and gliding against the jaw) below.
BodyId blend_body(int k);
/// Blend level k of a body from blend_body (0 for the skull, kBlendSteps for the
/// mandible, kLowestBlendLevel for the lift frame); none for any other body.
std::optional<int> blend_level(BodyId body);

/// The translating frame of weight k / kBlendSteps, k in [1, kBlendSteps] (body ids
/// after the turning blend frames).
BodyId translate_body(int k);
/// Level k in [1, kBlendSteps] of a body from translate_body, -1 for any other body.
int translate_level(BodyId body);

/// The neck frame of weight k / kBlendSteps, k in [1, kBlendSteps] (body ids after the
/// translating frames).
BodyId neck_body(int k);
/// Level k in [1, kBlendSteps] of a body from neck_body, -1 for any other body.
int neck_level(BodyId body);

/// T(w) above (N(w) with scale_S = s): the skull's rotation, translated by w d_C with
/// d_C = diag(scale_S) (X_SM p_SC - p_SC).
inline Iso3 translate_pose(const Iso3& X_SM, double w, const Vec3& p_SC,
                           const Vec3& scale_S = Vec3::Ones()) {
  Iso3 X_SB = Iso3::Identity();
  X_SB.translation() = w * scale_S.cwiseProduct(X_SM * p_SC - p_SC);
  return X_SB;
}

/// X_SB(w) above: the frame that has moved the fraction w in [0, 1] of the relative
/// motion X_SM (skull to mandible, both identity at t = 0) about the pivot p_SP.
/// Inline (header only) so the renderer, which links nothing of the core, can draw the
/// inner layer where the skin's anchors hold it.
inline Iso3 blend_pose(const Iso3& X_SM, double w, const Vec3& p_SP) {
  const Eigen::AngleAxisd relative(X_SM.linear());
  Iso3 X_SB = Iso3::Identity();
  X_SB.linear() = Eigen::AngleAxisd(w * relative.angle(), relative.axis()).toRotationMatrix();
  X_SB.translation() = p_SP - X_SB.linear() * p_SP + w * (X_SM * p_SP - p_SP);
  return X_SB;
}

/// Fills the blend frames' entries of `bodies` from its skull and mandible entries:
/// pose X_WB = X_WS X_SB(w_k), angular velocity and origin velocity the exact time
/// derivatives (the rotation vector's rate through the SO(3) Jacobian, below). No
/// allocation. p_SP: the pivot in the skull frame, m.
void complete_blend_frames(AllBodyKinematics& bodies, const Vec3& p_SP);

/// Fills the translating and the neck frames' entries from the skull and mandible
/// entries: pose X_WB = X_WS T(w_k) (X_WS N(w_k)), angular velocity the skull's, origin
/// velocity the skull's material velocity there plus R_WS w_k d_C' (d_C' the chin's
/// velocity relative to the skull, in S; scaled like d_C for N). No allocation. p_SC:
/// the chin point in the skull frame, m; neck_scale_S: s of the neck frames.
void complete_translate_frames(AllBodyKinematics& bodies, const Vec3& p_SC,
                               const Vec3& neck_scale_S = Vec3::Ones());

}  // namespace jawsim
