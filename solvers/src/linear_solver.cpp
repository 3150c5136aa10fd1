#include "coordkit/solvers/linear_solver.hpp"

#include <klu.h>

#include <cmath>
#include <vector>

namespace coordkit::solvers {

const char* to_string(LinearSolverKind k) {
  return k == LinearSolverKind::DenseLu ? "dense-lu" : "klu";
}

bool LinearSolver::factor(const Eigen::MatrixXd& A) {
  // Every entry stored, zeros too: the pattern stays fixed from call to call.
  sparse_copy_.resize(A.rows(), A.cols());
  sparse_copy_.reserve(Eigen::VectorXi::Constant(A.cols(), static_cast<int>(A.rows())));
  for (Eigen::Index c = 0; c < A.cols(); ++c)
    for (Eigen::Index r = 0; r < A.rows(); ++r) sparse_copy_.insert(r, c) = A(r, c);
  sparse_copy_.makeCompressed();
  return factor(sparse_copy_);
}

namespace {

// Pivots within this ratio of each other: the matrix is far from singular for the 1e-14
// threshold below (the reciprocal condition number is at most the pivot ratio, and a partial-
// pivoting LU whose pivots agree this well has not lost 6 orders to growth in practice).
constexpr double kPivotRatioBeyondDoubt = 1e-6;

// The AVX2 or default clone is chosen by an ifunc resolver while the program is loaded, before
// TSan's runtime is set up; TSan instruments the resolver, which then crashes, so a TSan build
// keeps the default clone only.
#if defined(__SANITIZE_THREAD__)
#define COORDKIT_LU_CLONES
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define COORDKIT_LU_CLONES
#endif
#endif
#ifndef COORDKIT_LU_CLONES
#define COORDKIT_LU_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#endif

// The small dense LU's loops on column-major storage whose leading dimension LD is the order
// rounded up to a multiple of 8 (zero rows below), compiled for AVX-512, AVX2 and the baseline
// and chosen at load time. No FMA in any clone (this file is compiled with -ffp-contract=off:
// GCC contracts under the avx512f target otherwise), so every clone rounds every operation
// alike: the same results on every machine. The multipliers of step k are copied to `l` with
// zeros on the rows <= k, so that each column's update runs over all LD rows, a fixed trip count
// the compiler unrolls into whole vectors (the rows <= k lose v * 0); on the paper's T = 10 game
// (n = 20) this is 0.8 of the time of the loop over the rows below k alone. In place: L below the
// diagonal (unit diagonal implied), U on and above; false on an exact zero pivot.
// The steps for one LD, inlined into each kernel below (multiversioned functions cannot be
// templates).
template <Eigen::Index LD>
[[gnu::always_inline]] inline bool lu_steps(double* a, Eigen::Index n, Eigen::Index* pivot) {
  alignas(64) double l[LD];
  for (Eigen::Index k = 0; k < n; ++k) {
    double* ck = a + k * LD;
    Eigen::Index p = k;
    double largest = std::abs(ck[k]);  // kept in a register: no reload of ck[p] per row
    for (Eigen::Index i = k + 1; i < n; ++i) {
      const double v = std::abs(ck[i]);
      if (v > largest) {
        largest = v;
        p = i;
      }
    }
    pivot[k] = p;
    if (ck[p] == 0.0) return false;
    if (p != k)
      for (Eigen::Index c = 0; c < n; ++c) std::swap(a[c * LD + k], a[c * LD + p]);
    const double d = ck[k];
    for (Eigen::Index i = 0; i < LD; ++i) l[i] = i > k && i < n ? ck[i] / d : 0.0;
    // Over all LD rows with a blend, not rows k+1..n-1: GCC makes that variable-length copy a
    // call to memcpy, 4 % of the T = 10 analysis.
    for (Eigen::Index i = 0; i < LD; ++i) ck[i] = i > k && i < n ? l[i] : ck[i];
    for (Eigen::Index c = k + 1; c < n; ++c) {
      double* cc = a + c * LD;
      const double v = cc[k];
      if (v != 0.0)
        for (Eigen::Index i = 0; i < LD; ++i) cc[i] -= v * l[i];
    }
  }
  return true;
}

// Solves with lu_in_place's factors (leading dimension ld): x = P b on entry, the solution on
// return.
COORDKIT_LU_CLONES void lu_solve_in_place(const double* a, Eigen::Index n, Eigen::Index ld,
                                          const Eigen::Index* pivot, double* x) {
  for (Eigen::Index k = 0; k < n; ++k) std::swap(x[k], x[pivot[k]]);
  for (Eigen::Index c = 0; c < n; ++c) {  // L y = P b, L unit lower
    const double v = x[c];
    const double* col = a + c * ld;
    if (v != 0.0)
      for (Eigen::Index i = c + 1; i < n; ++i) x[i] -= v * col[i];
  }
  for (Eigen::Index c = n - 1; c >= 0; --c) {  // U x = y
    const double* col = a + c * ld;
    x[c] /= col[c];
    const double v = x[c];
    if (v != 0.0)
      for (Eigen::Index i = 0; i < c; ++i) x[i] -= v * col[i];
  }
}

// The kernels, one per leading dimension (a multiple of 8 up to 64), each in the clones above.
#define COORDKIT_LU_KERNEL(LD)                                                               \
  COORDKIT_LU_CLONES bool lu_in_place_##LD(double* a, Eigen::Index n, Eigen::Index* pivot) { \
    return lu_steps<LD>(a, n, pivot);                                                        \
  }
COORDKIT_LU_KERNEL(8)
COORDKIT_LU_KERNEL(16)
COORDKIT_LU_KERNEL(24)
COORDKIT_LU_KERNEL(32)
COORDKIT_LU_KERNEL(40)
COORDKIT_LU_KERNEL(48)
COORDKIT_LU_KERNEL(56)
COORDKIT_LU_KERNEL(64)
#undef COORDKIT_LU_KERNEL

bool lu_padded(double* a, Eigen::Index n, Eigen::Index ld, Eigen::Index* pivot) {
  using Kernel = bool (*)(double*, Eigen::Index, Eigen::Index*);
  static const Kernel kernels[] = {lu_in_place_8,  lu_in_place_16, lu_in_place_24, lu_in_place_32,
                                   lu_in_place_40, lu_in_place_48, lu_in_place_56, lu_in_place_64};
  return kernels[ld / 8 - 1](a, n, pivot);
}

// Dense LU with partial pivoting on storage kept between calls. Small systems (the paper's games,
// n <= kUnblockedLimit) use the padded right-looking loop above, which beats Eigen's blocked LU
// there by avoiding its packing and kernel dispatch; larger ones use Eigen's blocked PartialPivLU.
class DenseLu final : public LinearSolver {
 public:
  bool factor(const Eigen::SparseMatrix<double>& A) override {
    const Eigen::Index n = A.rows();
    if (n > kUnblockedLimit) {
      load(A, a_);
      return factor_with_eigen([&] { load(A, a_); });
    }
    load(A, packed_, padded(n));
    return factor_small(n, [&] { load(A, a_); });
  }
  bool factor(const Eigen::MatrixXd& A) override {
    const Eigen::Index n = A.rows();
    if (n > kUnblockedLimit) {
      a_ = A;
      return factor_with_eigen([&] { a_ = A; });
    }
    // The padding rows are never read (their multipliers are 0, pivots and solves stop at row
    // n): zeroed only when the order changes.
    if (packed_.rows() != padded(n) || packed_.cols() != n) packed_.setZero(padded(n), n);
    packed_.topRows(n) = A;
    return factor_small(n, [&] { a_ = A; });
  }
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override {
    if (using_eigen_) {
      x = lu_.solve(b);
      return x.allFinite();
    }
    x = b;
    lu_solve_in_place(packed_.data(), packed_.cols(), packed_.rows(), pivot_.data(), x.data());
    return x.allFinite();
  }
  LinearSolverKind kind() const override { return LinearSolverKind::DenseLu; }

 private:
  static constexpr Eigen::Index kUnblockedLimit = 64;
  static Eigen::Index padded(Eigen::Index n) { return std::max<Eigen::Index>(8, (n + 7) / 8 * 8); }

  static void load(const Eigen::SparseMatrix<double>& A, Eigen::MatrixXd& to,
                   Eigen::Index rows = -1) {
    to.setZero(rows < 0 ? A.rows() : rows, A.cols());
    for (Eigen::Index c = 0; c < A.outerSize(); ++c)
      for (Eigen::SparseMatrix<double>::InnerIterator it(A, c); it; ++it)
        to(it.row(), c) = it.value();
  }

  // Factors packed_ (A, padded) with the small loop; `load_a` loads A into a_ for Eigen's LU,
  // which takes over after an exact zero pivot or to estimate the condition number.
  template <class LoadA>
  bool factor_small(Eigen::Index n, const LoadA& load_a) {
    ++stats_.fresh_factorizations;
    pivot_.resize(static_cast<size_t>(n));
    using_eigen_ = !lu_padded(packed_.data(), n, packed_.rows(), pivot_.data());
    if (using_eigen_) {  // the small loop stopped on a zero pivot midway
      load_a();
      lu_.compute(a_);
      return judge(lu_.matrixLU().diagonal(), load_a);
    }
    return judge(packed_.topRows(n).diagonal(), load_a);
  }

  template <class LoadA>
  bool factor_with_eigen(const LoadA& load_a) {
    ++stats_.fresh_factorizations;
    using_eigen_ = true;
    lu_.compute(a_);
    return judge(lu_.matrixLU().diagonal(), load_a);
  }

  // A zero pivot makes the condition estimate meaningless, so test the pivots first; the
  // estimate (several triangular solves) only when the pivots leave the factorisation in doubt.
  template <class Diagonal, class LoadA>
  bool judge(const Diagonal& pivots, const LoadA& load_a) {
    const double ratio =
        pivots.size() == 0 ? 0.0 : pivots.cwiseAbs().minCoeff() / pivots.cwiseAbs().maxCoeff();
    double rc = 1.0;
    if (!(ratio > 1e-14)) {
      rc = 0.0;
    } else if (!(ratio > kPivotRatioBeyondDoubt)) {
      if (!using_eigen_) {  // Eigen's estimator needs its own factorisation of A
        load_a();
        lu_.compute(a_);
        using_eigen_ = true;
      }
      rc = lu_.rcond();
    }
    if (!(rc > 1e-14)) {
      error_ = "singular matrix (reciprocal condition estimate " + std::to_string(rc) + ")";
      return false;
    }
    error_.clear();
    return true;
  }

  Eigen::MatrixXd packed_;  // the small loop's factors, rows padded to a multiple of 8
  Eigen::MatrixXd a_;       // A for Eigen's LU
  std::vector<Eigen::Index> pivot_;
  bool using_eigen_ = false;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
};

class Klu final : public LinearSolver {
 public:
  Klu() {
    klu_defaults(&common_);
    // COLAMD bounds the fill for any row pivoting; the default AMD on A + A' does not, and the
    // rows of equality multipliers (no diagonal) force off-diagonal pivots: measured on the
    // constrained robot swap at T = 300, LU entries 104 000 with COLAMD against 1.1 million with
    // AMD and 2.4 ms against 470 ms per Newton iteration.
    common_.ordering = 1;
  }
  ~Klu() override { release(); }
  Klu(const Klu&) = delete;
  Klu& operator=(const Klu&) = delete;
  using LinearSolver::factor;

  bool factor(const Eigen::SparseMatrix<double>& A) override {
    if (!A.isCompressed()) {
      error_ = "KLU needs a compressed matrix";
      return false;
    }
    const int n = static_cast<int>(A.rows());
    const bool same_pattern = symbolic_ && n == n_ &&
                              std::equal(ap_.begin(), ap_.end(), A.outerIndexPtr()) &&
                              std::equal(ai_.begin(), ai_.end(), A.innerIndexPtr());
    if (!same_pattern) {
      release();
      n_ = n;
      ap_.assign(A.outerIndexPtr(), A.outerIndexPtr() + n + 1);
      ai_.assign(A.innerIndexPtr(), A.innerIndexPtr() + A.nonZeros());
      symbolic_ = klu_analyze(n, ap_.data(), ai_.data(), &common_);
      ++stats_.symbolic_analyses;
      if (!symbolic_) return fail("KLU symbolic analysis failed");
    }
    // A copy of the values (O(nnz), small against a refactorisation): the residual check in
    // solve() must not depend on the caller keeping A alive.
    ax_.assign(A.valuePtr(), A.valuePtr() + A.nonZeros());
    norm_a_ = 0.0;
    for (const double v : ax_) norm_a_ = std::max(norm_a_, std::abs(v));
    double* ax = ax_.data();
    refactored_ = false;
    if (numeric_ && klu_refactor(ap_.data(), ai_.data(), ax, symbolic_, numeric_, &common_)) {
      ++stats_.refactorizations;
      // Refactoring keeps the old pivot order. Its pivots are checked here (O(n)); whether the
      // order has become poor shows in the solve's residual (one product with A, cheaper than
      // KLU's pivot-growth diagnostic, which took 9 % of a T = 100 swap analysis), and solve()
      // factors afresh then.
      if (klu_rcond(symbolic_, numeric_, &common_) && common_.rcond > 1e-14) {
        refactored_ = true;
        error_.clear();
        return true;
      }
    }
    return factor_fresh();
  }
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override {
    if (!numeric_) return false;
    x = b;
    if (!klu_solve(symbolic_, numeric_, n_, 1, x.data(), &common_) || !x.allFinite()) {
      if (!refactored_) return false;
    } else if (!refactored_ || accurate(b, x)) {
      return true;
    } else {
      // One step of iterative refinement (a solve and a product) usually recovers what the stale
      // pivots lost; a fresh factorisation (several times a refactorisation) only when it does not.
      Eigen::VectorXd r = b - matrix() * x;
      if (klu_solve(symbolic_, numeric_, n_, 1, r.data(), &common_) && r.allFinite()) {
        x += r;
        ++stats_.refinements;
        if (accurate(b, x)) return true;
      }
    }
    ++stats_.residual_refactorizations;
    if (!factor_fresh()) return false;
    x = b;
    return klu_solve(symbolic_, numeric_, n_, 1, x.data(), &common_) && x.allFinite();
  }
  LinearSolverKind kind() const override { return LinearSolverKind::Klu; }
  void forget_numeric() override {
    if (numeric_) klu_free_numeric(&numeric_, &common_);
  }

 private:
  // |A x - b|_inf <= 1e-12 (|A|_inf |x|_inf + |b|_inf): a backward-stable solve achieves ~n eps;
  // a refactorisation whose stale pivots grew the factors misses it by orders of magnitude.
  Eigen::Map<const Eigen::SparseMatrix<double>> matrix() const {
    return {n_, n_, static_cast<Eigen::Index>(ax_.size()), ap_.data(), ai_.data(), ax_.data()};
  }
  bool accurate(const Eigen::VectorXd& b, const Eigen::VectorXd& x) const {
    const Eigen::VectorXd r = matrix() * x - b;
    return r.lpNorm<Eigen::Infinity>() <=
           1e-12 * (norm_a_ * x.lpNorm<Eigen::Infinity>() + b.lpNorm<Eigen::Infinity>());
  }

  bool factor_fresh() {
    refactored_ = false;
    if (numeric_) klu_free_numeric(&numeric_, &common_);
    numeric_ = klu_factor(ap_.data(), ai_.data(), ax_.data(), symbolic_, &common_);
    ++stats_.fresh_factorizations;
    if (!numeric_ || common_.status == KLU_SINGULAR) return fail("singular matrix (KLU)");
    if (klu_rcond(symbolic_, numeric_, &common_) && !(common_.rcond > 1e-14))
      return fail("singular matrix (KLU reciprocal condition " + std::to_string(common_.rcond) +
                  ")");
    error_.clear();
    return true;
  }

  bool fail(const std::string& why) {
    error_ = why;
    if (numeric_) klu_free_numeric(&numeric_, &common_);
    return false;
  }
  void release() {
    if (numeric_) klu_free_numeric(&numeric_, &common_);
    if (symbolic_) klu_free_symbolic(&symbolic_, &common_);
  }
  klu_common common_;
  klu_symbolic* symbolic_ = nullptr;
  klu_numeric* numeric_ = nullptr;
  int n_ = 0;
  std::vector<int> ap_, ai_;
  std::vector<double> ax_;   // the values of the last factor()'s A
  double norm_a_ = 0.0;      // and their largest magnitude
  bool refactored_ = false;  // the numeric factorisation reuses an older pivot order
};

}  // namespace

std::unique_ptr<LinearSolver> make_linear_solver(LinearSolverKind kind) {
  if (kind == LinearSolverKind::Klu) return std::make_unique<Klu>();
  return std::make_unique<DenseLu>();
}

}  // namespace coordkit::solvers
