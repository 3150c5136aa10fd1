#include "coordkit/classify/definiteness.hpp"

#include <algorithm>
#include <cmath>

#include "coordkit/classify/symmetric_matrices.hpp"

namespace coordkit::classify {

namespace {
Definiteness of_symmetric(const Eigen::MatrixXd& M, const DefinitenessSettings& s) {
  Definiteness d;
  if (M.rows() == 0) {
    d.positive_definite = true;
    return d;
  }
  const Eigen::VectorXd ev = symmetric_eigenvalues(M);
  d.min_eigenvalue = ev.minCoeff();
  d.max_abs_eigenvalue = ev.cwiseAbs().maxCoeff();
  d.positive_definite =
      d.min_eigenvalue > s.relative_tolerance * std::max(1.0, d.max_abs_eigenvalue);
  return d;
}
}  // namespace

Definiteness definiteness_on(const Eigen::MatrixXd& H, const std::vector<int>& indices,
                             const DefinitenessSettings& s) {
  const auto k = static_cast<Eigen::Index>(indices.size());
  Eigen::MatrixXd sub(k, k);
  for (Eigen::Index i = 0; i < k; ++i)
    for (Eigen::Index j = 0; j < k; ++j)
      sub(i, j) = H(indices[static_cast<size_t>(i)], indices[static_cast<size_t>(j)]);
  return of_symmetric(sub, s);
}

Definiteness definiteness_on_basis(const Eigen::MatrixXd& H, const Eigen::MatrixXd& Z,
                                   const DefinitenessSettings& s) {
  const Eigen::MatrixXd R = Z.transpose() * H * Z;
  return of_symmetric(0.5 * (R + R.transpose()), s);
}

Eigen::MatrixXd null_space_basis(const Eigen::MatrixXd& A, double rank_tolerance) {
  const Eigen::Index n = A.cols();
  if (A.rows() == 0) return Eigen::MatrixXd::Identity(n, n);
  // Column pivoting reveals the rank as reliably here and costs a fraction of full pivoting; only
  // the last n - r columns of Q are formed, from the r reflectors that span range(A').
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A.transpose());
  qr.setThreshold(rank_tolerance);
  const Eigen::Index r = qr.rank();
  Eigen::MatrixXd Z = Eigen::MatrixXd::Identity(n, n).rightCols(n - r);
  Z.applyOnTheLeft(qr.householderQ().setLength(r));
  return Z;
}

}  // namespace coordkit::classify
