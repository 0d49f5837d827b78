#pragma once
/// \file skin_model.hpp
/// The immutable description of a spring lattice (MuJoCo's mjModel role): masses,
/// springs, anchors, damping and gravity. Nothing in it changes while stepping;
/// the changing quantities live in SkinState and the scratch in Workspace.

#include "jawsim/lattice/body.hpp"
#include "jawsim/lattice/bone_contact.hpp"

#include <cstdint>
#include <vector>

namespace jawsim {

/// A spring between nodes a and b (a != b). Force on a, with l = x_a - x_b:
///   f_a = -ks (|l| - rest) l/|l| - kd ((v_a - v_b) . u) u,   u = l/|l|,   f_b = -f_a.
struct Spring {
  std::int32_t a = 0;
  std::int32_t b = 0;
  double rest_m = 0.0;  ///< rest length in m, >= 0
  double ks = 0.0;      ///< stiffness in N/m, >= 0
  double kd = 0.0;      ///< damping along the spring in N s/m, >= 0
};

/// A spring from a node to a point fixed in a body (the inner layer). The point is
/// stored in the body frame; its world position follows the body's pose.
struct Anchor {
  std::int32_t node = 0;
  BodyId body = BodyId::kWorld;
  Vec3 p_BQ = Vec3::Zero();  ///< anchor point Q in body frame B, m
  double rest_m = 0.0;       ///< rest length in m, >= 0
  double ks = 0.0;           ///< stiffness in N/m, >= 0
  double kd = 0.0;           ///< damping along the spring in N s/m, >= 0
};

struct SkinModel {
  std::vector<double> mass_kg;   ///< per node, > 0
  std::vector<double> inv_mass;  ///< 1 / mass_kg, derived at build
  std::vector<Spring> springs;
  std::vector<Anchor> anchors;
  double node_damping = 0.0;    ///< c in f = -c v on every node, N s/m, >= 0
  Vec3 gravity = Vec3::Zero();  ///< m/s^2, world frame
  BoneContact bone_contact;     ///< skin against bone (bone_contact.hpp); empty: off

  int node_count() const { return static_cast<int>(mass_kg.size()); }
  int spring_count() const { return static_cast<int>(springs.size()); }
  int anchor_count() const { return static_cast<int>(anchors.size()); }
  /// True when some anchor is fixed in `body`.
  bool uses_body(BodyId body) const;

  bool operator==(const SkinModel& other) const;
};

/// Fills inv_mass from mass_kg. Call once after the masses are set.
void finalize_skin_model(SkinModel& model);

/// Highest undamped angular frequency bound by Gershgorin's theorem on M^-1 K, rad/s:
/// omega_max^2 <= max_i (sum over springs at i of 2 ks + sum of anchor ks at i) / m_i
/// (shared/reference/numerics.md). Valid for springs at rest length.
double gershgorin_omega_max(const SkinModel& model);

}  // namespace jawsim
