#include "coordkit/solvers/linear_solver.hpp"

#include <klu.h>

#include <cmath>
#include <vector>

namespace coordkit::solvers {

const char* to_string(LinearSolverKind k) {
  return k == LinearSolverKind::DenseLu ? "dense-lu" : "klu";
}

namespace {

// Pivots within this ratio of each other: the matrix is far from singular for the 1e-14
// threshold below (the reciprocal condition number is at most the pivot ratio, and a partial-
// pivoting LU whose pivots agree this well has not lost 6 orders to growth in practice).
constexpr double kPivotRatioBeyondDoubt = 1e-6;

class DenseLu final : public LinearSolver {
 public:
  bool factor(const Eigen::SparseMatrix<double>& A) override {
    const Eigen::MatrixXd M(A);
    lu_.compute(M);
    ++stats_.fresh_factorizations;
    // A zero pivot makes the condition estimate meaningless, so test the pivots first; the
    // estimate (several triangular solves) only when the pivots leave the factorisation in doubt.
    const Eigen::VectorXd pivots = lu_.matrixLU().diagonal().cwiseAbs();
    const double ratio = pivots.size() == 0 ? 0.0 : pivots.minCoeff() / pivots.maxCoeff();
    const double rc = !(ratio > 1e-14) ? 0.0 : ratio > kPivotRatioBeyondDoubt ? 1.0 : lu_.rcond();
    if (!(rc > 1e-14)) {
      error_ = "singular matrix (reciprocal condition estimate " + std::to_string(rc) + ")";
      return false;
    }
    error_.clear();
    return true;
  }
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override {
    x = lu_.solve(b);
    return x.allFinite();
  }
  LinearSolverKind kind() const override { return LinearSolverKind::DenseLu; }

 private:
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
    auto* ax = const_cast<double*>(A.valuePtr());
    if (numeric_ && klu_refactor(ap_.data(), ai_.data(), ax, symbolic_, numeric_, &common_)) {
      ++stats_.refactorizations;
      // Refactoring keeps the old pivot order; factor afresh when it has become poor.
      if (klu_rgrowth(ap_.data(), ai_.data(), ax, symbolic_, numeric_, &common_) &&
          common_.rgrowth > 1e-10 && klu_rcond(symbolic_, numeric_, &common_) &&
          common_.rcond > 1e-14) {
        error_.clear();
        return true;
      }
    }
    if (numeric_) klu_free_numeric(&numeric_, &common_);
    numeric_ = klu_factor(ap_.data(), ai_.data(), ax, symbolic_, &common_);
    ++stats_.fresh_factorizations;
    if (!numeric_ || common_.status == KLU_SINGULAR) return fail("singular matrix (KLU)");
    if (klu_rcond(symbolic_, numeric_, &common_) && !(common_.rcond > 1e-14))
      return fail("singular matrix (KLU reciprocal condition " + std::to_string(common_.rcond) +
                  ")");
    error_.clear();
    return true;
  }
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override {
    if (!numeric_) return false;
    x = b;
    return klu_solve(symbolic_, numeric_, n_, 1, x.data(), &common_) && x.allFinite();
  }
  LinearSolverKind kind() const override { return LinearSolverKind::Klu; }
  void forget_numeric() override {
    if (numeric_) klu_free_numeric(&numeric_, &common_);
  }

 private:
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
};

}  // namespace

std::unique_ptr<LinearSolver> make_linear_solver(LinearSolverKind kind) {
  if (kind == LinearSolverKind::Klu) return std::make_unique<Klu>();
  return std::make_unique<DenseLu>();
}

}  // namespace coordkit::solvers
