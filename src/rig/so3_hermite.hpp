#pragma once
// C1 interpolation of a rigid body's pose between two sampled states, each a pose
// with its velocity: cubic Hermite on the position, cubic Hermite on the rotation
// vector relative to the first orientation (see jaw_rig.hpp for the math).

#include <Eigen/Geometry>

namespace jawsim::rig {

using Mat3 = Eigen::Matrix3d;
using Vec3d = Eigen::Vector3d;

inline Mat3 hat(const Vec3d& v) {
  Mat3 m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

/// Right Jacobian of SO(3): body angular velocity = J_r(theta) theta_dot for
/// R = R_0 Exp(theta). J_r = I - (1 - cos a)/a^2 [theta] + (a - sin a)/a^3 [theta]^2.
inline Mat3 right_jacobian(const Vec3d& theta) {
  const double a2 = theta.squaredNorm(), a = std::sqrt(a2);
  const Mat3 K = hat(theta);
  double c1, c2;
  if (a < 1e-4) {  // series: the closed form loses digits to cancellation
    c1 = 0.5 - a2 / 24.0;
    c2 = 1.0 / 6.0 - a2 / 120.0;
  } else {
    c1 = (1.0 - std::cos(a)) / a2;
    c2 = (a - std::sin(a)) / (a2 * a);
  }
  return Mat3::Identity() - c1 * K + c2 * K * K;
}

/// Inverse right Jacobian: I + [theta]/2 + (1/a^2 - (1 + cos a)/(2 a sin a)) [theta]^2.
inline Mat3 right_jacobian_inverse(const Vec3d& theta) {
  const double a2 = theta.squaredNorm(), a = std::sqrt(a2);
  const Mat3 K = hat(theta);
  const double c2 =
      a < 1e-4 ? 1.0 / 12.0 + a2 / 720.0 : 1.0 / a2 - (1.0 + std::cos(a)) / (2.0 * a * std::sin(a));
  return Mat3::Identity() + 0.5 * K + c2 * K * K;
}

inline Mat3 exp_so3(const Vec3d& theta) {
  const double a = theta.norm();
  if (a < 1e-12) return Mat3::Identity() + hat(theta);
  return Eigen::AngleAxisd(a, theta / a).toRotationMatrix();
}

inline Vec3d log_so3(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

/// A sampled rigid-body state: position and orientation of the body frame in W,
/// linear velocity of its origin and angular velocity, both in W.
struct RigidSample {
  Vec3d p_W = Vec3d::Zero();
  Mat3 R_W = Mat3::Identity();
  Vec3d v_W = Vec3d::Zero();
  Vec3d w_W = Vec3d::Zero();
};

/// The interpolated state at s = (t - t0) / h in [0, 1] between a (at t0) and b
/// (at t0 + h). The returned velocities are the exact time derivatives of the
/// returned pose; at s = 0 and s = 1 it reproduces a and b.
inline RigidSample hermite_interpolate(const RigidSample& a, const RigidSample& b, double s,
                                       double h) {
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
               h11 = s3 - s2;
  const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s,
               d11 = 3 * s2 - 2 * s;
  RigidSample out;
  out.p_W = h00 * a.p_W + h10 * h * a.v_W + h01 * b.p_W + h11 * h * b.v_W;
  out.v_W = (d00 * a.p_W + d01 * b.p_W) / h + d10 * a.v_W + d11 * b.v_W;
  // Rotation vector theta(s) of R_a^T R(t): theta(0) = 0, theta(1) = Log(R_a^T R_b);
  // slopes theta_dot(0) = R_a^T w_a (J_r(0) = I), theta_dot(1) = J_r^-1(theta_1) R_b^T w_b.
  const Vec3d theta1 = log_so3(a.R_W.transpose() * b.R_W);
  const Vec3d rate0 = a.R_W.transpose() * a.w_W;
  const Vec3d rate1 = right_jacobian_inverse(theta1) * (b.R_W.transpose() * b.w_W);
  const Vec3d theta = h10 * h * rate0 + h01 * theta1 + h11 * h * rate1;
  const Vec3d theta_dot = d10 * rate0 + d01 * theta1 / h + d11 * rate1;
  out.R_W = a.R_W * exp_so3(theta);
  out.w_W = out.R_W * (right_jacobian(theta) * theta_dot);
  return out;
}

}  // namespace jawsim::rig
