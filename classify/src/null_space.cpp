#include "coordkit/classify/null_space.hpp"

#include <cmath>
#include <vector>

#include "coordkit/classify/definiteness.hpp"

namespace coordkit::classify {

namespace {

using RowMajor = Eigen::SparseMatrix<double, Eigen::RowMajor>;

// Which rows solve for which variables: (row, column) in an order in which each pivot's row
// reads only free variables and pivots resolved before it.
struct Elimination {
  std::vector<char> row_done, pivot;
  std::vector<std::pair<Eigen::Index, Eigen::Index>> resolve;
};

// Singleton columns, eliminated with their row while acceptable pivots remain, among the columns
// with `allowed` set. A pivot row's other columns are free or are eliminated later (an earlier
// pivot column had left every remaining row), so these pivots are resolved in reverse order,
// after those already in `e`.
void eliminate_singleton_columns(const Eigen::SparseMatrix<double>& A, const RowMajor& rows,
                                 const std::vector<double>& row_max, double pivot_threshold,
                                 const std::vector<char>& allowed, Elimination& e) {
  const Eigen::Index n = A.cols(), m = A.rows();
  std::vector<int> count(static_cast<size_t>(n), 0);  // remaining rows per column
  for (Eigen::Index i = 0; i < m; ++i)
    if (!e.row_done[static_cast<size_t>(i)])
      for (RowMajor::InnerIterator it(rows, i); it; ++it)
        if (it.value() != 0.0) ++count[static_cast<size_t>(it.col())];
  std::vector<std::pair<Eigen::Index, Eigen::Index>> order;
  std::vector<Eigen::Index> queue;
  for (Eigen::Index c = 0; c < n; ++c)
    if (count[static_cast<size_t>(c)] == 1) queue.push_back(c);
  while (!queue.empty()) {
    const Eigen::Index c = queue.back();
    queue.pop_back();
    if (e.pivot[static_cast<size_t>(c)] || !allowed[static_cast<size_t>(c)] ||
        count[static_cast<size_t>(c)] != 1)
      continue;
    Eigen::Index row = -1;
    double value = 0.0;
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, c); it; ++it)
      if (it.value() != 0.0 && !e.row_done[static_cast<size_t>(it.row())]) {
        row = it.row();
        value = it.value();
      }
    if (row < 0 || std::abs(value) < pivot_threshold * row_max[static_cast<size_t>(row)]) continue;
    e.row_done[static_cast<size_t>(row)] = 1;
    e.pivot[static_cast<size_t>(c)] = 1;
    order.emplace_back(row, c);
    for (RowMajor::InnerIterator it(rows, row); it; ++it)
      if (it.value() != 0.0 && it.col() != c && --count[static_cast<size_t>(it.col())] == 1)
        queue.push_back(it.col());
  }
  e.resolve.insert(e.resolve.end(), order.rbegin(), order.rend());
}

// Forward from the controls: a row with one nonzero fixes its variable at 0; then a row whose
// variables are all controls or solved for except one (a dynamics row for its next state, once
// the states before it follow the controls) solves for that one, in order. An active inequality
// on states blocks the singleton columns of every stage before it (its states are in two rows);
// forward, the dynamics rows all solve for their states and only the inequalities are left. Then
// singleton columns among the states that are left. Controls are never solved for here, so the
// forward pivots read only controls and earlier pivots.
Elimination forward_from_controls(const Eigen::SparseMatrix<double>& A, const RowMajor& rows,
                                  const std::vector<double>& row_max, double pivot_threshold,
                                  const std::vector<char>& control) {
  const Eigen::Index n = A.cols(), m = A.rows();
  Elimination e{std::vector<char>(static_cast<size_t>(m), 0),
                std::vector<char>(static_cast<size_t>(n), 0),
                {}};
  for (Eigen::Index i = 0; i < m; ++i) {
    Eigen::Index only = -1;
    int entries = 0;
    for (RowMajor::InnerIterator it(rows, i); it; ++it)
      if (it.value() != 0.0) {
        only = it.col();
        ++entries;
      }
    if (entries == 1 && !e.pivot[static_cast<size_t>(only)]) {
      e.row_done[static_cast<size_t>(i)] = 1;
      e.pivot[static_cast<size_t>(only)] = 1;
      e.resolve.emplace_back(i, only);
    }
  }
  auto unknown = [&](Eigen::Index c) {
    return !control[static_cast<size_t>(c)] && !e.pivot[static_cast<size_t>(c)];
  };
  std::vector<int> unknowns(static_cast<size_t>(m), 0);  // per remaining row
  std::vector<Eigen::Index> queue;
  for (Eigen::Index i = 0; i < m; ++i) {
    if (e.row_done[static_cast<size_t>(i)]) continue;
    for (RowMajor::InnerIterator it(rows, i); it; ++it)
      if (it.value() != 0.0 && unknown(it.col())) ++unknowns[static_cast<size_t>(i)];
    if (unknowns[static_cast<size_t>(i)] == 1) queue.push_back(i);
  }
  // First in, first out: a chain is followed stage by stage.
  for (size_t next = 0; next < queue.size(); ++next) {
    const Eigen::Index row = queue[next];
    if (e.row_done[static_cast<size_t>(row)] || unknowns[static_cast<size_t>(row)] != 1) continue;
    Eigen::Index c = -1;
    double value = 0.0;
    for (RowMajor::InnerIterator it(rows, row); it; ++it)
      if (it.value() != 0.0 && unknown(it.col())) {
        c = it.col();
        value = it.value();
      }
    if (std::abs(value) < pivot_threshold * row_max[static_cast<size_t>(row)]) continue;
    e.row_done[static_cast<size_t>(row)] = 1;
    e.pivot[static_cast<size_t>(c)] = 1;
    e.resolve.emplace_back(row, c);
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, c); it; ++it)
      if (it.value() != 0.0 && !e.row_done[static_cast<size_t>(it.row())] &&
          --unknowns[static_cast<size_t>(it.row())] == 1)
        queue.push_back(it.row());
  }
  std::vector<char> states(static_cast<size_t>(n));
  for (Eigen::Index c = 0; c < n; ++c)
    states[static_cast<size_t>(c)] = !control[static_cast<size_t>(c)];
  eliminate_singleton_columns(A, rows, row_max, pivot_threshold, states, e);
  return e;
}

}  // namespace

Eigen::MatrixXd condensed_null_space_basis(const Eigen::SparseMatrix<double>& A,
                                           double rank_tolerance, double pivot_threshold,
                                           const std::vector<char>& control) {
  const Eigen::Index n = A.cols(), m = A.rows();
  if (m == 0) return Eigen::MatrixXd::Identity(n, n);
  const RowMajor rows(A);
  auto row_entries = [&](Eigen::Index i) { return RowMajor::InnerIterator(rows, i); };
  std::vector<double> row_max(static_cast<size_t>(m), 0.0);  // each row's largest entry
  for (Eigen::Index i = 0; i < m; ++i)
    for (auto it = row_entries(i); it; ++it)
      row_max[static_cast<size_t>(i)] =
          std::max(row_max[static_cast<size_t>(i)], std::abs(it.value()));

  Elimination e{std::vector<char>(static_cast<size_t>(m), 0),
                std::vector<char>(static_cast<size_t>(n), 0),
                {}};
  eliminate_singleton_columns(A, rows, row_max, pivot_threshold,
                              std::vector<char>(static_cast<size_t>(n), 1), e);
  // With the controls known, forward from them when that solves for more variables.
  if (static_cast<Eigen::Index>(control.size()) == n) {
    Elimination forward = forward_from_controls(A, rows, row_max, pivot_threshold, control);
    if (forward.resolve.size() > e.resolve.size()) e = std::move(forward);
  }
  const std::vector<char>& row_done = e.row_done;
  const std::vector<char>& pivot = e.pivot;

  // Every variable as a combination of the free ones (Z0, n x f), pivot by pivot.
  std::vector<Eigen::Index> free_index(static_cast<size_t>(n), -1);
  Eigen::Index f = 0;
  for (Eigen::Index c = 0; c < n; ++c)
    if (!pivot[static_cast<size_t>(c)]) free_index[static_cast<size_t>(c)] = f++;
  Eigen::MatrixXd Z0 = Eigen::MatrixXd::Zero(n, f);
  for (Eigen::Index c = 0; c < n; ++c)
    if (free_index[static_cast<size_t>(c)] >= 0) Z0(c, free_index[static_cast<size_t>(c)]) = 1.0;
  for (const auto& [row, c] : e.resolve) {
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
