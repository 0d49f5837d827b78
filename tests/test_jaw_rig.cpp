// The jaw rig in Bullet against truths computed independently of Bullet: the tooth
// hulls' support map against a scan of every vertex, joint
// limits, locked axes under disturbances, servo targets and signs, the joint
// coordinates against the mandible's pose, tooth contact against box geometry, and
// the interpolation between Bullet steps against finite differences.

#include "jaw_test_support.hpp"

#include "jawsim/rig/convex_support_map.hpp"
#include "jawsim/rig/jaw_rig.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <stdexcept>

namespace jawsim {
namespace {

using namespace jawsim::testing;

// Worst cases over the suite, printed at the end for the closing note.
struct Worst {
  double limit_overshoot_deg = 0.0;
  double limit_overshoot_mm = 0.0;
  double penetration_mm = 0.0;
  ~Worst() {
    std::printf(
        "[ jaw rig ] largest limit overshoot: %.4g deg, %.4g mm; largest tooth "
        "interpenetration: %.4g mm\n",
        limit_overshoot_deg, limit_overshoot_mm, penetration_mm);
  }
};
Worst worst;

void note_penetration(double gap_m) {
  worst.penetration_mm = std::max(worst.penetration_mm, -gap_m / kMm);
}

bool bundled_meshes_exist() {
  return std::filesystem::exists(std::string(JAWSIM_SOURCE_ASSETS) + "/meshes/lower_teeth.obj");
}

// The bundled meshes as a rig spec (no scene file needed).
JawRigSpec mesh_rig() {
  auto g = std::make_shared<JawGeometry>();
  const std::string dir = std::string(JAWSIM_SOURCE_ASSETS) + "/meshes/";
  g->mandible = load_mesh_objects(dir + "mandible.obj", "test", "mandible");
  g->upper_teeth = load_mesh_objects(dir + "upper_teeth.obj", "test", "upper_teeth");
  g->lower_teeth = load_mesh_objects(dir + "lower_teeth.obj", "test", "lower_teeth");
  JawRigSpec spec;
  spec.geometry = g;
  spec.gravity_W = Vec3(0.0, -9.81, 0.0);
  return spec;
}

// The climb along the hull's edges finds the scan's maximum of d . p, on every bundled
// tooth's collision hull, from any start, for directions spread over the sphere and
// along the axes (where a flat face makes ties). The climb reaches a vertex that no
// neighbour beats, which on a convex polytope is a global maximum; the hull computer's
// coplanar vertices are coplanar only to rounding, so along a face's normal the climb
// may stop on a vertex of the face a few ulps below the scan's: values agree to 1e-12
// of the hull's size.
TEST(ToothHull, ClimbFindsTheScansMaximumOnEveryBundledTooth) {
  if (!bundled_meshes_exist()) GTEST_SKIP() << "assets/meshes not generated";
  const JawRigSpec spec = mesh_rig();
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  int hulls = 0;
  long long queries = 0;
  for (const auto* arch : {&spec.geometry->upper_teeth, &spec.geometry->lower_teeth}) {
    for (const TriangleMesh& tooth : *arch) {
      const ConvexSupportMap hull = shrunk_convex_hull(tooth.vertices, 0.3e-3);
      ASSERT_GE(hull.vertex_count(), 4) << tooth.name;
      ++hulls;
      double size = 0.0;
      for (const Vec3& p : hull.vertices()) size = std::max(size, p.norm());
      std::vector<Vec3> dirs = {Vec3::UnitX(),  -Vec3::UnitX(), Vec3::UnitY(),
                                -Vec3::UnitY(), Vec3::UnitZ(),  -Vec3::UnitZ()};
      for (int i = 0; i < 500; ++i) dirs.emplace_back(normal(rng), normal(rng), normal(rng));
      int last = 0;
      for (const Vec3& d : dirs) {
        const double best = d.dot(hull.vertices()[hull.scan(d)]);
        const double tolerance = 1e-12 * d.norm() * size;
        for (int start : {0, hull.vertex_count() - 1, last}) {
          const int found = hull.climb(d, start);
          ASSERT_NEAR(d.dot(hull.vertices()[found]), best, tolerance)
              << tooth.name << " from vertex " << start << ", d = " << d.transpose();
        }
        ASSERT_NEAR(d.dot(hull.vertices()[hull.support(d)]), best, tolerance)
            << tooth.name << " from the start table, d = " << d.transpose();
        last = hull.climb(d, last);
        ++queries;
      }
    }
  }
  EXPECT_EQ(hulls, 28);
  std::printf("[ jaw rig ] %d tooth hulls, %lld support queries: climb = scan\n", hulls, queries);
}

TEST(ToothHull, RefusesAnEdgeOutOfRangeAndAVertexWithoutEdges) {
  const std::vector<Vec3> p = {Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY()};
  try {
    ConvexSupportMap(p, {{0, 1}, {1, 3}});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "ConvexSupportMap: edge (1, 3) is not between two of the 3 vertices");
  }
  try {
    ConvexSupportMap(p, {{0, 1}});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "ConvexSupportMap: vertex 2 has no edge");
  }
  EXPECT_THROW(shrunk_convex_hull({Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY()}, 0.0),
               std::runtime_error);  // flat: no volume
}

// Euler angles of R = R_z(c) R_y(b) R_x(a), the joint's convention, by our own
// decomposition: R(2,0) = -sin b, R(2,1) / R(2,2) = tan a, R(1,0) / R(0,0) = tan c.
JointCoordinates decompose(const JawJointSpec& joint, const Iso3& X_SM) {
  const Iso3 X_SJ(Eigen::Translation3d(joint.origin_S));
  const Iso3 X_JJ = X_SJ.inverse() * X_SM * X_SJ;  // X_JsJm, as X_MJm = X_SJs
  const Eigen::Matrix3d& R = X_JJ.linear();
  JointCoordinates q;
  q.rot_y_rad = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  q.rot_x_rad = std::atan2(R(2, 1), R(2, 2));
  q.rot_z_rad = std::atan2(R(1, 0), R(0, 0));
  q.trans_x_m = X_JJ.translation().x();
  q.trans_y_m = X_JJ.translation().y();
  q.trans_z_m = X_JJ.translation().z();
  return q;
}

// ---------------------------------------------------------------------------
// Limits: every limited axis, commanded past its upper and then its lower limit.

class LimitedAxis : public ::testing::TestWithParam<int> {};

TEST_P(LimitedAxis, StaysInsideAndReachesBothLimits) {
  const int axis = GetParam();
  JawRigSpec spec = box_rig(0.0, /*teeth_apart=*/true);
  const AxisLimit lim = spec.joint.limits[axis];
  ASSERT_TRUE(lim.limited());
  const double over = 0.5 * (lim.upper - lim.lower);  // command this far past each limit
  spec.motion =
      keyframe_motion({key(0.0, axis, 0.0), key(0.1, axis, 0.0), key(0.5, axis, lim.upper + over),
                       key(0.8, axis, lim.upper + over), key(1.4, axis, lim.lower - over),
                       key(1.7, axis, lim.lower - over)});
  JawRig rig(spec, 1.0 / 60.0);
  const bool rot = is_rotation_axis(axis);
  const double unit = rot ? kDeg : kMm;
  const double tolerance = rot ? 0.5 * kDeg : 0.2 * kMm;  // the bound
  double lo = 0.0, hi = 0.0, overshoot = 0.0;
  step_each(rig, 1.7, [&](const JawRig& r) {
    const double x = r.joint_coordinates().get(axis);
    lo = std::min(lo, x);
    hi = std::max(hi, x);
    overshoot = std::max({overshoot, x - lim.upper, lim.lower - x});
    ASSERT_LE(x, lim.upper + tolerance) << jaw_axis_key(axis) << " at t = " << r.time_s();
    ASSERT_GE(x, lim.lower - tolerance) << jaw_axis_key(axis) << " at t = " << r.time_s();
  });
  // Reached: within 1 % of the range of each limit.
  const double reach = 0.01 * (lim.upper - lim.lower);
  EXPECT_GE(hi, lim.upper - reach) << jaw_axis_key(axis);
  EXPECT_LE(lo, lim.lower + reach) << jaw_axis_key(axis);
  double& w = rot ? worst.limit_overshoot_deg : worst.limit_overshoot_mm;
  w = std::max(w, overshoot / unit);
  std::printf("[ jaw rig ] %s: range [%g, %g], reached [%g, %g], overshoot %.3g\n",
              jaw_axis_key(axis), lim.lower / unit, lim.upper / unit, lo / unit, hi / unit,
              overshoot / unit);
}

INSTANTIATE_TEST_SUITE_P(Axes, LimitedAxis,
                         ::testing::Values(kLateralShift, kVertical, kProtrusion, kOpening,
                                           kLateralRotation),
                         [](const auto& i) { return std::string(jaw_axis_key(i.param)); });

// ---------------------------------------------------------------------------
// Locked axes: a disturbance stronger than any servo moves the axis when it is free
// (the control) and leaves it put when it is locked.

class LockedAxis : public ::testing::TestWithParam<int> {};

double displacement_under_disturbance(int axis, const AxisLimit& limit) {
  JawRigSpec spec = box_rig(0.0, /*teeth_apart=*/true);
  for (int a = 0; a < kJawAxisCount; ++a) spec.joint.limits[a] = {-0.5, 0.5};  // roomy
  spec.joint.limits[kVertical] = {-0.01, 0.01};
  spec.joint.limits[axis] = limit;
  // Hold open 10 deg (unless the opening is the axis under test), teeth apart.
  if (axis != kOpening) spec.motion = keyframe_motion({key(0.0, kOpening, 10.0 * kDeg)});
  JawRig rig(spec, 1.0 / 60.0);
  rig.prepare(0.1);
  const double x0 = rig.joint_coordinates().get(axis);
  // Twice the servo's limit, along the axis (the joint frame is near the world's).
  Vec3 torque = Vec3::Zero(), force = Vec3::Zero();
  const int k = axis % 3;
  if (is_rotation_axis(axis))
    torque[k] = 2.0 * spec.servo.max_torque_Nm;
  else
    force[k] = 2.0 * spec.servo.max_force_N;
  rig.set_disturbance(torque, force);
  double moved = 0.0;
  step_each(rig, 0.4, [&](const JawRig& r) {
    moved = std::max(moved, std::abs(r.joint_coordinates().get(axis) - x0));
  });
  return moved;
}

TEST_P(LockedAxis, StaysPutUnderADisturbanceThatMovesItWhenFree) {
  const int axis = GetParam();
  const bool rot = is_rotation_axis(axis);
  const double free_moved = displacement_under_disturbance(axis, {1.0, -1.0});  // free
  const double locked_moved = displacement_under_disturbance(axis, {0.0, 0.0});
  EXPECT_GT(free_moved, rot ? 2.0 * kDeg : 2.0 * kMm) << "the disturbance must matter";
  EXPECT_LT(locked_moved, rot ? 0.01 * kDeg : 0.005 * kMm) << jaw_axis_key(axis);
  std::printf("[ jaw rig ] %s locked: moved %.3g %s (free: %.3g)\n", jaw_axis_key(axis),
              locked_moved / (rot ? kDeg : kMm), rot ? "deg" : "mm",
              free_moved / (rot ? kDeg : kMm));
}

INSTANTIATE_TEST_SUITE_P(Axes, LockedAxis,
                         ::testing::Values(kLateralShift, kVertical, kProtrusion, kOpening,
                                           kLateralRotation, kRoll),
                         [](const auto& i) { return std::string(jaw_axis_key(i.param)); });

TEST(JawRig, RollIsLockedByDefaultAndAnchoredLimitsStartInside) {
  const JawJointSpec joint;
  EXPECT_TRUE(joint.limits[kRoll].locked());
  EXPECT_TRUE(joint.limits[kOpening].limited());
  JawRigSpec spec = box_rig(0.0, true);
  spec.motion = keyframe_motion({key(0.0, kOpening, 80.0 * kDeg)});  // past the limit
  EXPECT_NEAR(spec.initial_coordinates().rot_x_rad, 40.0 * kDeg, 1e-15);
}

// ---------------------------------------------------------------------------
// Servos: targets reached in a stated time, and the signs of every axis seen on a
// point of the chin.

struct ServoCase {
  int axis;
  double target;    // SI
  Vec3 chin_moves;  // expected direction of the chin point's displacement (world)
};

class Servo : public ::testing::TestWithParam<ServoCase> {};

TEST_P(Servo, ReachesItsTargetWithin50msOfTheRampAndMovesTheChinTheRightWay) {
  const ServoCase c = GetParam();
  JawRigSpec spec = box_rig(0.0, true);
  // Open 5 deg first so a lateral or vertical command does not meet the limits.
  JawKeyframe k0 = key(0.0, kOpening, 5.0 * kDeg), k1 = key(0.1, kOpening, 5.0 * kDeg);
  JawKeyframe k2 = key(0.3, kOpening, 5.0 * kDeg), k3 = key(0.6, kOpening, 5.0 * kDeg);
  k2.q.set(c.axis, c.target + (c.axis == kOpening ? 5.0 * kDeg : 0.0));
  k3.q = k2.q;
  spec.motion = keyframe_motion({k0, k1, k2, k3});
  JawRig rig(spec, 1.0 / 100.0);
  const Vec3 chin_M(0.0, -0.09, 0.09);
  rig.prepare(0.1);
  const Vec3 chin0 = mandible_pose_now(rig) * chin_M;
  const double want = k2.q.get(c.axis);
  const bool rot = is_rotation_axis(c.axis);
  const double tolerance = rot ? 0.05 * kDeg : 0.02 * kMm;  // stated: 0.05 deg, 0.02 mm
  double lag = 0.0;
  step_each(rig, 0.6, [&](const JawRig& r) {
    const double x = r.joint_coordinates().get(c.axis);
    if (r.time_s() <= 0.3) {
      lag = std::max(lag, std::abs(x - r.target(r.time_s()).get(c.axis)));
    } else if (r.time_s() >= 0.35) {  // stated: within 50 ms of the ramp's end
      ASSERT_NEAR(x, want, tolerance) << jaw_axis_key(c.axis) << " at t = " << r.time_s();
    }
  });
  const Vec3 moved = mandible_pose_now(rig) * chin_M - chin0;
  EXPECT_GT(moved.dot(c.chin_moves.normalized()), 0.95 * moved.norm()) << moved.transpose();
  if (c.axis == kOpening) {
    EXPECT_LT(moved.y(), -10.0 * kMm);  // positive opening lowers the chin
  }
  EXPECT_LT(lag, rot ? 0.5 * kDeg : 0.1 * kMm);
  std::printf("[ jaw rig ] servo %s: tracking lag %.3g, chin moved (%.2f, %.2f, %.2f) mm\n",
              jaw_axis_key(c.axis), lag / (rot ? kDeg : kMm), moved.x() / kMm, moved.y() / kMm,
              moved.z() / kMm);
}

INSTANTIATE_TEST_SUITE_P(Axes, Servo,
                         ::testing::Values(
                             // Opening lowers the chin (and moves it back a little).
                             // tangent to its circle about the hinge: at 10 deg, (0, -0.57, -0.82).
                             ServoCase{kOpening, 10.0 * kDeg, Vec3(0.0, -0.57, -0.82)},
                             ServoCase{kLateralRotation, 3.0 * kDeg,
                                       Vec3(1.0, 0.0, 0.0)},  // chin toward +X
                             ServoCase{kProtrusion, 4.0 * kMm, Vec3(0.0, 0.0, 1.0)},
                             ServoCase{kLateralShift, 1.0 * kMm, Vec3(1.0, 0.0, 0.0)},
                             ServoCase{kVertical, -2.0 * kMm, Vec3(0.0, -1.0, 0.0)}),
                         [](const auto& i) { return std::string(jaw_axis_key(i.param.axis)); });

TEST(Servo, OpeningMovesTheChinAsTheHingeRotationPredicts) {
  JawRigSpec spec = box_rig(0.0, true);
  spec.motion = keyframe_motion({key(0.0, kOpening, 0.0), key(0.2, kOpening, 20.0 * kDeg)});
  JawRig rig(spec, 1.0 / 50.0);
  rig.prepare(0.5);
  // A point p on the chin rotated by 20 deg about the hinge axis X through the origin.
  const Vec3 p(0.0, -0.09, 0.09);
  const double a = 20.0 * kDeg;
  const Vec3 expected(0.0, p.y() * std::cos(a) - p.z() * std::sin(a),
                      p.y() * std::sin(a) + p.z() * std::cos(a));
  EXPECT_LT((mandible_pose_now(rig) * p - expected).norm(), 0.05 * kMm);
  EXPECT_LT(expected.y(), p.y());  // lower
}

TEST(Servo, MaxTorqueIsATorque) {
  // Gravity opens the jaw with torque m g z_com about the hinge. A servo allowed half
  // of it cannot hold the jaw; one allowed twice it can.
  auto sag = [](double torque_factor) {
    JawRigSpec spec = box_rig(0.0, true);
    spec.motion = keyframe_motion({key(0.0, kOpening, 5.0 * kDeg)});
    JawRig probe(spec, 0.02);
    const double tau_g = spec.mass_kg * 9.81 * probe.mandible_mass().p_BCcm.z();
    spec.servo.max_torque_Nm = torque_factor * tau_g;
    JawRig rig(spec, 0.02);
    rig.prepare(0.5);
    return rig.joint_coordinates().rot_x_rad - 5.0 * kDeg;
  };
  EXPECT_GT(sag(0.5), 5.0 * kDeg);
  EXPECT_LT(std::abs(sag(2.0)), 0.05 * kDeg);
}

// ---------------------------------------------------------------------------
// Joint coordinates: Bullet's (what jaw.csv holds) against our own decomposition of
// the mandible's pose relative to the skull.

TEST(JointCoordinates, AgreeWithTheDecompositionOfTheMandiblePose) {
  JawRigSpec spec = box_rig(0.0, true);
  spec.joint.origin_S = Vec3(0.001, -0.002, 0.003);
  spec.joint.limits[kRoll] = {2.0 * kDeg, 2.0 * kDeg};  // locked away from 0: rot_z is tested
  JawKeyframe a = key(0.0, kOpening, 5.0 * kDeg), b = key(0.4, kOpening, 25.0 * kDeg);
  b.q.rot_y_rad = 3.0 * kDeg;
  b.q.trans_x_m = 1.0 * kMm;
  b.q.trans_y_m = -2.0 * kMm;
  b.q.trans_z_m = 4.0 * kMm;
  JawKeyframe c = key(0.8, kOpening, 12.0 * kDeg);
  c.q.rot_y_rad = -4.0 * kDeg;
  c.q.trans_z_m = 7.0 * kMm;
  spec.motion = keyframe_motion({a, b, c});
  JawRig rig(spec, 1.0 / 30.0);
  double worst_rad = 0.0, worst_m = 0.0;
  for (int k = 0; k <= 30; ++k) {
    rig.prepare(k / 30.0);
    const JointCoordinates q = rig.frame().q;
    const JointCoordinates d = decompose(spec.joint, rig.mandible_pose());
    for (int ax = 0; ax < kJawAxisCount; ++ax) {
      (is_rotation_axis(ax) ? worst_rad : worst_m) =
          std::max(is_rotation_axis(ax) ? worst_rad : worst_m, std::abs(q.get(ax) - d.get(ax)));
    }
    if (k == 12) {  // mid-way, every coordinate far from 0
      EXPECT_GT(q.rot_x_rad, 15.0 * kDeg);
      EXPECT_NEAR(q.rot_z_rad, 2.0 * kDeg, 0.01 * kDeg);
      EXPECT_GT(q.trans_z_m, 3.0 * kMm);
    }
  }
  EXPECT_LT(worst_rad, 1e-9);
  EXPECT_LT(worst_m, 1e-9);
}

TEST(JointCoordinates, StartAtTheMotionsFirstTargets) {
  JawRigSpec spec = box_rig(0.0, true);
  JawKeyframe k = key(0.0, kOpening, 20.0 * kDeg);
  k.q.rot_y_rad = -3.0 * kDeg;
  k.q.trans_z_m = 2.0 * kMm;
  spec.motion = keyframe_motion({k});
  const JawRig rig(spec, 0.1);
  const JointCoordinates q = rig.joint_coordinates();  // Bullet's, from our placement
  for (int ax = 0; ax < kJawAxisCount; ++ax) EXPECT_NEAR(q.get(ax), k.q.get(ax), 1e-12) << ax;
  // The BodyMotion convention: the reported mandible frame is the identity at t = 0.
  AllBodyKinematics b;
  rig.kinematics(0.0, b);
  EXPECT_TRUE(b[static_cast<int>(BodyId::kMandible)].X_WB.isApprox(Iso3::Identity(), 1e-14));
}

// ---------------------------------------------------------------------------
// Tooth contact.

// The collision surface of a box tooth: the box shrunk by the margin, plus the
// margin. Its highest point is the shrunk box's highest corner + margin.
double box_gap(const Iso3& X_SM, double margin) {
  double top = -1.0;
  const Vec3 c = lower_tooth_centre(1e-3), h = kLowerToothHalf - Vec3::Constant(margin);
  for (int i = 0; i < 8; ++i) {
    const Vec3 corner =
        c + Vec3((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
    top = std::max(top, (X_SM * corner).y() + margin);
  }
  return kUpperFaceY - top;
}

TEST(TeethContact, BoxesStopAtTheContactAngleWithoutInterpenetrating) {
  JawRigSpec spec = box_rig(1e-3);                            // 1 mm apart at rest
  spec.joint.limits[kOpening] = {-10.0 * kDeg, 40.0 * kDeg};  // the teeth stop it, not this
  spec.motion = keyframe_motion({key(0.0, kOpening, 8.0 * kDeg), key(0.3, kOpening, -6.0 * kDeg)});
  const double m = spec.bullet.margin_m;
  // The contact angle, by bisection on the analytic gap (closing is negative opening).
  double lo = -6.0 * kDeg, hi = 0.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    JointCoordinates q;
    q.rot_x_rad = mid;
    (box_gap(mandible_pose_in_skull(spec.joint, q), m) < 0.0 ? lo : hi) = mid;
  }
  const double contact_rad = 0.5 * (lo + hi);
  JawRig rig(spec, 1.0 / 60.0);
  double min_gap = 1.0, gap_error = 0.0;
  step_each(rig, 0.8, [&](const JawRig& r) {
    const double gap = r.teeth_gap_m();
    const double truth = box_gap(r.mandible_pose(), m);
    min_gap = std::min(min_gap, gap);
    if (truth < 3e-3) gap_error = std::max(gap_error, std::abs(gap - truth));
    ASSERT_GT(gap, -0.5 * kMm) << "t = " << r.time_s();
  });
  note_penetration(min_gap);
  // GJK against the analytic gap; Bullet's hull shrink is exact to about 0.5 um.
  EXPECT_LT(gap_error, 2e-6);
  // Stopped at contact: at the analytic contact angle, far from the -6 deg target.
  EXPECT_NEAR(rig.joint_coordinates().rot_x_rad, contact_rad, 0.05 * kDeg);
  EXPECT_NEAR(rig.teeth_gap_m(), 0.0, 0.02 * kMm);
  std::printf("[ jaw rig ] boxes: contact at %.4f deg (analytic %.4f), min gap %.4g mm\n",
              rig.joint_coordinates().rot_x_rad / kDeg, contact_rad / kDeg, min_gap / kMm);
}

// Servo strength factor over the defaults (torques and forces alike).
class MeshContact : public ::testing::TestWithParam<double> {};

TEST_P(MeshContact, ClosingPastContactStopsOnTheTeeth) {
  if (!bundled_meshes_exist()) GTEST_SKIP() << "assets/meshes not generated";
  JawRigSpec spec = mesh_rig();
  spec.servo.max_torque_Nm *= GetParam();
  spec.servo.max_force_N *= GetParam();
  // Close from 12 deg to the -2 deg limit: past contact, which the teeth meet at rest.
  spec.motion = keyframe_motion({key(0.0, kOpening, 12.0 * kDeg), key(0.3, kOpening, -2.0 * kDeg)});
  JawRig rig(spec, 1.0 / 60.0);
  double min_gap = 1.0;
  step_each(rig, 0.5, [&](const JawRig& r) {
    min_gap = std::min(min_gap, r.teeth_gap_m());
    ASSERT_GT(r.teeth_gap_m(), -0.5 * kMm) << "t = " << r.time_s();
  });
  note_penetration(min_gap);
  const JointCoordinates q = rig.joint_coordinates();
  EXPECT_GT(q.rot_x_rad, -1.0 * kDeg) << "stopped by the teeth, not the -2 deg limit";
  EXPECT_LT(q.rot_x_rad, 0.5 * kDeg);
  EXPECT_NEAR(rig.teeth_gap_m(), 0.0, 0.05 * kMm);
  std::printf("[ jaw rig ] meshes, %g N m: stopped at %.3f deg, min gap %.4g mm\n",
              spec.servo.max_torque_Nm, q.rot_x_rad / kDeg, min_gap / kMm);
}

// The default servos, and ten times stronger ones (30 N m: about 300 N on the molars).
INSTANTIATE_TEST_SUITE_P(Strength, MeshContact, ::testing::Values(1.0, 10.0));

// jaw.bullet.solver_residual ends the solver's iterations once no row changes by more
// than its root (Bullet's units). Closing the bundled teeth past contact and pressing
// (the case the iterations are for): the largest penetration and the pose at the end,
// for a solver run to its cap, and for residuals that end it early.
struct Pressed {
  double min_gap_m = 1.0;
  Iso3 X_SM = Iso3::Identity();
};
Pressed close_and_press(int iterations, double residual) {
  JawRigSpec spec = mesh_rig();
  spec.bullet.dt_s = 1.0 / 300.0;
  spec.bullet.solver_iterations = iterations;
  spec.bullet.solver_residual = residual;
  spec.motion = keyframe_motion({key(0.0, kOpening, 8.0 * kDeg), key(0.15, kOpening, -2.0 * kDeg)});
  JawRig rig(spec, 1.0 / 60.0);
  Pressed p;
  step_each(rig, 0.3,
            [&](const JawRig& r) { p.min_gap_m = std::min(p.min_gap_m, r.teeth_gap_m()); });
  p.X_SM = rig.mandible_pose();
  return p;
}
double pose_distance_m(const Iso3& a, const Iso3& b) {
  // The largest displacement of the lower incisors and the condyles between the poses.
  double d = 0.0;
  for (const Vec3& p : {Vec3(0.0, -0.041, 0.084), Vec3(0.05, 0.0, 0.0), Vec3(-0.05, 0.0, 0.0)})
    d = std::max(d, (a * p - b * p).norm());
  return d;
}

TEST(SolverResidual, EndsTheIterationsEarlyAndAFineOneKeepsTheConvergedContact) {
  if (!bundled_meshes_exist()) GTEST_SKIP() << "assets/meshes not generated";
  const Pressed converged = close_and_press(400, 0.0);
  // A residual no iteration can miss stops the solver after its first: one sweep of
  // the rows leaves the press unresolved, so the teeth sink in further.
  const Pressed one_sweep = close_and_press(400, 1e30);
  const Pressed one_iteration = close_and_press(1, 0.0);
  EXPECT_EQ(pose_distance_m(one_sweep.X_SM, one_iteration.X_SM), 0.0);
  EXPECT_EQ(one_sweep.min_gap_m, one_iteration.min_gap_m);
  EXPECT_LT(one_sweep.min_gap_m, converged.min_gap_m - 1e-6);
  // A residual of 1 (mm/s)^2 with up to 200 iterations ends early yet stays at the
  // converged solution's contact: within 1 um of its penetration, 3 um of its pose.
  const Pressed early = close_and_press(200, 1.0);
  EXPECT_NEAR(early.min_gap_m, converged.min_gap_m, 1e-6);
  EXPECT_LT(pose_distance_m(early.X_SM, converged.X_SM), 3e-6);
  std::printf(
      "[ jaw rig ] pressed teeth, min gap (mm): converged %.5f, residual 1 %.5f, one "
      "sweep %.5f; pose residual 1 vs converged %.3g mm\n",
      converged.min_gap_m / kMm, early.min_gap_m / kMm, one_sweep.min_gap_m / kMm,
      pose_distance_m(early.X_SM, converged.X_SM) / kMm);
}

// ---------------------------------------------------------------------------
// Interpolation between Bullet steps.

TEST(Interpolation, ContinuousAndItsVelocityIsTheDerivativeOfItsPose) {
  JawRigSpec spec = box_rig(0.0, true);
  JawKeyframe a = key(0.0, kOpening, 0.0), b = key(0.2, kOpening, 20.0 * kDeg);
  b.q.rot_y_rad = 4.0 * kDeg;
  b.q.trans_z_m = 3.0 * kMm;
  spec.motion = keyframe_motion({a, b, key(0.4, kOpening, 5.0 * kDeg)});
  const double period = 1.0 / 30.0;
  JawRig rig(spec, period);
  const Vec3 chin(0.0, -0.09, 0.09);  // in the reported body frame (= M here)
  auto at = [&](double t) {
    AllBodyKinematics k;
    rig.kinematics(t, k);
    return k[static_cast<int>(BodyId::kMandible)];
  };
  const double h = rig.step_s(), d = 1e-6;
  double worst_v = 0.0, worst_w = 0.0, worst_rate = 0.0, worst_dv = 0.0;
  for (int f = 1; f <= 12; ++f) {
    rig.prepare(f * period);
    // Inside steps: central differences of the pose against the velocities.
    for (double t = (f - 1) * period + 0.37 * h; t < f * period - d; t += 0.61 * h) {
      const BodyKinematics k = at(t), kp = at(t + d), km = at(t - d);
      const Vec3 v_fd = (kp.point_position(chin) - km.point_position(chin)) / (2 * d);
      const Eigen::AngleAxisd dR(kp.X_WB.linear() * km.X_WB.linear().transpose());
      const Vec3 w_fd = dR.angle() * dR.axis() / (2 * d);
      worst_v = std::max(worst_v, (v_fd - k.point_velocity(chin)).norm());
      worst_w = std::max(worst_w, (w_fd - k.w_WB).norm());
    }
    // Across step boundaries: no jump in position or velocity.
    for (long long n = static_cast<long long>(std::ceil((f - 1) * period / h)) + 1;
         n * h < f * period - h; n += 3) {
      const double tb = n * h, e = 1e-9;
      const BodyKinematics l = at(tb - e), r = at(tb + e);
      worst_rate =
          std::max(worst_rate, (r.point_position(chin) - l.point_position(chin)).norm() / (2 * e));
      worst_dv = std::max(worst_dv, (r.point_velocity(chin) - l.point_velocity(chin)).norm());
    }
  }
  // The chin moves at up to about 0.1 m/s and turns at up to 2 rad/s.
  EXPECT_LT(worst_v, 1e-6);
  EXPECT_LT(worst_w, 1e-5);
  EXPECT_LT(worst_rate, 0.5);  // m/s: a continuous position changes at the chin's speed
  EXPECT_LT(worst_dv, 1e-5);   // m/s: a continuous velocity changes by 2e * acceleration
  // At a step, the interpolation is Bullet's pose itself.
  EXPECT_TRUE(mandible_pose_now(rig).isApprox(rig.mandible_pose(), 1e-13));
  // Outside the recorded window there is nothing to interpolate.
  AllBodyKinematics k;
  EXPECT_THROW(rig.kinematics(rig.time_s() + h, k), std::out_of_range);
  EXPECT_THROW(rig.kinematics(0.0, k), std::out_of_range);
}

TEST(Interpolation, StepDividesTheFramePeriod) {
  const JawRigSpec spec = box_rig(0.0, true);
  JawRig rig(spec, 1.0 / 30.0);
  EXPECT_NEAR(rig.step_s(), (1.0 / 30.0) / 34.0, 1e-18);  // the largest <= 1 ms
  rig.prepare(1.0);
  EXPECT_EQ(rig.steps(), 34 * 30);
  JawRig rig2(spec, 0.01);
  EXPECT_DOUBLE_EQ(rig2.step_s(), 1e-3);  // 10 ms / 1 ms exactly: no extra step
}

}  // namespace
}  // namespace jawsim
