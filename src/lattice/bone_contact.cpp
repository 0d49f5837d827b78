#include "jawsim/lattice/bone_contact.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>

namespace jawsim {

double ConvexPiece::depth(const Vec3& p_B, int& plane) const {
  double worst = -std::numeric_limits<double>::infinity();  // max_k (n_k . p - d_k)
  plane = -1;
  for (std::size_t k = 0; k < n_B.size(); ++k) {
    const double s = n_B[k].dot(p_B) - d_m[k];
    if (s > worst) {
      worst = s;
      plane = static_cast<int>(k);
    }
  }
  return -worst;
}

double ConvexPiece::rounded_depth(const Vec3& p_B, double round_m, Vec3& m_B,
                                  Eigen::Matrix3d* H_B) const {
  int k_star = -1;
  const double delta = depth(p_B, k_star);
  if (delta <= 0.0) return delta;  // delta_r <= delta: no contact either way
  if (round_m <= 0.0) {
    m_B = n_B[k_star];
    if (H_B) H_B->setZero();
    return delta;
  }
  // Soft maximum about the exact one, g = -delta: log sum_k exp(s_k / r) =
  // g / r + log sum_k exp((s_k - g) / r), each term in (0, 1]. Planes more than 40 r
  // below the maximum add under exp(-40) = 4e-18 and are skipped.
  const double g = -delta, cutoff = g - 40.0 * round_m;
  double sum_w = 0.0;
  Vec3 sum_wn = Vec3::Zero();
  Eigen::Matrix3d sum_wnn = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < n_B.size(); ++k) {
    const double s = n_B[k].dot(p_B) - d_m[k];
    if (s < cutoff) continue;
    const double w = std::exp((s - g) / round_m);
    sum_w += w;
    sum_wn += w * n_B[k];
    if (H_B) sum_wnn.noalias() += w * n_B[k] * n_B[k].transpose();
  }
  const double delta_r = -(g + round_m * std::log(sum_w));
  if (delta_r <= 0.0) return delta_r;
  m_B = sum_wn / sum_w;
  if (H_B) *H_B = (sum_wnn / sum_w - m_B * m_B.transpose()) / round_m;
  return delta_r;
}

bool ConvexPiece::operator==(const ConvexPiece& o) const {
  return body == o.body && n_B == o.n_B && d_m == o.d_m && box_min_B == o.box_min_B &&
         box_max_B == o.box_max_B;
}

bool BoneContact::operator==(const BoneContact& o) const {
  return ks_N_m == o.ks_N_m && smooth_m == o.smooth_m && round_m == o.round_m &&
         pieces == o.pieces && nodes == o.nodes && piece_start == o.piece_start &&
         piece_index == o.piece_index && excluded_at_rest == o.excluded_at_rest;
}

// The penalty's profile in the depth delta > 0, with s = smooth_m (header):
//   E = k delta^3 / (6 s)                 for delta < s,
//   E = k (delta^2 / 2 - s delta / 2 + s^2 / 6)   beyond;
// its derivatives are the force magnitude and the stiffness below, both continuous at s.
double BoneContact::energy(double delta) const {
  const double k = ks_N_m, sm = smooth_m;
  if (delta < sm) return k * delta * delta * delta / (6.0 * sm);
  return k * (0.5 * delta * delta - 0.5 * sm * delta + sm * sm / 6.0);
}
double BoneContact::force(double delta) const {
  const double sm = smooth_m;
  return delta < sm ? ks_N_m * delta * delta / (2.0 * sm) : ks_N_m * (delta - 0.5 * sm);
}
double BoneContact::stiffness(double delta) const {
  return delta < smooth_m ? ks_N_m * delta / smooth_m : ks_N_m;
}

namespace {

// The nearest positive semi-definite matrix to the symmetric A (Frobenius norm): its
// negative eigenvalues set to 0. A with no negative eigenvalue comes back as it is.
Eigen::Matrix3d positive_part(const Eigen::Matrix3d& A) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(A);
  const Vec3 lambda = eig.eigenvalues();
  if (lambda.minCoeff() >= 0.0) return A;
  const Eigen::Matrix3d& V = eig.eigenvectors();
  return V * lambda.cwiseMax(0.0).asDiagonal() * V.transpose();
}

// Squared distance from p to the box [lo, hi] (0 inside).
double box_distance2(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  return (p.cwiseMax(lo).cwiseMin(hi) - p).squaredNorm();
}

bool in_box(const Vec3& p, const ConvexPiece& c) {
  return (p.array() > c.box_min_B.array()).all() && (p.array() < c.box_max_B.array()).all();
}

// Calls f(delta, n_W, H_W) for every piece node i is inside, at its position x_W: the
// rounded depth, the outward direction R m_B and, with_curvature, R H_B R^T (header;
// else H_W is left zero).
template <class F>
void for_each_contact(const BoneContact& contact, const AllBodyKinematics& bodies, int i,
                      const double* x, bool with_curvature, F&& f) {
  if (contact.piece_start.empty()) return;
  const Eigen::Map<const Vec3> x_W(x + 3 * i);
  Vec3 m_B;
  Eigen::Matrix3d H_B, H_W = Eigen::Matrix3d::Zero();
  for (int e = contact.piece_start[i]; e < contact.piece_start[i + 1]; ++e) {
    const ConvexPiece& piece = contact.pieces[contact.piece_index[e]];
    const BodyKinematics& b = bodies[static_cast<int>(piece.body)];
    const Eigen::Matrix3d& R_WB = b.X_WB.linear();
    const Vec3 p_B = R_WB.transpose() * (x_W - b.X_WB.translation());
    if (!in_box(p_B, piece)) continue;  // the box contains the piece: outside it, no contact
    const double delta =
        piece.rounded_depth(p_B, contact.round_m, m_B, with_curvature ? &H_B : nullptr);
    if (delta <= 0.0) continue;
    if (with_curvature) H_W.noalias() = R_WB * H_B * R_WB.transpose();
    f(delta, Vec3(R_WB * m_B), H_W);
  }
}

// Calls f(delta) for every (node, piece) contact of the contact's nodes.
template <class F>
void for_each_node_contact(const BoneContact& contact, const AllBodyKinematics& bodies,
                           const double* x, F&& f) {
  for (int i : contact.nodes) {
    for_each_contact(contact, bodies, i, x, false,
                     [&](double delta, const Vec3&, const Eigen::Matrix3d&) { f(delta); });
  }
}

}  // namespace

BoneContact make_bone_contact(std::vector<ConvexPiece> pieces, const Eigen::VectorXd& x0,
                              double ks_N_m, double reach_m, double smooth_m, double round_m) {
  BoneContact c;
  c.ks_N_m = ks_N_m;
  c.smooth_m = smooth_m;
  c.round_m = round_m;
  c.pieces = std::move(pieces);
  const int n = static_cast<int>(x0.size() / 3);
  c.piece_start.assign(n + 1, 0);
  for (int i = 0; i < n; ++i) {
    const Vec3 p = x0.segment<3>(3 * i);  // body frames coincide with W at t = 0
    bool tested = false;
    for (std::size_t k = 0; k < c.pieces.size(); ++k) {
      const ConvexPiece& piece = c.pieces[k];
      if (box_distance2(p, piece.box_min_B, piece.box_max_B) > reach_m * reach_m) continue;
      Vec3 m_B;  // inside as the force sees it: the rounded depth (below the exact one)
      if (piece.rounded_depth(p, round_m, m_B) > 0.0) {
        ++c.excluded_at_rest;
        continue;
      }
      c.piece_index.push_back(static_cast<int>(k));
      tested = true;
    }
    c.piece_start[i + 1] = static_cast<int>(c.piece_index.size());
    if (tested) c.nodes.push_back(i);
  }
  if (c.nodes.empty()) c.piece_start.clear();
  return c;
}

void add_bone_contact_force(const BoneContact& contact, const AllBodyKinematics& bodies, int i,
                            const double* x, double* f) {
  for_each_contact(contact, bodies, i, x, false,
                   [&](double delta, const Vec3& n_W, const Eigen::Matrix3d&) {
                     const double magnitude = contact.force(delta);
                     for (int d = 0; d < 3; ++d) f[3 * i + d] += magnitude * n_W[d];
                   });
}

void add_bone_contact_forces(const BoneContact& contact, const AllBodyKinematics& bodies,
                             const double* x, double* f) {
  for (int i : contact.nodes) add_bone_contact_force(contact, bodies, i, x, f);
}

bool bone_contact_stiffness(const BoneContact& contact, const AllBodyKinematics& bodies, int i,
                            const double* x, Eigen::Matrix3d& K) {
  bool active = false;
  for_each_contact(contact, bodies, i, x, contact.round_m > 0.0,
                   [&](double delta, const Vec3& n_W, const Eigen::Matrix3d& H_W) {
                     if (!active) K.setZero();
                     const Eigen::Matrix3d block = contact.stiffness(delta) * n_W * n_W.transpose();
                     if (contact.round_m > 0.0)  // with H_W = 0 the block is already PSD
                       K.noalias() += positive_part(block - contact.force(delta) * H_W);
                     else
                       K.noalias() += block;
                     active = true;
                   });
  return active;
}

double bone_contact_energy(const BoneContact& contact, const AllBodyKinematics& bodies,
                           const double* x) {
  double e = 0.0;
  for_each_node_contact(contact, bodies, x, [&](double delta) { e += contact.energy(delta); });
  return e;
}

double bone_contact_max_depth(const BoneContact& contact, const AllBodyKinematics& bodies,
                              const double* x) {
  double deepest = 0.0;
  for_each_node_contact(contact, bodies, x,
                        [&](double delta) { deepest = std::max(deepest, delta); });
  return deepest;
}

}  // namespace jawsim
