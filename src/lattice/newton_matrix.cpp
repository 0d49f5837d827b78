#include "jawsim/lattice/newton_matrix.hpp"

#include "cholmod_factor.hpp"

#include <Eigen/OrderingMethods>

#include <algorithm>
#include <cmath>

namespace jawsim {

// SimplicialLDLT whose numeric factorization can be redone on a matrix of the analysed
// pattern without the copy Eigen's factorize() makes: the matrix is already in the
// fill-reducing order and upper-stored, which is what the factorization reads.
class NewtonMatrix::Ldlt final
    : public Eigen::SimplicialLDLT<NewtonMatrix::SparseMatrix, Eigen::Upper,
                                   Eigen::NaturalOrdering<int>> {
 public:
  bool refactor(const NewtonMatrix::SparseMatrix& a) {
    this->template factorize_preordered<true>(a);
    return this->info() == Eigen::Success && this->m_diag.size() > 0 &&
           this->m_diag.minCoeff() > 0.0;
  }
};

const char* linear_solver_name(LinearSolverKind kind) {
  switch (kind) {
    case LinearSolverKind::kLdlt: return "ldlt";
    case LinearSolverKind::kCholmod: return "cholmod";
    case LinearSolverKind::kCg: return "cg";
    case LinearSolverKind::kAuto: return "auto";
  }
  return "?";
}

std::optional<LinearSolverKind> linear_solver_from_name(const std::string& name) {
  for (LinearSolverKind k : {LinearSolverKind::kLdlt, LinearSolverKind::kCholmod,
                             LinearSolverKind::kCg, LinearSolverKind::kAuto}) {
    if (name == linear_solver_name(k)) return k;
  }
  return std::nullopt;
}

LinearSolverKind resolve_linear_solver(LinearSolverKind requested, int node_count,
                                       bool static_every_frame) {
  if (requested != LinearSolverKind::kAuto) return requested;
  if (static_every_frame || node_count <= kAutoCgNodes) return LinearSolverKind::kCholmod;
  return LinearSolverKind::kCg;
}

NewtonMatrix::NewtonMatrix(const SkinModel& model, LinearSolverKind kind)
    : model_(model), kind_(resolve_linear_solver(kind, model.node_count(), false)) {
  build_pattern();
  const int n3 = unknowns();
  for (Eigen::VectorXd* v : {&b_p_, &y_p_, &r_, &z_, &p_, &q_, &a_y_})
    *v = Eigen::VectorXd::Zero(n3);
  if (kind_ == LinearSolverKind::kLdlt) {
    ldlt_ = std::make_unique<Ldlt>();
    ldlt_->analyzePattern(A_);
  } else if (kind_ == LinearSolverKind::kCholmod) {
    cholmod_ = std::make_unique<CholmodFactor>(A_, /*given_order=*/true);
  } else {
    block_inverse_.assign(model.node_count(), Eigen::Matrix3d::Identity());
    // The block pattern: A_'s column 3 j holds 3 rows per earlier neighbour block, then
    // its own diagonal entry.
    const int n = model.node_count();
    const int* outer = A_.outerIndexPtr();
    const int* inner = A_.innerIndexPtr();
    upper_start_.assign(n + 1, 0);
    for (int j = 0; j < n; ++j)
      upper_start_[j + 1] = upper_start_[j] + (outer[3 * j + 1] - outer[3 * j] - 1) / 3;
    upper_row_.resize(upper_start_[n]);
    for (int j = 0; j < n; ++j)
      for (int b = upper_start_[j]; b < upper_start_[j + 1]; ++b)
        upper_row_[b] = inner[outer[3 * j] + 3 * (b - upper_start_[j])] / 3;
    upper_value_.assign(9 * static_cast<std::size_t>(upper_start_[n]), 0.0);
    diag_value_.assign(9 * static_cast<std::size_t>(n), 0.0);
    // Spring k's block: column max(pa, pb), row min(pa, pb) (two springs may share it).
    spring_block_.resize(model.springs.size());
    for (std::size_t k = 0; k < model.springs.size(); ++k) {
      const int pa = perm_[model.springs[k].a], pb = perm_[model.springs[k].b];
      const int col = std::max(pa, pb), row = std::min(pa, pb);
      const auto first = upper_row_.begin() + upper_start_[col];
      const auto last = upper_row_.begin() + upper_start_[col + 1];
      spring_block_[k] = static_cast<int>(std::lower_bound(first, last, row) - upper_row_.begin());
    }
  }
}

NewtonMatrix::~NewtonMatrix() = default;

namespace {

// Each node's neighbours over the springs, itself included, sorted and without repeats
// (two springs may join the same pair), as CSR: node i's are adj[start[i] .. start[i+1]).
struct NodeGraph {
  std::vector<int> start, adj;
};

NodeGraph node_graph(const SkinModel& model) {
  const int n = model.node_count();
  NodeGraph g;
  g.start.assign(n + 1, 0);
  for (int i = 0; i < n; ++i) ++g.start[i + 1];  // the node itself
  for (const Spring& s : model.springs) {
    ++g.start[s.a + 1];
    ++g.start[s.b + 1];
  }
  for (int i = 0; i < n; ++i) g.start[i + 1] += g.start[i];
  g.adj.resize(g.start[n]);
  std::vector<int> fill(g.start.begin(), g.start.end() - 1);
  for (int i = 0; i < n; ++i) g.adj[fill[i]++] = i;
  for (const Spring& s : model.springs) {
    g.adj[fill[s.a]++] = s.b;
    g.adj[fill[s.b]++] = s.a;
  }
  // Sort each list and squeeze out repeats, compacting in place.
  int out = 0;
  for (int i = 0; i < n; ++i) {
    const auto first = g.adj.begin() + g.start[i], last = g.adj.begin() + g.start[i + 1];
    std::sort(first, last);
    const auto unique_end = std::unique(first, last);
    g.start[i] = out;
    out = static_cast<int>(std::copy(first, unique_end, g.adj.begin() + out) - g.adj.begin());
  }
  g.start[n] = out;
  g.adj.resize(out);
  return g;
}

// A pattern matrix (values 1) from its columns' sorted row lists, built in place: no
// triplets, whose list, sort and copy cost the default face's set-up about 30 ms.
template <typename RowsOfColumn>
NewtonMatrix::SparseMatrix pattern_from_columns(int size, std::size_t nonzeros, RowsOfColumn rows) {
  NewtonMatrix::SparseMatrix m(size, size);
  m.resizeNonZeros(static_cast<Eigen::Index>(nonzeros));
  int* outer = m.outerIndexPtr();
  int* inner = m.innerIndexPtr();
  int k = 0;
  for (int c = 0; c < size; ++c) {
    outer[c] = k;
    rows(c, [&](int r) { inner[k++] = r; });
  }
  outer[size] = k;
  std::fill(m.valuePtr(), m.valuePtr() + k, 1.0);
  return m;
}

}  // namespace

// Node order on the node graph (one entry per spring), so that the permutation moves
// whole 3x3 blocks: CHOLMOD's nested dissection for CHOLMOD, which then keeps it
// (ordering the 3n unknowns itself took 19 of the default face's 53 ms of set-up, for
// the same separators), AMD for the others. A's pattern, the upper triangle in the
// permuted order, is written column by column from the node graph: node column j of
// the permuted order holds the 3x3 blocks of j's neighbours that come before it.
void NewtonMatrix::build_pattern() {
  const int n = model_.node_count();
  const NodeGraph g = node_graph(model_);
  std::vector<int> order(n);  // order[new] = old
  if (kind_ == LinearSolverKind::kCholmod) {
    const SparseMatrix upper = pattern_from_columns(n, g.adj.size(), [&](int j, auto emit) {
      for (int k = g.start[j]; k < g.start[j + 1] && g.adj[k] <= j; ++k) emit(g.adj[k]);
    });
    order = CholmodFactor::nested_dissection_order(upper);
  } else {
    const SparseMatrix graph = pattern_from_columns(n, g.adj.size(), [&](int j, auto emit) {
      for (int k = g.start[j]; k < g.start[j + 1]; ++k) emit(g.adj[k]);
    });
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> p_inv;
    Eigen::AMDOrdering<int> amd;
    amd(graph, p_inv);  // p_inv(new) = old, as SimplicialCholesky uses it
    for (int k = 0; k < n; ++k) order[k] = p_inv.indices()[k];
  }
  perm_.assign(n, 0);
  for (int k = 0; k < n; ++k) perm_[order[k]] = k;

  // Per permuted node column: its neighbours' positions before or at it, sorted.
  std::vector<int> start(n + 1, 0), before;
  before.reserve(g.adj.size());
  for (int pj = 0; pj < n; ++pj) {
    const int j = order[pj];
    start[pj] = static_cast<int>(before.size());
    for (int k = g.start[j]; k < g.start[j + 1]; ++k) {
      const int pk = perm_[g.adj[k]];
      if (pk <= pj) before.push_back(pk);
    }
    std::sort(before.begin() + start[pj], before.end());
  }
  start[n] = static_cast<int>(before.size());
  // Column 3 pj + c: 3 rows per earlier neighbour block, rows 3 pj .. 3 pj + c of its own.
  const std::size_t entries = 9 * (before.size() - n) + 6 * n;
  A_ = pattern_from_columns(3 * n, entries, [&](int col, auto emit) {
    const int pj = col / 3, c = col % 3;
    for (int k = start[pj]; k < start[pj + 1]; ++k) {
      const int pk = before[k];
      const int rows = pk < pj ? 3 : c + 1;
      for (int r = 0; r < rows; ++r) emit(3 * pk + r);
    }
  });
  std::fill(A_.valuePtr(), A_.valuePtr() + A_.nonZeros(), 0.0);
  if (kind_ == LinearSolverKind::kCg) return;  // CG assembles into its blocks, not into A_

  diag_slot_.assign(9 * n, -1);
  for (int i = 0; i < n; ++i) {
    for (int r = 0; r < 3; ++r)
      for (int c = r; c < 3; ++c)
        diag_slot_[9 * i + 3 * r + c] = slot(3 * perm_[i] + r, 3 * perm_[i] + c);
  }
  spring_slot_.assign(9 * model_.springs.size(), -1);
  for (std::size_t k = 0; k < model_.springs.size(); ++k) {
    const int pa = perm_[model_.springs[k].a], pb = perm_[model_.springs[k].b];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        const int row = 3 * pa + r, col = 3 * pb + c;
        spring_slot_[9 * k + 3 * r + c] = slot(std::min(row, col), std::max(row, col));
      }
  }
}

int NewtonMatrix::slot(int row, int col) const {
  const int* begin = A_.innerIndexPtr() + A_.outerIndexPtr()[col];
  const int* end = A_.innerIndexPtr() + A_.outerIndexPtr()[col + 1];
  const int* it = std::lower_bound(begin, end, row);
  return static_cast<int>(it - A_.innerIndexPtr());
}

// c_D D + c_K K of one spring or anchor along l (spring_jacobian.hpp's blocks, fused):
//   c_D kd u u^T + c_K ks (u u^T + t (I - u u^T)) = a I + b u u^T,
//   t = 1 - rest / |l| (clamped at 0 under compression unless set_clamp(false)),
//   a = c_K ks t, b = c_D kd + c_K ks (1 - t),
// without the dashpot's position term, so the block stays symmetric. A zero-length
// spring takes ks I (its exact stiffness when rest = 0). One square root and a rank-one
// update per term: the static solve assembles the exact K at every iteration, over
// head.glb's 69k anchors and its springs.
Eigen::Matrix3d NewtonMatrix::block(const Eigen::Vector3d& l, double rest_m, double ks, double kd,
                                    double c_D, double c_K) const {
  const double len = l.norm();
  if (!(len > 0.0)) return (c_K * ks) * Eigen::Matrix3d::Identity();
  const Eigen::Vector3d u = l / len;
  double t = 1.0 - rest_m / len;
  if (mode_ == StiffnessMode::kNewton) t = std::max(0.0, t);
  const double a = c_K * ks * t;
  const double b = c_D * kd + c_K * ks * (1.0 - t);
  Eigen::Matrix3d B = b * (u * u.transpose());
  B.diagonal().array() += a;
  return B;
}

// Walks every term of A = c_M M + c_D D + c_K K once, handing each node's diagonal
// block to add_diag(node, B) and each spring's off-diagonal block -B to
// add_spring(spring, B). The spring and anchor blocks are symmetric (the dashpot's
// position term is dropped), so a sink may store either triangle.
template <typename AddDiag, typename AddSpring>
void NewtonMatrix::walk_terms(const AllBodyKinematics& bodies, const double* x, double c_M,
                              double c_D, double c_K, AddDiag add_diag,
                              AddSpring add_spring) const {
  const int n = model_.node_count();
  const double c_node = c_D * model_.node_damping;
  for (int i = 0; i < n; ++i)
    add_diag(i, (c_M * model_.mass_kg[i] + c_node) * Eigen::Matrix3d::Identity());
  for (std::size_t k = 0; k < model_.springs.size(); ++k) {
    const Spring& sp = model_.springs[k];
    const Eigen::Map<const Eigen::Vector3d> xa(x + 3 * sp.a), xb(x + 3 * sp.b);
    const Eigen::Matrix3d B = block(xa - xb, sp.rest_m, sp.ks, sp.kd, c_D, c_K);
    add_diag(sp.a, B);
    add_diag(sp.b, B);
    add_spring(k, B);
  }
  // A node's anchors are consecutive in the face skins (one per blend frame of each
  // inner point, about 13 a node on head.glb): summed before their node's block takes
  // them (any order gives the same A).
  const std::vector<Anchor>& anchors = model_.anchors;
  for (std::size_t k = 0; k < anchors.size();) {
    const int node = anchors[k].node;
    const Eigen::Map<const Eigen::Vector3d> xn(x + 3 * node);
    Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
    for (; k < anchors.size() && anchors[k].node == node; ++k) {
      const Anchor& an = anchors[k];
      const Vec3 p_WQ = bodies[static_cast<int>(an.body)].point_position(an.p_BQ);
      sum += block(xn - p_WQ, an.rest_m, an.ks, an.kd, c_D, c_K);
    }
    add_diag(node, sum);
  }
  Eigen::Matrix3d K_contact;  // bone contact: k_c n n^T on the node's own block
  for (int i : model_.bone_contact.nodes)
    if (bone_contact_stiffness(model_.bone_contact, bodies, i, x, K_contact))
      add_diag(i, c_K * K_contact);
}

void NewtonMatrix::assemble(const AllBodyKinematics& bodies, const double* x,
                            const double* /*v: no term of A depends on it*/, double c_M, double c_D,
                            double c_K) {
  if (kind_ == LinearSolverKind::kCg) {  // straight into the blocks CG multiplies with
    std::fill(upper_value_.begin(), upper_value_.end(), 0.0);
    std::fill(diag_value_.begin(), diag_value_.end(), 0.0);
    walk_terms(
        bodies, x, c_M, c_D, c_K,
        [&](int i, const Eigen::Matrix3d& B) {
          double* d = &diag_value_[9 * static_cast<std::size_t>(perm_[i])];
          for (int e = 0; e < 9; ++e) d[e] += B.data()[e];
        },
        [&](std::size_t k, const Eigen::Matrix3d& B) {
          double* o = &upper_value_[9 * static_cast<std::size_t>(spring_block_[k])];
          for (int e = 0; e < 9; ++e) o[e] -= B.data()[e];
        });
    return;
  }
  double* a = A_.valuePtr();
  std::fill(a, a + A_.nonZeros(), 0.0);
  walk_terms(
      bodies, x, c_M, c_D, c_K,
      [&](int i, const Eigen::Matrix3d& B) {
        const int* s = &diag_slot_[9 * i];
        for (int r = 0; r < 3; ++r)
          for (int c = r; c < 3; ++c) a[s[3 * r + c]] += B(r, c);
      },
      [&](std::size_t k, const Eigen::Matrix3d& B) {
        const int* s = &spring_slot_[9 * k];
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) a[s[3 * r + c]] -= B(r, c);
      });
}

bool NewtonMatrix::factorize() {
  if (kind_ == LinearSolverKind::kLdlt) return ldlt_->refactor(A_);
  if (kind_ == LinearSolverKind::kCholmod) return cholmod_->refactor();
  // Block Jacobi: the inverse of each node's 3x3 diagonal block.
  const int n = model_.node_count();
  for (int p = 0; p < n; ++p) {
    const Eigen::Map<const Eigen::Matrix3d> B(&diag_value_[9 * static_cast<std::size_t>(p)]);
    Eigen::Matrix3d inv;
    bool invertible = false;
    double det = 0.0;
    B.computeInverseAndDetWithCheck(inv, det, invertible);
    if (!invertible || !(B(0, 0) > 0.0 && B(1, 1) > 0.0 && B(2, 2) > 0.0)) return false;
    block_inverse_[p] = inv;
  }
  return true;
}

// y = A x from the blocks: each upper block B = A(k, j) adds B x_j to y_k and B^T x_k
// to y_j.
void NewtonMatrix::multiply_blocks(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  const int n = model_.node_count();
  y.setZero();
  for (int j = 0; j < n; ++j) {
    const Eigen::Map<const Eigen::Vector3d> xj(x.data() + 3 * j);
    Eigen::Vector3d yj =
        Eigen::Map<const Eigen::Matrix3d>(&diag_value_[9 * static_cast<std::size_t>(j)]) * xj;
    for (int b = upper_start_[j]; b < upper_start_[j + 1]; ++b) {
      const int k = upper_row_[b];
      const Eigen::Map<const Eigen::Matrix3d> B(&upper_value_[9 * static_cast<std::size_t>(b)]);
      Eigen::Map<Eigen::Vector3d>(y.data() + 3 * k) += B * xj;
      yj += B.transpose() * Eigen::Map<const Eigen::Vector3d>(x.data() + 3 * k);
    }
    Eigen::Map<Eigen::Vector3d>(y.data() + 3 * j) += yj;
  }
}

bool NewtonMatrix::solve(const Eigen::VectorXd& b, Eigen::VectorXd& y) {
  const int n = model_.node_count();
  for (int i = 0; i < n; ++i) b_p_.segment<3>(3 * perm_[i]) = b.segment<3>(3 * i);
  bool ok = true;
  if (kind_ == LinearSolverKind::kLdlt) {
    y_p_ = ldlt_->solve(b_p_);
    cg_iterations_ = 0;
  } else if (kind_ == LinearSolverKind::kCholmod) {
    ok = cholmod_->solve(b_p_, y_p_);
    cg_iterations_ = 0;
  } else {
    ok = solve_cg();  // warm start: y_p_ holds the previous solution
  }
  for (int i = 0; i < n; ++i) y.segment<3>(3 * i) = y_p_.segment<3>(3 * perm_[i]);
  return ok && y.allFinite();
}

// P^-1 in, the last factorization's solve (kCg: its block-Jacobi inverse), permuted.
bool NewtonMatrix::apply_factor_permuted(const Eigen::VectorXd& in, Eigen::VectorXd& out) {
  if (kind_ == LinearSolverKind::kLdlt) {
    out = ldlt_->solve(in);
  } else if (kind_ == LinearSolverKind::kCholmod) {
    if (!cholmod_->solve(in, out)) return false;
  } else {
    apply_block_jacobi(in, out);
  }
  return out.allFinite();
}

// kCg's preconditioner: each node's inverted 3x3 diagonal block, permuted order.
void NewtonMatrix::apply_block_jacobi(const Eigen::VectorXd& in, Eigen::VectorXd& out) const {
  const int n = model_.node_count();
  for (int i = 0; i < n; ++i) out.segment<3>(3 * i) = block_inverse_[i] * in.segment<3>(3 * i);
}

long long NewtonMatrix::library_allocations() {
  return CholmodFactor::allocations();
}

long long NewtonMatrix::factor_nonzeros() const {
  if (kind_ == LinearSolverKind::kLdlt) return ldlt_->matrixL().nestedExpression().nonZeros();
  if (kind_ == LinearSolverKind::kCholmod) return cholmod_->factor_nonzeros();
  return 0;
}

// y = A x with A stored as its upper triangle.
void NewtonMatrix::multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) {
  const int n = model_.node_count();
  for (int i = 0; i < n; ++i) b_p_.segment<3>(3 * perm_[i]) = x.segment<3>(3 * i);
  multiply_any_permuted(b_p_, y_p_);
  for (int i = 0; i < n; ++i) y.segment<3>(3 * i) = y_p_.segment<3>(3 * perm_[i]);
}

void NewtonMatrix::multiply_any_permuted(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  if (kind_ == LinearSolverKind::kCg) {
    multiply_blocks(x, y);
  } else {
    multiply_permuted(x, y);
  }
}

void NewtonMatrix::multiply_permuted(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  y.setZero();
  const int* outer = A_.outerIndexPtr();
  const int* inner = A_.innerIndexPtr();
  const double* a = A_.valuePtr();
  const int cols = static_cast<int>(A_.cols());
  for (int j = 0; j < cols; ++j) {
    double sum = 0.0;
    const double xj = x[j];
    for (int k = outer[j]; k < outer[j + 1]; ++k) {
      const int i = inner[k];
      sum += a[k] * x[i];
      if (i != j) y[i] += a[k] * xj;
    }
    y[j] += sum;
  }
}

// Updates over which CG's error stop measures their contraction.
constexpr int kCgErrorWindow = 8;
constexpr double kCgSlowestRate = 0.99;  // cap on the estimated contraction

// Preconditioned conjugate gradients (Saad, Alg. 9.1) on A y = b_p_ from y_p_.
bool NewtonMatrix::solve_cg() {
  const int n = model_.node_count();
  const double b_norm = b_p_.norm();
  cg_iterations_ = 0;
  if (!(b_norm > 0.0)) {
    y_p_.setZero();
    return std::isfinite(b_norm);
  }
  if (!y_p_.allFinite()) y_p_.setZero();
  multiply_blocks(y_p_, q_);
  r_ = b_p_ - q_;
  apply_block_jacobi(r_, z_);
  p_ = z_;
  double rz = r_.dot(z_);
  const double stop = cg_tolerance_ * b_norm;
  const int max_iterations = std::max(100, 3 * n);
  const double per_node = 1.0 / std::sqrt(static_cast<double>(std::max(n, 1)));
  double updates[kCgErrorWindow] = {};  // the last kCgErrorWindow updates, a ring
  while (r_.norm() > stop) {
    if (cg_iterations_ >= max_iterations || !(rz > 0.0)) return false;
    multiply_blocks(p_, q_);
    const double alpha = rz / p_.dot(q_);
    y_p_.noalias() += alpha * p_;
    if (cg_error_stop_ > 0.0) {  // the remaining error from the updates' tail
      const double u = std::abs(alpha) * p_.norm() * per_node;
      const int k = cg_iterations_;
      updates[k % kCgErrorWindow] = u;
      if (k >= kCgErrorWindow) {
        // rho: the slowest contraction between consecutive updates in the window.
        double rho = 0.0;
        for (int i = k - kCgErrorWindow + 2; i <= k; ++i) {
          const double before = updates[(i - 1) % kCgErrorWindow];
          rho = std::max(rho, before > 0.0 ? updates[i % kCgErrorWindow] / before : 1.0);
        }
        rho = std::min(rho, kCgSlowestRate);
        const double error = u * rho / (1.0 - rho);
        if (error <= cg_error_stop_ && error <= kCgErrorOfSolution * y_p_.norm() * per_node) {
          ++cg_iterations_;
          return true;
        }
      }
    }
    r_.noalias() -= alpha * q_;
    apply_block_jacobi(r_, z_);
    const double rz_next = r_.dot(z_);
    p_ = z_ + (rz_next / rz) * p_;
    rz = rz_next;
    ++cg_iterations_;
  }
  return true;
}

Eigen::MatrixXd NewtonMatrix::dense() const {
  const int n = model_.node_count();
  if (kind_ == LinearSolverKind::kCg) {
    Eigen::MatrixXd Ap = Eigen::MatrixXd::Zero(3 * n, 3 * n);
    for (int j = 0; j < n; ++j) {
      Ap.block<3, 3>(3 * j, 3 * j) =
          Eigen::Map<const Eigen::Matrix3d>(&diag_value_[9 * static_cast<std::size_t>(j)]);
      for (int b = upper_start_[j]; b < upper_start_[j + 1]; ++b) {
        const Eigen::Map<const Eigen::Matrix3d> B(&upper_value_[9 * static_cast<std::size_t>(b)]);
        Ap.block<3, 3>(3 * upper_row_[b], 3 * j) = B;
        Ap.block<3, 3>(3 * j, 3 * upper_row_[b]) = B.transpose();
      }
    }
    Eigen::MatrixXd out(3 * n, 3 * n);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < n; ++k)
        out.block<3, 3>(3 * i, 3 * k) = Ap.block<3, 3>(3 * perm_[i], 3 * perm_[k]);
    return out;
  }
  const SparseMatrix full = A_.selfadjointView<Eigen::Upper>();
  const Eigen::MatrixXd Ap(full);
  Eigen::MatrixXd out(3 * n, 3 * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      out.block<3, 3>(3 * i, 3 * j) = Ap.block<3, 3>(3 * perm_[i], 3 * perm_[j]);
  return out;
}

}  // namespace jawsim
