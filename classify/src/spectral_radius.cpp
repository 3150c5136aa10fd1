#include "coordkit/classify/spectral_radius.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "coordkit/classify/symmetric_matrices.hpp"

namespace coordkit::classify {

namespace {

constexpr Eigen::Index kDenseLimit = 64;
constexpr double kResidual = 1e-13;

// A fixed, non-special unit start (no eigenvector is missed by symmetry).
Eigen::VectorXd start_vector(Eigen::Index n) {
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i)
    v(i) = 1.0 + 0.5 * std::sin(1.0 + 3.7 * static_cast<double>(i));
  return v.normalized();
}

}  // namespace

double spectral_radius(const Eigen::SparseMatrix<double>& H) {
  const Eigen::Index n = H.rows();
  if (n == 0) return 0.0;
  if (n <= kDenseLimit) return symmetric_eigenvalues(Eigen::MatrixXd(H)).cwiseAbs().maxCoeff();
  Eigen::MatrixXd V(n, n);  // columns filled as the Krylov space grows
  Eigen::VectorXd alpha(n), beta(n), w(n);
  V.col(0) = start_vector(n);
  double radius = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    w = H * V.col(k);
    alpha(k) = V.col(k).dot(w);
    // Full reorthogonalisation (twice): exact arithmetic's three-term recurrence loses
    // orthogonality as Ritz values converge, which would duplicate them.
    for (int pass = 0; pass < 2; ++pass)
      w -= V.leftCols(k + 1) * (V.leftCols(k + 1).transpose() * w);
    beta(k) = w.norm();
    const Eigen::Index m = k + 1;
    const SymmetricEigen tri = tridiagonal_eigen(alpha.head(m), beta.head(m - 1));
    const Eigen::VectorXd& theta = tri.values;
    radius = std::max(std::abs(theta(0)), std::abs(theta(m - 1)));
    // Residual of Ritz pair i: |beta_k * (last component of its eigenvector of T)|.
    const double r_low = std::abs(beta(k) * tri.vectors(m - 1, 0));
    const double r_high = std::abs(beta(k) * tri.vectors(m - 1, m - 1));
    // An invariant Krylov space (beta = 0) holds every eigenvalue the start vector meets.
    if (m == n || beta(k) <= kResidual * std::max(radius, 1e-300)) break;
    if (std::max(r_low, r_high) <= kResidual * radius && m >= 4) break;
    V.col(m) = w / beta(k);
  }
  return radius;
}

}  // namespace coordkit::classify
