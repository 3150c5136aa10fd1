#pragma once
// The largest |eigenvalue| of a symmetric matrix: the scale of the relative tolerance of the
// second-order tests.
#include <Eigen/SparseCore>

namespace coordkit::classify {

// Exact (a dense symmetric eigensolver) up to 64 rows. Above, Lanczos with full
// reorthogonalisation from a fixed start, run until both extreme Ritz values have residuals below
// 1e-13 of the largest one, or the Krylov space is invariant (it then holds every eigenvalue
// the start meets): the same number to about
// 12 digits at O(k nnz + k^2 n) for k steps, where the dense solver costs O(n^3) (9 % of the
// three-robot analysis at n = 180).
double spectral_radius(const Eigen::SparseMatrix<double>& H);

}  // namespace coordkit::classify
