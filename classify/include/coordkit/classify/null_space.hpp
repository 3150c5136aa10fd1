#pragma once
// An orthonormal basis of the null space of a sparse constraint Jacobian, condensed first: a
// column that appears in one remaining row only (a singleton: the next state of a dynamics row,
// which no other active row touches) is solved for from that row, so each dynamics row removes a
// state and the states follow the free variables (controls) by a recursion through the rows. The
// rows left over (the active inequalities) are a small dense system on the free variables, whose
// null space a QR gives; the result is orthonormalised. For the constrained formulation this
// costs O(n k^2) with k the null space's dimension instead of the O(n r^2) of a QR of all rows.
#include <Eigen/Dense>
#include <Eigen/SparseCore>

namespace coordkit::classify {

// Same subspace as null_space_basis(Eigen::MatrixXd(A), rank_tolerance) (definiteness.hpp) and an
// orthonormal basis of it. A pivot is taken only when it is at least `pivot_threshold` times its
// row's largest entry, so the recursion does not amplify rounding.
Eigen::MatrixXd condensed_null_space_basis(const Eigen::SparseMatrix<double>& A,
                                           double rank_tolerance = 1e-10,
                                           double pivot_threshold = 0.1);

}  // namespace coordkit::classify
