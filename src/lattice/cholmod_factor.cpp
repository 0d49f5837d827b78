#include "cholmod_factor.hpp"

#include <cholmod.h>
#include <dlfcn.h>
#include <sys/mman.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace jawsim {

namespace {

// CHOLMOD allocates through SuiteSparse_config's function pointers, not operator new:
// counted here so that the no-allocation tests see CHOLMOD's memory too.
std::atomic<long long> g_allocations{0};

// Blocks of at least kHugeBlock bytes (the factor's values, 12 MB on the default face)
// start on a 2 MiB boundary and are marked for transparent huge pages, so that their
// first touch, in the first factorization, costs one page fault per 2 MiB instead of
// one per 4 KiB: on this VM a fault is expensive, and the 4 KiB ones were about half of
// the first factorization. Freed with free() like the others (aligned_alloc's memory).
constexpr size_t kHugePage = size_t{2} << 20;
constexpr size_t kHugeBlock = size_t{4} << 20;
void* huge_page_block(size_t n) {
  const size_t size = (n + kHugePage - 1) / kHugePage * kHugePage;
  void* p = std::aligned_alloc(kHugePage, size);
  if (p != nullptr) madvise(p, size, MADV_HUGEPAGE);  // advice only: failure is harmless
  return p;
}
void* counting_malloc(size_t n) {
  ++g_allocations;
  return n >= kHugeBlock ? huge_page_block(n) : std::malloc(n);
}
void* counting_calloc(size_t n, size_t size) {
  ++g_allocations;
  if (size != 0 && n <= SIZE_MAX / size && n * size >= kHugeBlock) {
    void* p = huge_page_block(n * size);
    if (p != nullptr) std::memset(p, 0, n * size);
    return p;
  }
  return std::calloc(n, size);
}
void* counting_realloc(void* p, size_t n) {
  ++g_allocations;
  return std::realloc(p, n);
}
void install_counting_allocator() {
  SuiteSparse_config.malloc_func = counting_malloc;
  SuiteSparse_config.calloc_func = counting_calloc;
  SuiteSparse_config.realloc_func = counting_realloc;
  SuiteSparse_config.free_func = std::free;
}

// Debian's CHOLMOD is built with OpenMP and hard-codes num_threads(4) in its supernodal
// loops, so OMP_NUM_THREADS does not reach it. On the matrices of a face (a few thousand
// nodes) the loops are far too short for threads: measured on chew.json, the team's futex
// wake-ups cost 1.4 s of system time in a 5.5 s run and saved nothing. Setting the OpenMP
// max-active-levels ICV to 0 makes every parallel region run on the calling thread, which is
// the one-thread contract of a jawsim run. The symbol is looked up rather than linked, so a
// CHOLMOD built without OpenMP (no libgomp in the process) needs nothing. The project's
// programs go further and skip libgomp's per-region cost (src/app/one_thread_openmp.cpp).
void keep_cholmod_on_the_calling_thread() {
  using SetLevels = void (*)(int);
  if (void* symbol = dlsym(RTLD_DEFAULT, "omp_set_max_active_levels")) {
    reinterpret_cast<SetLevels>(symbol)(0);
  }
}

void start_common(cholmod_common& common) {
  static const bool installed =
      (install_counting_allocator(), keep_cholmod_on_the_calling_thread(), true);
  (void)installed;
  cholmod_start(&common);
  common.print = 0;  // no messages on stdout
  common.error_handler = nullptr;
  common.quick_return_if_not_posdef = 1;  // a failed factorization is a "no", fast
}

// A CHOLMOD header over `upper`'s arrays (symmetric, upper triangle stored), not a copy.
cholmod_sparse view_of(const CholmodFactor::SparseMatrix& upper) {
  cholmod_sparse v;
  std::memset(&v, 0, sizeof v);
  v.nrow = v.ncol = static_cast<size_t>(upper.rows());
  v.nzmax = static_cast<size_t>(upper.nonZeros());
  v.p = const_cast<int*>(upper.outerIndexPtr());
  v.i = const_cast<int*>(upper.innerIndexPtr());
  v.x = const_cast<double*>(upper.valuePtr());
  v.stype = 1;
  v.itype = CHOLMOD_INT;
  v.xtype = CHOLMOD_REAL;
  v.dtype = CHOLMOD_DOUBLE;
  v.sorted = 1;
  v.packed = 1;
  return v;
}

}  // namespace

long long CholmodFactor::allocations() {
  return g_allocations.load();
}

struct CholmodFactor::Impl {
  cholmod_common common;
  cholmod_sparse view;  // the caller's matrix, not copied
  cholmod_dense b;      // header over the right side's storage
  cholmod_factor* L = nullptr;
  cholmod_dense *X = nullptr, *Y = nullptr, *E = nullptr;
  bool factored = false;
};

std::vector<int> CholmodFactor::nested_dissection_order(const SparseMatrix& upper) {
  const int n = static_cast<int>(upper.rows());
  std::vector<int> order(n), parent(n), member(n);
  for (int k = 0; k < n; ++k) order[k] = k;
  if (n < 2) return order;
  cholmod_common common;
  start_common(common);
  cholmod_sparse graph = view_of(upper);
  graph.xtype = CHOLMOD_PATTERN;  // the values are not read
  const long components = cholmod_nested_dissection(&graph, nullptr, 0, order.data(), parent.data(),
                                                    member.data(), &common);
  cholmod_finish(&common);
  if (components < 0) throw std::runtime_error("CHOLMOD could not order the node graph");
  return order;
}

CholmodFactor::CholmodFactor(const SparseMatrix& upper, bool given_order)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  start_common(m.common);
  m.view = view_of(upper);
  std::memset(&m.b, 0, sizeof m.b);
  m.b.nrow = m.view.nrow;
  m.b.ncol = 1;
  m.b.nzmax = m.view.nrow;
  m.b.d = m.view.nrow;
  m.b.xtype = CHOLMOD_REAL;
  m.b.dtype = CHOLMOD_DOUBLE;
  // Fill-reducing order: CHOLMOD's nested dissection (NESDIS: METIS's partitions with
  // constrained minimum degree inside them), not its default, which tries AMD and
  // keeps it unless the fill is large. A face is a surface mesh, where dissection
  // cuts the fill the most: on the default face (3095 nodes) flops 2.93e8 (AMD) ->
  // 2.20e8, entries of L 1.32M -> 1.18M, and per call (bench_face_solver, CPU)
  // factorize 25.3 -> 22.6 ms, solve 0.87 -> 0.74 ms; on the fine face CHOLMOD
  // already chose METIS, which NESDIS matches (6.7e9 flops).
  // With given_order the unknowns arrive in that order already (the node graph's
  // dissection, expanded to 3x3 blocks): CHOLMOD then only postorders its etree.
  m.common.nmethods = 1;
  m.common.method[0].ordering = given_order ? CHOLMOD_NATURAL : CHOLMOD_NESDIS;
  // Always the supernodal LL' factorization: it stops at the first non-positive pivot,
  // which is how refactor() says "not positive definite". CHOLMOD would otherwise pick
  // its simplicial LDL' for small or sparse-enough matrices, which factors an
  // indefinite matrix without complaint (negative entries in D) and gives an ascent
  // direction (found by StaticNewton.BuckledStrutReachesItsStableBranch, 3 unknowns).
  m.common.supernodal = CHOLMOD_SUPERNODAL;
  m.L = cholmod_analyze(&m.view, &m.common);
  if (m.L == nullptr) throw std::runtime_error("CHOLMOD could not analyse the Newton matrix");
}

CholmodFactor::~CholmodFactor() {
  Impl& m = *impl_;
  cholmod_free_dense(&m.X, &m.common);
  cholmod_free_dense(&m.Y, &m.common);
  cholmod_free_dense(&m.E, &m.common);
  cholmod_free_factor(&m.L, &m.common);
  cholmod_finish(&m.common);
}

bool CholmodFactor::refactor() {
  Impl& m = *impl_;
  m.factored = cholmod_factorize(&m.view, m.L, &m.common) != 0 && m.common.status == CHOLMOD_OK &&
               m.L->minor == m.L->n;
  return m.factored;
}

bool CholmodFactor::solve(const Eigen::VectorXd& b, Eigen::VectorXd& y) {
  Impl& m = *impl_;
  if (!m.factored) return false;
  m.b.x = const_cast<double*>(b.data());
  if (!cholmod_solve2(CHOLMOD_A, m.L, &m.b, nullptr, &m.X, nullptr, &m.Y, &m.E, &m.common))
    return false;
  std::memcpy(y.data(), m.X->x, sizeof(double) * static_cast<size_t>(y.size()));
  return true;
}

long long CholmodFactor::factor_nonzeros() const {
  const cholmod_factor* L = impl_->L;
  if (L->is_super) return static_cast<long long>(L->xsize);
  return static_cast<long long>(L->nzmax);
}

}  // namespace jawsim
