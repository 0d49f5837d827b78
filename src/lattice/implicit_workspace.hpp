#pragma once
// Buffers and memory of the implicit methods (backward Euler, BDF2) and of the static
// Newton solve: sized once for the lattice, so that a step allocates nothing.

#include "jawsim/lattice/anchor_transport.hpp"
#include "jawsim/lattice/newton_matrix.hpp"
#include "jawsim/lattice/secant_history.hpp"

#include <Eigen/Core>

#include <cmath>

namespace jawsim {

// Iterations of a geometric decrease at the rate theta that take a quantity from
// `excess` times its tolerance down to it: log(excess) / log(1 / theta).
inline double iterations_to_tolerance(double excess, double theta) {
  if (!(theta < 1.0)) return 1e9;  // not contracting
  if (!(theta > 0.0) || excess <= 1.0) return 0.0;
  return std::log(excess) / -std::log(theta);
}

struct ImplicitWorkspace {
  ImplicitWorkspace(const SkinModel& model, LinearSolverKind kind);
  void clear_history() {
    has_previous = false;
    history_at_rest = false;
    t_n = -1.0;
  }

  NewtonMatrix matrix;
  Eigen::VectorXd x_hat, v_hat;  // the step's known part: x+ = x_hat + gamma v+
  Eigen::VectorXd x_new, v_new;  // the Newton iterate, then the accepted step
  Eigen::VectorXd x_pred;        // the explicit predictor (initial guess, error estimate)
  Eigen::VectorXd force, rhs, delta;
  Eigen::VectorXd x_trial, v_trial, rhs_trial;  // the line search's trial point
  Eigen::VectorXd x_prev, v_prev;               // BDF2: the state one step back (t_prev)
  Eigen::VectorXd x_n;  // the state the history belongs to (checked each step)
  // L-BFGS on top of an old factorization (secant_history.hpp): the pairs of this
  // attempt since its last factorization, and their scratch.
  SecantHistory secants;
  bool secants_applied = false;  // some solve of the attempt used a pair
  Eigen::VectorXd secant_s, secant_y, secant_work;
  double t_prev = 0.0;
  double t_n = -1.0;             // time of x_n; < 0: no history
  bool has_previous = false;     // x_prev, v_prev, t_prev hold the step before t_n
  bool history_at_rest = false;  // ... and are x_n at rest (Integrator::begin_at_rest)
  double h_last = 0.0;           // the last accepted step
  // Factorization reuse (the rule in implicit_step.cpp).
  bool factor_valid = false;
  bool factor_static = false;  // the factorization is the static solve's K + mu M
  // The static solve's trust-region radius in the preconditioner's norm, sqrt(J),
  // carried from frame to frame (0: none yet; each frame widens it to its first step).
  double static_radius = 0.0;
  double gamma_factored = 0.0;
  double eta = 1.0;           // Hairer's convergence-rate memory, theta / (1 - theta)
  double theta_new = 0.1;     // the first contraction rate of the last new matrix
  double omega2_bound = 0.0;  // Gershgorin's omega_max^2, 1/s^2 (the static solve's mu scale)
  // The static solve's start: the last solve's skin carried to the new pose.
  AnchorTransport transport;
  AllBodyKinematics bodies_static;  // the poses of the last static solve
  double t_static = 0.0;            // ... and its time, s
  // The solve before it, for the extrapolated start: its equilibrium, poses and time.
  Eigen::VectorXd x_static_prev;
  AllBodyKinematics bodies_static_prev;
  double t_static_prev = 0.0;
  bool static_prev_valid = false;
  AllBodyKinematics bodies_n, bodies_prev;  // poses at t_n, t_prev (the predictor)
  bool bodies_static_valid = false;
};

}  // namespace jawsim
