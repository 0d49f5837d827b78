#pragma once
// Small lattices with known answers, shared by the tests.

#include "jawsim/lattice/integrator.hpp"
#include "jawsim/lattice/lattice_builders.hpp"
#include "jawsim/lattice/skin_model.hpp"
#include "jawsim/lattice/skin_state.hpp"

#include <cmath>

namespace jawsim::testing {

/// An n x n sheet 2 mm apart on soft anchors 4 mm behind it, with bending springs: its
/// springs dominate its anchors about 120-fold and its masses (at a frame's step) 500-fold,
/// as on the faces, so its smooth modes are slow for CG (the linear-solver tests).
inline GridLatticeSpec anchored_sheet_spec(int n) {
  GridLatticeSpec g;
  g.nx = n;
  g.ny = n;
  g.spacing_m = 0.002;
  g.mass_kg = 2e-5;
  g.ks = 60.0;
  g.bending = true;
  g.anchor_ks = 0.5;
  g.anchor_depth_m = 0.004;
  return g;
}

/// One node of mass m on a zero-rest anchor spring of stiffness k to the world origin,
/// released from x0 along X at rest: x(t) = x0 cos(omega t), omega = sqrt(k / m);
/// with node damping c, the underdamped solution of m x'' + c x' + k x = 0.
struct Oscillator {
  double mass_kg = 1.0;
  double ks = 4.0;
  double c = 0.0;
  double x0_m = 0.1;

  double omega() const { return std::sqrt(ks / mass_kg); }
  double zeta() const { return c / (2.0 * std::sqrt(ks * mass_kg)); }

  SkinModel model() const {
    SkinModel m;
    m.mass_kg = {mass_kg};
    m.anchors.push_back(Anchor{0, BodyId::kWorld, Vec3::Zero(), 0.0, ks, 0.0});
    m.node_damping = c;
    finalize_skin_model(m);
    return m;
  }
  SkinState initial() const {
    SkinState s;
    s.x_W = Eigen::Vector3d(x0_m, 0.0, 0.0);
    s.v_W = Eigen::Vector3d::Zero();
    return s;
  }
  /// Analytic x(t) (underdamped or undamped).
  double x(double t) const {
    const double z = zeta();
    const double wd = omega() * std::sqrt(1.0 - z * z);
    return x0_m * std::exp(-z * omega() * t) *
           (std::cos(wd * t) + z / std::sqrt(1.0 - z * z) * std::sin(wd * t));
  }
};

}  // namespace jawsim::testing
