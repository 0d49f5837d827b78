#include "jawsim/lattice/blend_frames.hpp"

#include <algorithm>
#include <cmath>

namespace jawsim {

namespace {

using Mat3 = Eigen::Matrix3d;

Mat3 hat(const Vec3& a) {
  Mat3 m;
  m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return m;
}

// Rotation vector phi of R (|phi| in [0, pi]).
Vec3 rotation_vector(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Mat3 rotation(const Vec3& phi) {
  const double angle = phi.norm();
  if (angle == 0.0) return Mat3::Identity();
  return Eigen::AngleAxisd(angle, phi / angle).toRotationMatrix();
}

// Left Jacobian of SO(3): d/dt exp(phi) exp(phi)^T = hat(J_l(phi) phi'),
//   J_l = I + (1 - cos a) / a^2 hat(phi) + (a - sin a) / a^3 hat(phi)^2,  a = |phi|,
// with the Taylor coefficients 1/2 - a^2/24 and 1/6 - a^2/120 near a = 0.
Mat3 left_jacobian(const Vec3& phi) {
  const double a = phi.norm();
  double c1, c2;
  if (a < 1e-4) {
    c1 = 0.5 - a * a / 24.0;
    c2 = 1.0 / 6.0 - a * a / 120.0;
  } else {
    c1 = (1.0 - std::cos(a)) / (a * a);
    c2 = (a - std::sin(a)) / (a * a * a);
  }
  const Mat3 P = hat(phi);
  return Mat3::Identity() + c1 * P + c2 * P * P;
}

// Its inverse in closed form:
//   J_l^-1 = I - hat(phi) / 2 + (1/a^2 - (1 + cos a) / (2 a sin a)) hat(phi)^2,
// coefficient 1/12 + a^2/720 near a = 0.
Mat3 left_jacobian_inverse(const Vec3& phi) {
  const double a = phi.norm();
  const double c2 = a < 1e-4 ? 1.0 / 12.0 + a * a / 720.0
                             : 1.0 / (a * a) - (1.0 + std::cos(a)) / (2.0 * a * std::sin(a));
  const Mat3 P = hat(phi);
  return Mat3::Identity() - 0.5 * P + c2 * P * P;
}

// Velocity in W of the material point of body B that is at p_W.
Vec3 material_velocity(const BodyKinematics& b, const Vec3& p_W) {
  return b.v_WBo + b.w_WB.cross(p_W - b.X_WB.translation());
}

}  // namespace

namespace {
constexpr int kFirstTranslateId = 3 + kBlendSteps - 1;
constexpr int kFirstNeckId = kFirstTranslateId + kBlendSteps;
constexpr int kLiftId = kFirstNeckId + kBlendSteps;  // level kLowestBlendLevel
}  // namespace

BodyId blend_body(int k) {
  if (k < 0) return static_cast<BodyId>(kLiftId);
  if (k == 0) return BodyId::kSkull;
  if (k >= kBlendSteps) return BodyId::kMandible;
  return static_cast<BodyId>(2 + k);
}

std::optional<int> blend_level(BodyId body) {
  const int id = static_cast<int>(body);
  if (body == BodyId::kSkull) return 0;
  if (body == BodyId::kMandible) return kBlendSteps;
  if (id >= 3 && id < 3 + kBlendSteps - 1) return id - 2;
  if (id == kLiftId) return kLowestBlendLevel;
  return std::nullopt;
}

BodyId translate_body(int k) {
  return static_cast<BodyId>(kFirstTranslateId + std::clamp(k, 1, kBlendSteps) - 1);
}

int translate_level(BodyId body) {
  const int id = static_cast<int>(body);
  if (id >= kFirstTranslateId && id < kFirstTranslateId + kBlendSteps) {
    return id - kFirstTranslateId + 1;
  }
  return -1;
}

BodyId neck_body(int k) {
  return static_cast<BodyId>(kFirstNeckId + std::clamp(k, 1, kBlendSteps) - 1);
}

int neck_level(BodyId body) {
  const int id = static_cast<int>(body);
  if (id >= kFirstNeckId && id < kFirstNeckId + kBlendSteps) return id - kFirstNeckId + 1;
  return -1;
}

void complete_translate_frames(AllBodyKinematics& bodies, const Vec3& p_SC,
                               const Vec3& neck_scale_S) {
  const BodyKinematics& S = bodies[static_cast<int>(BodyId::kSkull)];
  const BodyKinematics& M = bodies[static_cast<int>(BodyId::kMandible)];
  const Mat3 R_WS = S.X_WB.linear();
  const Iso3 X_SM = S.X_WB.inverse(Eigen::Isometry) * M.X_WB;
  // The chin's displacement d_C = X_SM p_C - p_C and its rate, both in S.
  const Vec3 q_S = X_SM * p_SC;
  const Vec3 q_W = S.X_WB * q_S;
  const Vec3 d_S = q_S - p_SC;
  const Vec3 d_dot_S = R_WS.transpose() * (material_velocity(M, q_W) - material_velocity(S, q_W));
  const Vec3 n_S = neck_scale_S.cwiseProduct(d_S);  // the neck frames' copy
  const Vec3 n_dot_S = neck_scale_S.cwiseProduct(d_dot_S);
  for (int k = 1; k <= kBlendSteps; ++k) {
    const double w = static_cast<double>(k) / kBlendSteps;
    BodyKinematics& B = bodies[static_cast<int>(translate_body(k))];
    B.X_WB.linear() = R_WS;
    B.X_WB.translation() = S.X_WB * (w * d_S);
    B.w_WB = S.w_WB;
    B.v_WBo = material_velocity(S, B.X_WB.translation()) + R_WS * (w * d_dot_S);
    BodyKinematics& N = bodies[static_cast<int>(neck_body(k))];
    N.X_WB.linear() = R_WS;
    N.X_WB.translation() = S.X_WB * (w * n_S);
    N.w_WB = S.w_WB;
    N.v_WBo = material_velocity(S, N.X_WB.translation()) + R_WS * (w * n_dot_S);
  }
}

void complete_blend_frames(AllBodyKinematics& bodies, const Vec3& p_SP) {
  const BodyKinematics& S = bodies[static_cast<int>(BodyId::kSkull)];
  const BodyKinematics& M = bodies[static_cast<int>(BodyId::kMandible)];
  const Mat3 R_WS = S.X_WB.linear();
  const Iso3 X_SM = S.X_WB.inverse(Eigen::Isometry) * M.X_WB;
  // Relative motion in S: rotation vector phi and its rate phi' = J_l(phi)^-1 w_SM
  // (w_SM = R_WS^T (w_WM - w_WS), the spatial angular velocity of M relative to S).
  const Vec3 phi = rotation_vector(X_SM.linear());
  const Vec3 w_SM_S = R_WS.transpose() * (M.w_WB - S.w_WB);
  const Vec3 phi_dot = left_jacobian_inverse(phi) * w_SM_S;
  // The mandible's point at the pivot: q = X_SM p_P, moving at q' = R_WS^T (v_M - v_S)
  // (both material velocities at q's world position).
  const Vec3 q_S = X_SM * p_SP;
  const Vec3 q_W = S.X_WB * q_S;
  const Vec3 q_dot_S = R_WS.transpose() * (material_velocity(M, q_W) - material_velocity(S, q_W));
  const Vec3 d_S = q_S - p_SP;
  for (int k = kLowestBlendLevel; k < kBlendSteps; ++k) {
    if (k == 0) continue;  // the skull
    const double w = static_cast<double>(k) / kBlendSteps;
    // X_SB: p -> R_w (p - p_P) + p_P + w d with R_w = exp(w phi); its angular velocity
    // in S is J_l(w phi) (w phi'), its origin o = p_P - R_w p_P + w d moves at
    // o' = -w_SB x (R_w p_P) + w q'.
    const Vec3 psi = w * phi;
    const Mat3 R_w = rotation(psi);
    const Vec3 w_SB_S = left_jacobian(psi) * (w * phi_dot);
    const Vec3 o_S = p_SP - R_w * p_SP + w * d_S;
    const Vec3 o_dot_S = -w_SB_S.cross(R_w * p_SP) + w * q_dot_S;
    BodyKinematics& B = bodies[static_cast<int>(blend_body(k))];
    B.X_WB.linear() = R_WS * R_w;
    B.X_WB.translation() = S.X_WB * o_S;
    B.w_WB = S.w_WB + R_WS * w_SB_S;
    B.v_WBo = material_velocity(S, B.X_WB.translation()) + R_WS * o_dot_S;
  }
}

}  // namespace jawsim
