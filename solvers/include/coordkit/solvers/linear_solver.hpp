#pragma once
// Square linear systems behind one small interface: dense LU for small systems and
// SuiteSparse KLU for large sparse ones. KLU analyses the pattern once and refactors numerically
// afterwards; it factors afresh when a refactorisation's pivots or its solve's residual are poor.
#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <memory>
#include <string>

namespace coordkit::solvers {

enum class LinearSolverKind { DenseLu, Klu };
const char* to_string(LinearSolverKind k);

struct FactorStats {
  int symbolic_analyses = 0;
  int fresh_factorizations = 0;
  int refactorizations = 0;
  int refinements = 0;  // KLU: refinement steps after a refactorisation's poor residual
  int residual_refactorizations = 0;  // KLU: refactorisations redone afresh for a poor residual
};

class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  // Factors A (square; for KLU the pattern must stay fixed between calls). False when A is
  // numerically singular; `last_error()` says why.
  virtual bool factor(const Eigen::SparseMatrix<double>& A) = 0;
  // The same from dense storage (the dense LU factors it without a conversion; KLU converts).
  virtual bool factor(const Eigen::MatrixXd& A);
  // Solves A x = b with the last factorisation.
  virtual bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) = 0;
  virtual LinearSolverKind kind() const = 0;
  // Forgets the numerical factorisation (the next factor() factors afresh) and keeps what depends
  // only on the pattern (KLU's symbolic analysis): a new solve then does what a new solver does.
  virtual void forget_numeric() {}
  const std::string& last_error() const { return error_; }
  const FactorStats& stats() const { return stats_; }

 protected:
  std::string error_;
  FactorStats stats_;

 private:
  Eigen::SparseMatrix<double> sparse_copy_;  // the dense overload's conversion, for KLU
};

std::unique_ptr<LinearSolver> make_linear_solver(LinearSolverKind kind);

}  // namespace coordkit::solvers
