#pragma once
/// \file food_body.hpp
/// The food between the teeth: a tetrahedral Bullet soft body inside the jaw rig's own
/// (deformable) Bullet world, so the tooth hulls and the food push on each other both
/// ways through Bullet's rigid-deformable contact, and the servos' force limits decide
/// whether a closing jaw gets through. Bullet stays behind this adapter (src/food/).
///
/// Model (see the README's food section for the derivations):
///  - mesh: the food's bounding box cut into cubes (`columns` along its longest edge),
///    the cubes inside the shape kept, each split into six tetrahedra (Kuhn), node
///    masses lumped from density x tetrahedron volume;
///  - elasticity: Bullet's btDeformableNeoHookeanForce, which is Smith et al.'s stable
///    Neo-Hookean; its linearisation at F = I has Lame parameters (3/4 mu_b,
///    lambda_b - 5/8 mu_b), so it is given mu_b = 4/3 mu, lambda_b = lambda + 5/6 mu with
///    mu = E / (2 (1 + nu)), lambda = E nu / ((1 + nu)(1 - 2 nu)): small strains then
///    follow Hooke's law with the scene's E and nu exactly;
///  - contact damping: the same force's Kelvin-Voigt damping, damping_s x the elastic
///    moduli;
///  - viscosity: a Maxwell element per tetrahedron: the rest shape creeps toward the
///    current stretch, Dm <- ((1 - a) I + a U) Dm with U the right stretch of F and
///    a = 1 - exp(-h E / eta): deformation relaxes, and stays when the load goes;
///  - strength: a tetrahedron whose largest compressive Cauchy stress exceeds
///    strength_Pa yields (its rest shape flows toward the current one until the stress
///    is back at the strength), down to 35 % of its rest volume (crushed food is a layer
///    of particles): a brittle solid's crushing plateau. The first yield of a stroke is
///    one breaking stroke of the comminution model (comminution.hpp); at the next gape
///    the tongue gathers what is left: the rest shape becomes the starting one scaled by
///    (mass left / initial)^(1/3), node masses scaled to match, laid back on the
///    occlusal table at the chewing point;
///  - stickiness: a node touching a tooth sticks to that point of the tooth; pulled away
///    it is held by a spring up to adhesion_Pa x its share of the surface area, then lets
///    go (the reaction acts on the mandible);
///  - tongue and cheek: a critically damped spring (3 Hz) along the mandible's occlusal
///    plane pulls the bolus's centroid back over the chewing point fixed in the
///    mandible; a feeding path holds every node (50 Hz) on the path until its last key.
/// Sized once; a step allocates nothing.

#include "jawsim/food/comminution.hpp"
#include "jawsim/food/food_spec.hpp"
#include "jawsim/rig/jaw_rig.hpp"
#include "jawsim/rig/jaw_rig_spec.hpp"
#include "jawsim/rig/rig_world_member.hpp"

#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace jawsim {

/// The food at one output frame (food.csv, the renderer, exporters).
struct FoodFrame {
  double t_s = 0.0;
  double mass_kg = 0.0;          ///< still in the mouth
  double volume_m3 = 0.0;        ///< mass / density
  int pieces = 0;                ///< expected particle count, rounded, >= 1 while any mass is left
  double bite_force_N = 0.0;     ///< total normal force teeth-food (> 0 compression)
  double contact_area_m2 = 0.0;  ///< food surface touching the lower teeth
  double max_penetration_m = 0.0;  ///< deepest tooth-through-food overlap (see max_penetration)
  bool present = true;             ///< false once swallowed whole
  /// The drawn food: base_mesh() vertices p map to X_WF p (the rest surface placed and
  /// scaled to the soft body's bounding box now; exporters of rigid parts use it).
  Eigen::Affine3d X_WF = Eigen::Affine3d::Identity();
  /// The soft body's surface vertices now, in base_mesh()'s order, W (empty when gone).
  std::vector<Vec3> surface_W;
};

/// Run statistics (summary.json's food block).
struct FoodStats {
  double initial_mass_kg = 0.0;
  double final_mass_kg = 0.0;
  double swallowed_mass_kg = 0.0;
  int chews = 0;             ///< loading strokes (the bite force rose past 1 N)
  int breaking_strokes = 0;  ///< strokes that crushed the food
  double peak_bite_force_N = 0.0;
  double max_penetration_m = 0.0;
  double median_particle_size_m = 0.0;  ///< X50 of all the food, mouth and swallowed
  int pieces = 0;
  double inertia_scale = 1.0;  ///< S, the nodes' inertia over their mass (FoodBody::mass_scale)
};

/// A placement the teeth refuse; key names the scene key at fault (e.g. "offset_m").
class FoodPlacementError : public std::runtime_error {
 public:
  FoodPlacementError(std::string key, const std::string& what)
      : std::runtime_error(what), key_(std::move(key)) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

class FoodBody final : public RigWorldMember {
 public:
  /// Builds the tetrahedral mesh and places the food (throws FoodPlacementError: no
  /// teeth on the chewing side, the food outside the mouth, or starting inside a tooth).
  /// No Bullet yet: attach() puts it into a rig's world.
  FoodBody(const FoodSpec& spec, const JawRigSpec& jaw);
  ~FoodBody() override;
  FoodBody(const FoodBody&) = delete;
  FoodBody& operator=(const FoodBody&) = delete;

  /// Creates the soft body in the rig's deformable world (JawBulletSpec::
  /// deformable_world) and registers itself as the rig's world member. Once.
  void attach(JawRig& rig);

  void before_bullet_step(double t_s, double h_s) override;
  void after_bullet_step(double t_s, double h_s) override;

  /// The state after the last step, stamped t_s.
  FoodFrame frame(double t_s) const;
  /// Statistics so far.
  FoodStats stats() const;
  /// The food's surface at rest in S (triangles of the tetrahedral mesh's boundary);
  /// FoodFrame::surface_W gives its vertices per frame, in the same order.
  const TriangleMesh& base_mesh() const { return surface_; }
  /// The chewing site (footprint centre over the first molars), S.
  const Vec3& site_S() const { return site_S_; }
  /// The food's height now, m: the distance between the centroids of the nodes that
  /// were its top and its bottom face at rest (whatever its orientation now). An
  /// unloaded elastic food springs back to its height, a flowed one stays lower.
  double thickness_m() const;
  int node_count() const { return static_cast<int>(x0_S_.size()); }
  int tetra_count() const { return static_cast<int>(tets_.size()); }
  /// Sum of the tetrahedra's volumes at the start, m^3.
  double rest_volume_m3() const { return volume0_; }
  const SizeClasses& size_classes() const { return classes_; }
  /// The factor S >= 1 on the nodes' inertia that keeps Bullet's explicit elastic
  /// update stable at the rig's step (1 before attach()).
  double mass_scale() const;

 private:
  struct Impl;
  void place(const FoodSpec& spec, const JawRigSpec& jaw);
  Vec3 centre_S(double t_s) const;
  double highest_frequency_rad_s() const;

  FoodSpec spec_;
  Vec3 site_S_ = Vec3::Zero();
  Vec3 start_S_ = Vec3::Zero();           // centre of the food at t = 0
  Vec3 chew_S_ = Vec3::Zero();            // centre at the chewing site (end of a feed), t = 0 pose
  std::vector<Vec3> x0_S_;                // rest nodes, centred at the origin
  std::vector<std::array<int, 4>> tets_;  // positively oriented
  std::vector<double> node_area_m2_;      // surface area share per node (0 inside)
  std::vector<double> tri_area_m2_;       // per surface triangle, at rest
  TriangleMesh surface_;                  // boundary, vertices = the nodes (placed at start)
  double volume0_ = 0.0;
  SizeClasses classes_;
  std::unique_ptr<Impl> impl_;
};

/// A UV sphere (radius r, `rings` x 2 `rings` quads) and a box, centred at the origin:
/// the food's drawn shapes.
TriangleMesh food_sphere_mesh(double radius_m, int rings);
TriangleMesh food_box_mesh(const Vec3& size_m);

}  // namespace jawsim
