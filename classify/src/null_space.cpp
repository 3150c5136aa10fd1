#include "coordkit/classify/null_space.hpp"

#include <cmath>
#include <vector>

#include "coordkit/classify/definiteness.hpp"

namespace coordkit::classify {

Eigen::MatrixXd condensed_null_space_basis(const Eigen::SparseMatrix<double>& A,
                                           double rank_tolerance, double pivot_threshold) {
  const Eigen::Index n = A.cols(), m = A.rows();
  if (m == 0) return Eigen::MatrixXd::Identity(n, n);
  const Eigen::SparseMatrix<double, Eigen::RowMajor> rows(A);
  auto row_entries = [&](Eigen::Index i) {
    return Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator(rows, i);
  };
  // Remaining rows per column (explicit zeros do not count) and each row's largest entry.
  std::vector<int> count(static_cast<size_t>(n), 0);
  std::vector<double> row_max(static_cast<size_t>(m), 0.0);
  for (Eigen::Index i = 0; i < m; ++i)
    for (auto it = row_entries(i); it; ++it)
      if (it.value() != 0.0) {
        ++count[static_cast<size_t>(it.col())];
        row_max[static_cast<size_t>(i)] =
            std::max(row_max[static_cast<size_t>(i)], std::abs(it.value()));
      }

  // Singleton columns, eliminated with their row while acceptable pivots remain.
  std::vector<char> row_done(static_cast<size_t>(m), 0), pivot(static_cast<size_t>(n), 0);
  std::vector<std::pair<Eigen::Index, Eigen::Index>> order;  // (row, column) per elimination
  std::vector<Eigen::Index> queue;
  for (Eigen::Index c = 0; c < n; ++c)
    if (count[static_cast<size_t>(c)] == 1) queue.push_back(c);
  while (!queue.empty()) {
    const Eigen::Index c = queue.back();
    queue.pop_back();
    if (pivot[static_cast<size_t>(c)] || count[static_cast<size_t>(c)] != 1) continue;
    Eigen::Index row = -1;
    double value = 0.0;
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, c); it; ++it)
      if (it.value() != 0.0 && !row_done[static_cast<size_t>(it.row())]) {
        row = it.row();
        value = it.value();
      }
    if (row < 0 || std::abs(value) < pivot_threshold * row_max[static_cast<size_t>(row)]) continue;
    row_done[static_cast<size_t>(row)] = 1;
    pivot[static_cast<size_t>(c)] = 1;
    order.emplace_back(row, c);
    for (auto it = row_entries(row); it; ++it)
      if (it.value() != 0.0 && it.col() != c && --count[static_cast<size_t>(it.col())] == 1)
        queue.push_back(it.col());
  }

  // Every variable as a combination of the free ones (Z0, n x f). A pivot row's other columns
  // are free or were eliminated later (an earlier pivot column had left every remaining row), so
  // the pivots are resolved in reverse order.
  std::vector<Eigen::Index> free_index(static_cast<size_t>(n), -1);
  Eigen::Index f = 0;
  for (Eigen::Index c = 0; c < n; ++c)
    if (!pivot[static_cast<size_t>(c)]) free_index[static_cast<size_t>(c)] = f++;
  Eigen::MatrixXd Z0 = Eigen::MatrixXd::Zero(n, f);
  for (Eigen::Index c = 0; c < n; ++c)
    if (free_index[static_cast<size_t>(c)] >= 0) Z0(c, free_index[static_cast<size_t>(c)]) = 1.0;
  for (auto k = order.rbegin(); k != order.rend(); ++k) {
    const auto [row, c] = *k;
    double a = 0.0;
    Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(f);
    for (auto it = row_entries(row); it; ++it) {
      if (it.col() == c) {
        a = it.value();
      } else if (it.value() != 0.0) {
        sum += it.value() * Z0.row(it.col());
      }
    }
    Z0.row(c) = -sum / a;
  }

  // The rows left over, on the free variables; their null space; back to all variables.
  std::vector<Eigen::Index> rest;
  for (Eigen::Index i = 0; i < m; ++i)
    if (!row_done[static_cast<size_t>(i)]) rest.push_back(i);
  Eigen::MatrixXd Z = Z0;
  if (!rest.empty()) {
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rest.size()), f);
    for (size_t k = 0; k < rest.size(); ++k)
      for (auto it = row_entries(rest[k]); it; ++it)
        M.row(static_cast<Eigen::Index>(k)) += it.value() * Z0.row(it.col());
    Z = Z0 * null_space_basis(M, rank_tolerance);
  }
  const Eigen::Index k = Z.cols();
  if (k == 0) return Eigen::MatrixXd(n, 0);
  // Z has full column rank (identity rows for the free variables, orthonormal N): its thin Q.
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Z);
  return qr.householderQ() * Eigen::MatrixXd::Identity(n, k);
}

}  // namespace coordkit::classify
