#pragma once
/// \file newton_matrix.hpp
/// The Newton matrix of the implicit methods and of the static solve,
///   A = c_M M + c_D D + c_K K,
/// with M the lumped masses, D = -df/dv (spring and anchor dashpots, node damping) and
/// K = -df/dx (springs and anchors, without the dashpot position term; clamped at
/// compression by default, StiffnessMode::kNewton, so A is symmetric positive
/// semi-definite, definite when c_M > 0; set_clamp(false) gives the exact elastic K).
/// Backward Euler uses (1, h, h^2), BDF2 (1, beta h, (beta h)^2), the static solve
/// (0, 0, 1).
///
/// The sparsity pattern (3x3 blocks on the diagonal and on every node pair joined by a
/// spring) never changes: it is built once, in a fill-reducing node order (AMD on the
/// node graph, so each node's three unknowns stay together), as the upper triangle of
/// a compressed-column matrix. Assembly writes values into precomputed slots (kCg: into
/// 3x3 blocks laid out on the same pattern, below); the
/// factorization's symbolic analysis is done once. Assembling, refactoring and solving
/// allocate nothing afterwards (for the LDLT solver up to Eigen's stack limit of
/// 16384 unknowns, past which its factorization takes one scratch buffer per call).
///
/// Linear solvers (LinearSolverKind):
/// - kLdlt: Eigen's SimplicialLDLT (sparse direct, exact up to round-off).
/// - kCholmod: CHOLMOD's Cholesky (SuiteSparse; its own fill-reducing order on top of
///   ours, supernodal on BLAS when the factor is dense enough to profit).
/// - kCg: conjugate gradients with a 3x3 block-Jacobi preconditioner, warm-started from
///   the previous solution, to a relative residual of cg_tolerance; "factorizing" only
///   inverts the diagonal blocks.

#include "jawsim/lattice/body.hpp"
#include "jawsim/lattice/skin_model.hpp"
#include "jawsim/lattice/spring_jacobian.hpp"
#include "jawsim/lattice/trust_region_cg.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace jawsim {

class CholmodFactor;

/// How A y = b is solved. kAuto is a request, not a solver: resolve_linear_solver turns
/// it into kCholmod or kCg before a matrix is made.
enum class LinearSolverKind { kLdlt, kCholmod, kCg, kAuto };

const char* linear_solver_name(LinearSolverKind kind);  ///< "ldlt", "cholmod", "cg", "auto"
std::optional<LinearSolverKind> linear_solver_from_name(const std::string& name);

/// kAuto's choice on a lattice of `node_count` nodes: CHOLMOD up to kAutoCgNodes nodes and
/// for lattices solved for their static equilibrium at every frame (rest mode: its K has
/// no mass term and is indefinite where the skin buckles, where block Jacobi's CG
/// iterations grow without bound, while the static solve's trust-region CG on a
/// factorization takes a few; solve_static), else
/// CG. Measured on chew.json (BDF2 at 1/30 s, 3.2 s, whole run, CPU, session 17, with
/// CG's block products and error stop; README, *Linear solver*): CHOLMOD is faster on
/// chew.json's own head_coarse (1512 nodes: 0.22 against 0.31 s) and CG from the default
/// face on (3095 nodes: 0.85 against 0.99 s; head, 5483: 1.9 s on CG against 4.4 s on
/// CHOLMOD in session 16): CHOLMOD's old factorizations stop converging on the finer
/// lattices' light nodes and it refactors at nearly every step (107 factorizations in 96
/// steps on head, 4 on head_coarse), while CG's exact Newton takes 1.1-1.5 iterations a
/// step. The threshold sits between the two bundled sizes either side of the crossing
/// (their geometric mean). Any other request is returned as it is.
inline constexpr int kAutoCgNodes = 2200;
LinearSolverKind resolve_linear_solver(LinearSolverKind requested, int node_count,
                                       bool static_every_frame);

class NewtonMatrix {
 public:
  using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

  /// Builds the pattern and analyses it. The model must outlive the matrix.
  NewtonMatrix(const SkinModel& model, LinearSolverKind kind);
  ~NewtonMatrix();
  NewtonMatrix(const NewtonMatrix&) = delete;
  NewtonMatrix& operator=(const NewtonMatrix&) = delete;

  /// Fills A = c_M M + c_D D + c_K K at positions x (3n, node order), the anchor points
  /// placed by `bodies`. v (3n) is not read: with the dashpots' position term dropped,
  /// no term of A depends on the velocities.
  void assemble(const AllBodyKinematics& bodies, const double* x, const double* v, double c_M,
                double c_D, double c_K);
  /// Factorizes the assembled A (kCg: its block-Jacobi preconditioner). False when A
  /// is not positive definite.
  bool factorize();
  /// Solves A y = b (node order) with the last factorization. False when the solver
  /// failed (kCg: no convergence within its iteration limit).
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& y);

  /// Steihaug's truncated CG (trust_region_cg.hpp): the step p (node order) that
  /// approximately minimizes 1/2 p^T A p - b . p within |p|_P <= radius, A the assembled
  /// matrix (which may be indefinite), P the last factorized one (kCg: its block-Jacobi
  /// preconditioner). With b = f and A = K it is a trust-region Newton step on the
  /// potential energy. Allocates nothing.
  TrustRegionStep minimize_in_trust_region(const Eigen::VectorXd& b,
                                           const TrustRegionRequest& request, Eigen::VectorXd& p);

  /// y = A x, both in node order (allocates nothing but is not for stepping: it
  /// permutes through the solver's buffers).
  void multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y);
  /// A as a dense matrix in node order (tests; allocates).
  Eigen::MatrixXd dense() const;
  /// Off: K is the exact elastic derivative (compressed springs keep their negative
  /// transverse stiffness; the dashpot position term stays dropped, so A stays
  /// symmetric but may be indefinite; tests compare it with finite differences). On (the
  /// default, and what the dynamic steps always assemble: the exact matrix changes too
  /// much from step to step for its factorization to be reused, implicit_step.cpp; the
  /// static solve tries the exact one where the clamped one converges slowly): the
  /// clamped, positive semi-definite K.
  void set_clamp(bool clamp) { mode_ = clamp ? StiffnessMode::kNewton : StiffnessMode::kExact; }
  /// True when assembly gives the exact elastic K (set_clamp(false)).
  bool exact() const { return mode_ == StiffnessMode::kExact; }
  LinearSolverKind kind() const { return kind_; }
  int unknowns() const { return 3 * model_.node_count(); }
  long long nonzeros() const { return A_.nonZeros(); }
  /// Entries of the Cholesky factor L (0 for kCg; after the first factorize()).
  long long factor_nonzeros() const;
  /// Allocations made so far by the C solver library (CHOLMOD's allocator, which
  /// operator new does not see), for the no-allocation tests.
  static long long library_allocations();
  /// CG iterations of the last solve (0 for the direct solvers).
  int last_cg_iterations() const { return cg_iterations_; }

  /// Relative residual |b - A y| / |b| at which CG stops, in (0, 1): tests ask 1e-10;
  /// Newton's steps need far less (the integrator sets IntegratorConfig::cg_tolerance).
  void set_cg_tolerance(double tolerance) { cg_tolerance_ = tolerance; }
  static constexpr double kCgTolerance = 1e-10;
  static constexpr double kCgErrorOfSolution = 0.1;
  /// CG also stops when its estimated remaining error, RMS over nodes in y's units, is
  /// at most `rms` and at most kCgErrorOfSolution times the solution's own RMS (0, the
  /// default: off). The estimate is the geometric tail of the updates still to come,
  /// u_k rho / (1 - rho), with u_k = |alpha_k p_k|_RMS and rho the slowest ratio of
  /// consecutive updates over the last 8 (at most 0.99): the same kind of estimate as
  /// Newton's own test (eta |dx|), made cautious because CG's early updates shrink fast
  /// while the smooth error they have not reached yet remains. The implicit steps set
  /// `rms` to a tenth of their Newton tolerance: a solve more exact than that buys
  /// nothing the Newton test would see. The relative bound keeps an inexact
  /// solve from slowing Newton's contraction where the increments are near the tolerance
  /// (an inexact Newton method's forcing term): without it, eat.json on CG stopped
  /// converging at t = 2.03 s, where the skin buckles as the mouth closes.
  void set_cg_error_stop(double rms) { cg_error_stop_ = rms; }

 private:
  class Ldlt;
  std::unique_ptr<CholmodFactor> cholmod_;
  int slot(int row, int col) const;
  Eigen::Matrix3d block(const Eigen::Vector3d& l, double rest_m, double ks, double kd, double c_D,
                        double c_K) const;
  void build_pattern();
  void multiply_permuted(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
  template <typename AddDiag, typename AddSpring>
  void walk_terms(const AllBodyKinematics& bodies, const double* x, double c_M, double c_D,
                  double c_K, AddDiag add_diag, AddSpring add_spring) const;
  void multiply_blocks(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
  void multiply_any_permuted(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
  bool apply_factor_permuted(const Eigen::VectorXd& in, Eigen::VectorXd& out);
  void apply_block_jacobi(const Eigen::VectorXd& in, Eigen::VectorXd& out) const;
  bool solve_cg();

  const SkinModel& model_;
  LinearSolverKind kind_;
  StiffnessMode mode_ = StiffnessMode::kNewton;
  std::vector<int> perm_;         // node -> position in the fill-reducing order
  SparseMatrix A_;                // upper triangle, permuted order
  std::vector<int> diag_slot_;    // node i, entry (r, c), r <= c: 9 i + 3 r + c
  std::vector<int> spring_slot_;  // spring s, entry (r, c) of the a-b block: 9 s + 3 r + c
  std::unique_ptr<Ldlt> ldlt_;
  std::vector<Eigen::Matrix3d> block_inverse_;  // kCg preconditioner, permuted order
  // kCg: A as 3x3 blocks, assembled straight into them (A_ keeps only the pattern):
  // a block product reads each block once and runs as fixed-size 3x3 kernels (the scalar
  // upper-triangle product, one indirect load and a conditional scatter per entry, was
  // 65 % of chew.json's CPU on face_fine, and its assembly through scattered slots 20 %).
  // Block column j (permuted order) holds the blocks (k, j), k < j, of its earlier
  // neighbours: upper_row_[b] = k for b in [upper_start_[j], upper_start_[j + 1]), each
  // block's 9 values column-major in upper_value_ from 9 b; diag_value_ the full
  // symmetric diagonal blocks, 9 per node; spring_block_[s] spring s's block.
  std::vector<int> upper_start_, upper_row_, spring_block_;
  std::vector<double> upper_value_, diag_value_;
  Eigen::VectorXd b_p_, y_p_;      // permuted right side and solution
  Eigen::VectorXd r_, z_, p_, q_;  // CG scratch (and the trust-region CG's)
  Eigen::VectorXd a_y_;            // the trust-region CG's A y_p_
  int cg_iterations_ = 0;
  double cg_tolerance_ = kCgTolerance;
  double cg_error_stop_ = 0.0;
};

}  // namespace jawsim
