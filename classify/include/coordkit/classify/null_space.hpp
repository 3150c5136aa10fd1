#pragma once
// An orthonormal basis of the null space of a sparse constraint Jacobian, condensed first: a
// column that appears in one remaining row only (a singleton: the next state of a dynamics row,
// which no other active row touches) is solved for from that row, so each dynamics row removes a
// state and the states follow the free variables (controls) by a recursion through the rows. The
// rows left over (the active inequalities) are a small dense system on the free variables, whose
// null space a QR gives; the result is orthonormalised. For the constrained formulation this
// costs O(n k^2) with k the null space's dimension instead of the O(n r^2) of a QR of all rows.
// An active inequality on states stops that recursion from the end at its stage (its states are
// in two rows); given which columns are controls, the rows are also solved forward from them
// (each dynamics row for its next state), and the elimination that solves for more is taken.
#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <vector>

namespace coordkit::classify {

// Same subspace as null_space_basis(Eigen::MatrixXd(A), rank_tolerance) (definiteness.hpp) and an
// orthonormal basis of it. A pivot is taken only when it is at least `pivot_threshold` times its
// row's largest entry, so the recursion does not amplify rounding. `control`: one flag per column
// (empty: not known).
Eigen::MatrixXd condensed_null_space_basis(const Eigen::SparseMatrix<double>& A,
                                           double rank_tolerance = 1e-10,
                                           double pivot_threshold = 0.1,
                                           const std::vector<char>& control = {});

}  // namespace coordkit::classify
