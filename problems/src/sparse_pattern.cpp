#include "coordkit/problems/sparse_pattern.hpp"

#include <algorithm>

namespace coordkit::problems {

int SparsePattern::find(int r, int c) const {
  const auto begin = col.begin() + row_start[static_cast<size_t>(r)];
  const auto end = col.begin() + row_start[static_cast<size_t>(r) + 1];
  const auto it = std::lower_bound(begin, end, c);
  return it != end && *it == c ? static_cast<int>(it - col.begin()) : -1;
}

Eigen::MatrixXd to_dense(const SparsePattern& p, std::span<const double> values,
                         bool symmetric_lower) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(p.rows, p.cols);
  for (int r = 0; r < p.rows; ++r) {
    for (int k = p.row_start[static_cast<size_t>(r)]; k < p.row_start[static_cast<size_t>(r) + 1];
         ++k) {
      const int c = p.col[static_cast<size_t>(k)];
      m(r, c) = values[static_cast<size_t>(k)];
      if (symmetric_lower) m(c, r) = values[static_cast<size_t>(k)];
    }
  }
  return m;
}

}  // namespace coordkit::problems
