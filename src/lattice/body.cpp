#include "jawsim/lattice/body.hpp"

#include "jawsim/lattice/blend_frames.hpp"

#include <cmath>

namespace jawsim {

const char* body_name(BodyId body) {
  switch (body) {
    case BodyId::kWorld: return "world";
    case BodyId::kSkull: return "skull";
    case BodyId::kMandible: return "mandible";
  }
  static const char* const kBlendNames[] = {"blend_1_of_8", "blend_2_of_8", "blend_3_of_8",
                                            "blend_4_of_8", "blend_5_of_8", "blend_6_of_8",
                                            "blend_7_of_8"};
  static_assert(sizeof(kBlendNames) / sizeof(kBlendNames[0]) == kBlendSteps - 1);
  static const char* const kTranslateNames[] = {
      "translate_1_of_8", "translate_2_of_8", "translate_3_of_8", "translate_4_of_8",
      "translate_5_of_8", "translate_6_of_8", "translate_7_of_8", "translate_8_of_8"};
  static_assert(sizeof(kTranslateNames) / sizeof(kTranslateNames[0]) == kBlendSteps);
  static const char* const kNeckNames[] = {"neck_1_of_8", "neck_2_of_8", "neck_3_of_8",
                                           "neck_4_of_8", "neck_5_of_8", "neck_6_of_8",
                                           "neck_7_of_8", "neck_8_of_8"};
  static_assert(sizeof(kNeckNames) / sizeof(kNeckNames[0]) == kBlendSteps);
  const int k = blend_level(body).value_or(0);
  if (k > 0 && k < kBlendSteps) return kBlendNames[k - 1];
  if (k < 0) return "blend_minus_1_of_8";
  static_assert(kLowestBlendLevel == -1);
  const int t = translate_level(body);
  if (t > 0) return kTranslateNames[t - 1];
  const int n = neck_level(body);
  return n > 0 ? kNeckNames[n - 1] : "?";
}

std::optional<BodyId> body_from_name(std::string_view name) {
  for (BodyId b : {BodyId::kWorld, BodyId::kSkull, BodyId::kMandible}) {
    if (name == body_name(b)) return b;
  }
  return std::nullopt;
}

void BodyMotion::kinematics(double t_s, AllBodyKinematics& out) const {
  rigid_kinematics(t_s, out);
  complete_blend_frames(out, blend_pivot_S());
  complete_translate_frames(out, translate_point_S_, neck_scale_S_);
}

void StaticBodies::rigid_kinematics(double /*t_s*/, AllBodyKinematics& out) const {
  out.fill(BodyKinematics{});
}

SinusoidalMotion::SinusoidalMotion(const SinusoidalMotionSpec& spec) : spec_(spec) {
  spec_.axis_W.normalize();
}

void SinusoidalMotion::rigid_kinematics(double t_s, AllBodyKinematics& out) const {
  out.fill(BodyKinematics{});
  const double omega = 2.0 * M_PI * spec_.frequency_hz;
  const double s = std::sin(omega * t_s + spec_.phase_rad) - std::sin(spec_.phase_rad);
  const double c = std::cos(omega * t_s + spec_.phase_rad);
  // p_W = pivot + R (p_B - pivot) + d(t): rotation about the axis through the pivot.
  const Eigen::Matrix3d R_WB(Eigen::AngleAxisd(spec_.amplitude_rad * s, spec_.axis_W));
  const Vec3 d_W = spec_.translation_W * s;
  BodyKinematics& k = out[static_cast<int>(spec_.body)];
  k.X_WB.linear() = R_WB;
  k.X_WB.translation() = spec_.pivot_W - R_WB * spec_.pivot_W + d_W;
  // Velocity of a point: w x (R (p_B - pivot)) + d'; the origin has p_B = 0.
  k.w_WB = spec_.axis_W * (spec_.amplitude_rad * omega * c);
  k.v_WBo = k.w_WB.cross(-(R_WB * spec_.pivot_W)) + spec_.translation_W * (omega * c);
}

FrozenMotion::FrozenMotion(const BodyMotion& source, double t_frozen_s)
    : pivot_S_(source.blend_pivot_S()) {
  set_translate_point_S(source.translate_point_S());
  set_neck_scale_S(source.neck_scale_S());
  source.kinematics(t_frozen_s, frozen_);
  for (BodyKinematics& k : frozen_) {
    k.w_WB.setZero();
    k.v_WBo.setZero();
  }
}

void FrozenMotion::rigid_kinematics(double /*t_s*/, AllBodyKinematics& out) const {
  out = frozen_;
}

}  // namespace jawsim
