#include "coordkit/classify/symmetric_matrices.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace coordkit::classify {

Eigen::VectorXd symmetric_eigenvalues(const Eigen::MatrixXd& M) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M, Eigen::EigenvaluesOnly).eigenvalues();
}

SymmetricEigen symmetric_eigen(const Eigen::MatrixXd& M) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(M);
  return {eig.eigenvalues(), eig.eigenvectors()};
}

SymmetricEigen tridiagonal_eigen(const Eigen::VectorXd& diagonal,
                                 const Eigen::VectorXd& subdiagonal) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig;
  eig.computeFromTridiagonal(diagonal, subdiagonal, Eigen::ComputeEigenvectors);
  return {eig.eigenvalues(), eig.eigenvectors()};
}

Cholesky::Cholesky(const Eigen::MatrixXd& M) {
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  ok_ = llt.info() == Eigen::Success;
  if (ok_) L_ = llt.matrixL();
}

Eigen::MatrixXd Cholesky::solve(const Eigen::MatrixXd& B) const {
  // Eigen's triangular solve binds a reference to the first entry even when there is none.
  if (L_.rows() == 0 || B.cols() == 0) return Eigen::MatrixXd::Zero(L_.rows(), B.cols());
  const auto L = L_.triangularView<Eigen::Lower>();
  return L.transpose().solve(L.solve(B));
}

bool cholesky_succeeds(const Eigen::MatrixXd& M) {
  return M.rows() == 0 || Eigen::LLT<Eigen::MatrixXd>(M).info() == Eigen::Success;
}

}  // namespace coordkit::classify
