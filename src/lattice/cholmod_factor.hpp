#pragma once
// A CHOLMOD Cholesky factorization of one fixed sparsity pattern (private to the
// lattice stage: cholmod.h stays out of the public headers).
//
// The constructor orders and analyses the pattern once (CHOLMOD's own choice among AMD
// and METIS, supernodal when the flop count per entry of L calls for it); refactor() redoes
// the numeric factorization A = L L^T on new values of that pattern; solve() reuses its
// result and workspace buffers (cholmod_solve2). CHOLMOD still takes small scratch
// blocks from its allocator: measured with SuiteSparse 5.12, 8 per simplicial
// factorization and 2 per solve (tests/test_no_allocation.cpp bounds them); Eigen's
// SimplicialLDLT (ldlt) and CG allocate nothing.

#include <Eigen/SparseCore>

#include <memory>
#include <vector>

namespace jawsim {

class CholmodFactor {
 public:
  using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

  /// `upper` is the upper triangle of a symmetric matrix, compressed, sorted. Its
  /// arrays are read in place by every later call: it must outlive the factor and keep
  /// its pattern.
  /// `given_order`: the caller has already put the unknowns in a fill-reducing order
  /// (nested_dissection_order on its node graph), so CHOLMOD keeps it (only postordered
  /// for its supernodes) instead of ordering the whole matrix itself.
  explicit CholmodFactor(const SparseMatrix& upper, bool given_order = false);
  ~CholmodFactor();
  CholmodFactor(const CholmodFactor&) = delete;
  CholmodFactor& operator=(const CholmodFactor&) = delete;

  /// Numeric factorization of the current values. False when A is not positive
  /// definite (or CHOLMOD failed).
  bool refactor();
  /// y = A^-1 b with the last factorization (b, y of size n, may not alias).
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& y);
  /// Entries of L (after the first refactor).
  long long factor_nonzeros() const;
  /// CHOLMOD's nested dissection of the graph whose upper triangle (diagonal included,
  /// values ignored) is `upper`: order[k] = the vertex placed k-th. Ordering a face's
  /// node graph instead of its 3n unknowns costs a ninth of the entries for the same
  /// separators, since each node's three unknowns form one dense 3x3 block anyway.
  static std::vector<int> nested_dissection_order(const SparseMatrix& upper);
  /// Allocations CHOLMOD has made in this process (all factors).
  static long long allocations();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace jawsim
