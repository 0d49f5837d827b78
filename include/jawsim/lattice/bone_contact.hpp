#pragma once
/// \file bone_contact.hpp
/// Penalty contact of skin nodes against bone: the skin slides over the bone instead of
/// being passed through (the submental skin under the mandible's lower border, the
/// skin behind the angles of the jaw on the closed head).
///
/// Geometry. The bone is given, in the frame B of the body that carries it, as convex
/// pieces, each an intersection of half-spaces n_k . p_B <= d_k (unit outward n_k). For
/// a point inside a piece the depth
///   delta(p) = -max_k (n_k . p_B - d_k)  (> 0 inside)
/// is the exact distance to the piece's boundary: the ball of radius min_k (d_k - n_k . p)
/// lies inside every half-space, and the nearest plane is reached within that distance.
/// Why half-space sets rather than a signed distance grid: the depth is exact where the
/// force acts (inside), costs one dot product per plane with no interpolation or grid
/// memory, its gradient -n_k is constant on each face region (so the Jacobian below is
/// the exact one there, not a finite difference of a sampled field), and the pieces move
/// rigidly with their body at no cost (a node is taken into B, p_B = R_WB^T (x - o_WB)).
/// The bone is not convex; a decomposition into pieces along its arch
/// (convex_pieces.hpp) follows its convex parts (the lower border, the chin, the outer
/// faces of the body and the rami) and fills its concave spots (the sigmoid notch, the
/// lingual side of the arch).
///
/// Force (per node and piece, while delta > 0):
///   f = F(delta) n_W,   n_W = R_WB n_k*,   k* = argmax_k (n_k . p_B - d_k),
/// the gradient of an energy E(delta) (d delta / dx = -n_W), with F = k_c delta beyond
/// a smoothing depth s and F = k_c delta^2 / (2 s) below it (then k_c (delta - s/2)
/// beyond, so F and its slope are continuous): a plain penalty's stiffness jumps from 0
/// to k_c as a node touches, and Newton's iteration then cycles between "in" and "out"
/// (measured on the head: BDF2 at 1/60 s stopped at 8 deg of opening with s = 0 and a
/// 3 mm margin). Its Jacobian -df/dx = F'(delta) n_W n_W^T is exact within a face
/// region (the kink where the nearest face changes has measure zero), symmetric
/// positive semi-definite, and lies on the node's own 3x3 diagonal block: the Newton
/// matrix keeps its pattern and stays positive definite, so backward Euler and BDF2
/// keep working. No damping: the skin's dashpots and node damping act on the contact
/// as on everything else. A node resting on bone under a load L sinks to
/// delta = L / k_c + s / 2 (for L >= k_c s / 2).
///
/// Rounded edges. The nearest plane k* jumps where a node crosses from one face region
/// to the next (a k-DOP's neighbouring normals are about 18 deg apart), and with it the
/// force's direction: the force is continuous in magnitude but not in direction, and
/// Newton's iteration stalls on such kinks (measured on the head: 93 factorizations in
/// chew.json's 96 steps against 30 without contact; rest mode left 4 of eat.json's 91
/// frames unconverged). With a rounding length r > 0 the max over the planes is replaced
/// by its log-sum-exp (a soft maximum),
///   delta_r(p) = -r log sum_k exp(s_k / r),   s_k = n_k . p_B - d_k,
/// which is smooth (C-infinity), lies below the exact depth by at most r log K (r log 2
/// on an edge, r log 3 at a corner, nothing inside a face region farther than a few r
/// from its edges), and tends to delta as r -> 0: the piece's edges and corners are
/// rounded over about r. Its gradient is d delta_r / dp_B = -m_B with m_B = sum_k w_k n_k,
/// w = softmax(s / r) (|m_B| <= 1, turning continuously from one face's normal to the
/// next's), and its Hessian -H_B with H_B = (sum_k w_k n_k n_k^T - m_B m_B^T) / r,
/// positive semi-definite (a covariance of the normals). Then
///   f = F(delta_r) n_W,  n_W = R_WB m_B,
///   -df/dx = F'(delta_r) n_W n_W^T - F(delta_r) R_WB H_B R_WB^T,
/// the energy's exact Hessian. Its second term is negative semi-definite: sliding round
/// a convex corner lowers the depth. Newton needs a positive semi-definite block, so the
/// 3x3 is projected onto the positive semi-definite cone (its negative eigenvalues set to
/// 0; the projected-Newton rule of Teran et al., SCA 2005): exact wherever the block is
/// already positive semi-definite, the nearest such matrix elsewhere. r = 0 gives the
/// exact nearest plane (the formulas above with one weight at 1 and H_B = 0).
/// Measured: eat.json 126 -> 75 factorizations at r = 1 mm; chew.json on the head 58 ->
/// 12. On the curved bone many of a k-DOP's planes lie within a few r of the nearest,
/// so the rounded piece shrinks by a few r and the margin has to grow with it: at
/// r = 2 mm (2 mm margin) the pieces no longer held the skin out of the mandible.
///
/// Cost. Only nodes that can reach the bone are tested (decided once, from the rest
/// state: within reach_m of a piece's box), and per node and piece a box reject in B
/// comes first. Every piece has the six axis directions among its planes, so the box
/// [-d_-x, d_+x] x ... contains it exactly. Nothing here allocates after building.

#include "jawsim/lattice/body.hpp"

#include <Eigen/Core>

#include <vector>

namespace jawsim {

/// One convex piece of bone: n_B[k] . p_B <= d_m[k] for every k, in body frame B.
struct ConvexPiece {
  BodyId body = BodyId::kMandible;
  std::vector<Vec3> n_B;          ///< unit outward normals, body frame
  std::vector<double> d_m;        ///< plane offsets, m (the margin already added)
  Vec3 box_min_B = Vec3::Zero();  ///< a box in B containing the piece, m
  Vec3 box_max_B = Vec3::Zero();

  /// delta above (> 0 inside, m) and the plane k* that gives it.
  double depth(const Vec3& p_B, int& plane) const;
  /// delta_r above for rounding length round_m >= 0 (m; 0: the exact depth), with m_B,
  /// the unit-or-shorter outward direction -d delta_r / dp_B, and, when H_B is given,
  /// -d^2 delta_r / dp_B^2 (positive semi-definite; 0 when round_m = 0; only the
  /// stiffness needs it, so forces and energies skip its outer products). Evaluates the
  /// soft maximum only where the exact depth is positive (delta_r <= delta), and returns
  /// that (<= 0) otherwise with m_B and H_B untouched.
  double rounded_depth(const Vec3& p_B, double round_m, Vec3& m_B,
                       Eigen::Matrix3d* H_B = nullptr) const;
  bool operator==(const ConvexPiece& o) const;
};

/// The skin's contact with bone: pieces and which nodes are tested against which.
/// Empty (no pieces, no nodes): off, and nothing is evaluated.
struct BoneContact {
  double ks_N_m = 0.0;    ///< k_c, N/m, > 0 when on
  double smooth_m = 0.0;  ///< s: depth over which the stiffness rises to k_c, m, >= 0
  double round_m = 0.0;   ///< r: length over which the pieces' edges are rounded, m, >= 0
  std::vector<ConvexPiece> pieces;
  /// The nodes that can reach some piece, ascending.
  std::vector<int> nodes;
  /// Per node i of the lattice, the pieces it is tested against:
  /// piece_index[piece_start[i] .. piece_start[i+1]); piece_start is empty when off.
  std::vector<int> piece_start, piece_index;
  /// (node, piece) pairs left out because the node lies inside the piece at rest (it
  /// would be pushed at t = 0); the scene loader reports them.
  int excluded_at_rest = 0;

  bool empty() const { return nodes.empty(); }
  /// E(delta), F(delta) = E'(delta) and F'(delta) above, for delta > 0.
  double energy(double delta) const;
  double force(double delta) const;
  double stiffness(double delta) const;
  bool operator==(const BoneContact& o) const;
};

/// The contact of `pieces` with the nodes at rest positions x0 (3n, world = body frames
/// at t = 0): node i is tested against piece p when it lies within reach_m of p's box
/// and not inside p, i.e. where its rounded depth is not positive (those pairs are
/// counted in excluded_at_rest).
/// ks_N_m > 0, reach_m >= 0, smooth_m >= 0, round_m >= 0.
BoneContact make_bone_contact(std::vector<ConvexPiece> pieces, const Eigen::VectorXd& x0,
                              double ks_N_m, double reach_m, double smooth_m = 0.0,
                              double round_m = 0.0);

/// Adds the contact force on node i (x: 3n positions, f: 3n forces) from every piece
/// it is tested against. No allocation.
void add_bone_contact_force(const BoneContact& contact, const AllBodyKinematics& bodies, int i,
                            const double* x, double* f);
/// The same for every tested node.
void add_bone_contact_forces(const BoneContact& contact, const AllBodyKinematics& bodies,
                             const double* x, double* f);
/// -df/dx of node i's contact force: over its active contacts, the sum of the blocks
/// above (F'(delta) n_W n_W^T when round_m = 0), each projected positive semi-definite.
/// Returns false (K untouched) when none is active.
bool bone_contact_stiffness(const BoneContact& contact, const AllBodyKinematics& bodies, int i,
                            const double* x, Eigen::Matrix3d& K);
/// Sum of E(delta) over the active contacts, J.
double bone_contact_energy(const BoneContact& contact, const AllBodyKinematics& bodies,
                           const double* x);
/// Deepest penetration over all tested nodes, m (0 when none is inside).
double bone_contact_max_depth(const BoneContact& contact, const AllBodyKinematics& bodies,
                              const double* x);

}  // namespace jawsim
