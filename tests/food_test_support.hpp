#pragma once
// A press for food tests: two flat plates ("teeth") on the rig, the lower one on a
// mandible that may only translate vertically, driven by the vertical servo with a
// force limit: the food between them sees a known force and a measured squeeze.

#include "jaw_test_support.hpp"

#include "jawsim/food/food_body.hpp"

namespace jawsim::testing {

constexpr double kPlateX = 0.02;  // left of the midline: the food's left_molars site
constexpr double kPlateZ = 0.06;

/// Plates 24 x 24 mm; the upper's lower face at kUpperFaceY, the lower's upper face
/// gap_m below it at rest. The servo pushes with at most servo_N at speed_m_s.
inline JawRigSpec plate_press(double gap_m, double servo_N, double speed_m_s,
                              const std::vector<JawKeyframe>& keys) {
  auto g = std::make_shared<JawGeometry>();
  const Vec3 half(0.012, 0.003, 0.012);
  g->mandible.push_back(box_mesh("bone", Vec3(kPlateX, -0.06, kPlateZ), Vec3(0.015, 0.005, 0.015)));
  g->upper_teeth.push_back(box_mesh("upper", Vec3(kPlateX, kUpperFaceY + 0.003, kPlateZ), half));
  g->lower_teeth.push_back(
      box_mesh("lower", Vec3(kPlateX, kUpperFaceY - gap_m - 0.003, kPlateZ), half));
  JawRigSpec spec;
  spec.geometry = g;
  spec.gravity_W = Vec3::Zero();
  spec.bullet.deformable_world = true;  // the food joins the rig's world
  spec.bullet.dt_s = 2.5e-4;            // the food's explicit update: mass scaling S ~ 1/h^2
  for (auto& l : spec.joint.limits) l = AxisLimit{0.0, 0.0};
  spec.joint.limits[kVertical] = AxisLimit{-0.02, 0.02};
  spec.servo.max_force_N = servo_N;
  spec.servo.translation_speed_m_s = speed_m_s;
  spec.motion = keyframe_motion(keys);
  spec.incisal_point_M = Vec3(kPlateX, kUpperFaceY - gap_m, kPlateZ + 0.012);
  return spec;
}

/// A 10 mm cube of food at the plates' site.
inline FoodSpec food_cube(double E_Pa) {
  FoodSpec f;
  f.shape = FoodShape::kBox;
  f.size_m = Vec3(0.01, 0.01, 0.01);
  f.start = FoodStart::kLeftMolars;
  f.young_modulus_Pa = E_Pa;
  f.strength_Pa = 1e12;
  f.columns = 4;
  f.friction = 0.0;    // frictionless plates: uniaxial stress, E A strain / h exactly
  f.damping_s = 1e-3;  // 5 % of the stress at a 5 /s strain rate on a 10 mm cube
  return f;
}

}  // namespace jawsim::testing
