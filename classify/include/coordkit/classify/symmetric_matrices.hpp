#pragma once
// Eigen-decompositions and Cholesky factorisations of dense symmetric matrices, compiled once.
// One instantiation of Eigen::SelfAdjointEigenSolver<MatrixXd> costs about 11 s of compile time
// at -O3 and 25 s under ASan, one of Eigen::LLT 4 s and 9 s; ten files instantiated them.
#include <Eigen/Core>

namespace coordkit::classify {

struct SymmetricEigen {
  Eigen::VectorXd values;   // ascending
  Eigen::MatrixXd vectors;  // orthonormal columns, column i for values(i)
};

// Eigenvalues (ascending) of the symmetric matrix M; only its lower triangle is read.
Eigen::VectorXd symmetric_eigenvalues(const Eigen::MatrixXd& M);
// Eigenvalues and eigenvectors of the symmetric matrix M; only its lower triangle is read.
SymmetricEigen symmetric_eigen(const Eigen::MatrixXd& M);
// Eigenvalues and eigenvectors of the symmetric tridiagonal matrix with this diagonal and
// subdiagonal (one entry shorter).
SymmetricEigen tridiagonal_eigen(const Eigen::VectorXd& diagonal,
                                 const Eigen::VectorXd& subdiagonal);

// M = L L' of a symmetric M (only its lower triangle is read); ok() is false when M is not
// numerically positive definite.
class Cholesky {
 public:
  explicit Cholesky(const Eigen::MatrixXd& M);
  bool ok() const { return ok_; }
  const Eigen::MatrixXd& lower() const { return L_; }
  // M^-1 B.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const;

 private:
  Eigen::MatrixXd L_;
  bool ok_ = false;
};

// Whether the symmetric M is numerically positive definite (its Cholesky factorisation exists);
// an empty matrix is.
bool cholesky_succeeds(const Eigen::MatrixXd& M);

}  // namespace coordkit::classify
