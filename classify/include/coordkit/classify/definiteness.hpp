#pragma once
// Dense second-order evidence: the smallest eigenvalue of a symmetric matrix restricted to a set
// of coordinates or to the column space of a basis. Positive definiteness is decided against a
// tolerance relative to the matrix's scale, and the eigenvalue is kept as evidence.
#include <Eigen/Dense>
#include <vector>

namespace coordkit::classify {

struct Definiteness {
  double min_eigenvalue = 0.0;
  double max_abs_eigenvalue = 0.0;
  bool positive_definite = false;
};

struct DefinitenessSettings {
  // A matrix is positive definite when its smallest eigenvalue exceeds
  // relative_tolerance * max(1, largest |eigenvalue|).
  double relative_tolerance = 1e-9;
};

// Symmetric H restricted to the rows and columns in `indices` (the directions that move only
// those coordinates). An empty index set is positive definite by convention (nothing to test).
Definiteness definiteness_on(const Eigen::MatrixXd& H, const std::vector<int>& indices,
                             const DefinitenessSettings& s = {});
// Symmetric H on the column space of Z: the eigenvalues of Z' H Z (Z with orthonormal columns).
Definiteness definiteness_on_basis(const Eigen::MatrixXd& H, const Eigen::MatrixXd& Z,
                                   const DefinitenessSettings& s = {});
// Orthonormal basis of the null space of A (rows are constraint gradients), by a full-pivot QR
// of A' (rank decided by `rank_tolerance` relative to the largest pivot).
Eigen::MatrixXd null_space_basis(const Eigen::MatrixXd& A, double rank_tolerance = 1e-10);

}  // namespace coordkit::classify
