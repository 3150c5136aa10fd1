#pragma once
// Compressed-row sparsity pattern shared by gradients, Jacobians and Hessians.
#include <Eigen/Dense>
#include <span>
#include <vector>

namespace coordkit::problems {

struct SparsePattern {
  int rows = 0, cols = 0;
  std::vector<int> row_start{0};  // size rows + 1
  std::vector<int> col;           // column of each entry, ascending within a row
  size_t nnz() const { return col.size(); }
  // Position of (r, c) among the entries, or -1 when it is a structural zero.
  int find(int r, int c) const;
};

// Compressed-column pattern: the storage order of Eigen's default (column-major) sparse matrix,
// so that values in this order are that matrix's value array.
struct ColumnPattern {
  int rows = 0, cols = 0;
  std::vector<int> col_start{0};  // size cols + 1
  std::vector<int> row;           // row of each entry, ascending within a column
  size_t nnz() const { return row.size(); }
};

// Dense copy of a pattern's values; `symmetric_lower` mirrors a lower triangle.
Eigen::MatrixXd to_dense(const SparsePattern& p, std::span<const double> values,
                         bool symmetric_lower = false);

}  // namespace coordkit::problems
