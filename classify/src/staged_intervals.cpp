#include "coordkit/classify/staged_intervals.hpp"

#include <algorithm>

#include "coordkit/classify/symmetric_matrices.hpp"

namespace coordkit::classify {

namespace {

using Matrix = Eigen::MatrixXd;
using Eigen::Index;

// The block (i, j), i > j, of a symmetric matrix assembled from blocks.
struct Lower {
  int i, j;
  Matrix value;
};

Matrix assemble(const std::vector<const Matrix*>& diagonal, const std::vector<Lower>& lower) {
  std::vector<Index> offset(diagonal.size() + 1, 0);
  for (size_t k = 0; k < diagonal.size(); ++k) offset[k + 1] = offset[k] + diagonal[k]->rows();
  Matrix K = Matrix::Zero(offset.back(), offset.back());
  for (size_t k = 0; k < diagonal.size(); ++k)
    K.block(offset[k], offset[k], diagonal[k]->rows(), diagonal[k]->rows()) = *diagonal[k];
  for (const Lower& b : lower) {
    const auto i = static_cast<size_t>(b.i), j = static_cast<size_t>(b.j);
    K.block(offset[i], offset[j], b.value.rows(), b.value.cols()) = b.value;
    K.block(offset[j], offset[i], b.value.cols(), b.value.rows()) = b.value.transpose();
  }
  return K;
}

// The Schur complement of K onto its leading `keep` rows; *ok is false when the trailing block
// (the part eliminated) is not positive definite.
Matrix schur_onto_leading(const Matrix& K, Index keep, bool* ok) {
  const Index r = K.rows() - keep;
  *ok = true;
  if (r == 0) return K;
  const Cholesky llt(K.bottomRightCorner(r, r));
  if (!llt.ok()) {
    *ok = false;
    return Matrix();
  }
  const Matrix S = K.topLeftCorner(keep, keep) -
                   K.topRightCorner(keep, r) * llt.solve(K.bottomLeftCorner(r, keep));
  return 0.5 * (S + S.transpose());
}

bool positive_definite_matrix(const Matrix& K) { return cholesky_succeeds(K); }

}  // namespace

std::optional<StagedIntervalTest> StagedIntervalTest::build(
    const Eigen::SparseMatrix<double>& H, const std::vector<const Eigen::SparseMatrix<double>*>& C,
    double tau, double delta, const StageLayout& layout) {
  const auto n = static_cast<size_t>(H.rows());
  const int N = layout.stages;
  if (N < 2 || layout.stage.size() != n || layout.control.size() != n || !(delta > 0))
    return std::nullopt;
  StagedIntervalTest t;
  t.stages_ = N;
  const auto blocks = static_cast<size_t>(N) + 1;
  std::vector<std::vector<int>> members(blocks);
  std::vector<Index> position(n, 0);
  for (int pass = 0; pass < 2; ++pass)  // states first, then controls
    for (size_t v = 0; v < n; ++v) {
      const int s = layout.stage[v];
      if (s < 1 || s > N) return std::nullopt;
      if ((layout.control[v] != 0) != (pass == 1)) continue;
      position[v] = static_cast<Index>(members[static_cast<size_t>(s)].size());
      members[static_cast<size_t>(s)].push_back(static_cast<int>(v));
    }
  t.states_.assign(blocks, 0);
  t.diag_.assign(blocks, Matrix());
  t.coupling_.assign(blocks, Matrix());
  for (int k = 1; k <= N; ++k) {
    const auto& m = members[static_cast<size_t>(k)];
    t.states_[static_cast<size_t>(k)] = std::count_if(
        m.begin(), m.end(), [&](int v) { return layout.control[static_cast<size_t>(v)] == 0; });
    t.diag_[static_cast<size_t>(k)] =
        Matrix::Zero(static_cast<Index>(m.size()), static_cast<Index>(m.size()));
    t.diag_[static_cast<size_t>(k)].diagonal().array() -= tau;
    if (k < N)
      t.coupling_[static_cast<size_t>(k)] =
          Matrix::Zero(static_cast<Index>(members[static_cast<size_t>(k) + 1].size()),
                       static_cast<Index>(m.size()));
  }
  // M's entry (r, c): within a stage into its block, across neighbouring stages into the coupling
  // (the later stage's row; the mirrored entry is implied).
  auto add = [&](int r, int c, double value) {
    const int sr = layout.stage[static_cast<size_t>(r)], sc = layout.stage[static_cast<size_t>(c)];
    const Index pr = position[static_cast<size_t>(r)], pc = position[static_cast<size_t>(c)];
    if (sr == sc)
      t.diag_[static_cast<size_t>(sr)](pr, pc) += value;
    else if (sr == sc + 1)
      t.coupling_[static_cast<size_t>(sc)](pr, pc) += value;
    else if (sc != sr + 1)
      return false;
    return true;
  };
  for (int k = 0; k < H.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(H, k); it; ++it)
      if (!add(static_cast<int>(it.row()), static_cast<int>(it.col()), it.value()))
        return std::nullopt;
  std::vector<std::pair<int, double>> entries;
  for (const Eigen::SparseMatrix<double>* matrix : C) {
    if (static_cast<size_t>(matrix->cols()) != n) return std::nullopt;
    const Eigen::SparseMatrix<double, Eigen::RowMajor> rows(*matrix);
    for (Index r = 0; r < rows.rows(); ++r) {
      entries.clear();
      double norm2 = 0;
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(rows, r); it; ++it)
        if (it.value() != 0.0) {
          entries.emplace_back(static_cast<int>(it.col()), it.value());
          norm2 += it.value() * it.value();
        }
      for (const auto& [ci, vi] : entries)
        for (const auto& [cj, vj] : entries)
          if (!add(ci, cj, vi * vj / (norm2 * delta))) return std::nullopt;
    }
  }

  // The stages without controls from either end: states only, eliminated once.
  t.prefix_.assign(blocks, Matrix());
  t.suffix_.assign(blocks, Matrix());
  t.prefix_ok_.assign(blocks, 0);
  t.suffix_ok_.assign(blocks, 0);
  t.prefix_[1] = t.diag(1, false);
  t.prefix_ok_[1] = 1;
  for (int k = 1; k < N; ++k) {
    const auto next = static_cast<size_t>(k) + 1;
    const Matrix d = t.diag(k + 1, false);
    bool ok = false;
    t.prefix_[next] =
        schur_onto_leading(assemble({&d, &t.prefix_[static_cast<size_t>(k)]},
                                    {{1, 0, t.coupling(k, false, false).transpose()}}),
                           d.rows(), &ok);
    t.prefix_ok_[next] = t.prefix_ok_[static_cast<size_t>(k)] && ok;
    if (!ok) t.prefix_[next] = d;  // any value: nothing behind a failed step is used
  }
  t.suffix_[static_cast<size_t>(N)] = t.diag(N, false);
  t.suffix_ok_[static_cast<size_t>(N)] = 1;
  for (int k = N - 1; k >= 1; --k) {
    const auto here = static_cast<size_t>(k);
    const Matrix d = t.diag(k, false);
    bool ok = false;
    t.suffix_[here] = schur_onto_leading(
        assemble({&d, &t.suffix_[here + 1]}, {{1, 0, t.coupling(k, false, false)}}), d.rows(), &ok);
    t.suffix_ok_[here] = t.suffix_ok_[here + 1] && ok;
    if (!ok) t.suffix_[here] = d;
  }
  t.front_.assign(blocks, Reduced());
  t.back_.assign(blocks, Reduced());
  return t;
}

Index StagedIntervalTest::dim(int k, bool in) const {
  return in ? diag_[static_cast<size_t>(k)].rows() : states_[static_cast<size_t>(k)];
}

Eigen::MatrixXd StagedIntervalTest::diag(int k, bool in) const {
  const Index d = dim(k, in);
  return diag_[static_cast<size_t>(k)].topLeftCorner(d, d);
}

Eigen::MatrixXd StagedIntervalTest::coupling(int k, bool in_k, bool in_next) const {
  return coupling_[static_cast<size_t>(k)].topLeftCorner(dim(k + 1, in_next), dim(k, in_k));
}

StagedIntervalTest::Ends StagedIntervalTest::single(int k) const { return {k, k, diag(k, true)}; }

StagedIntervalTest::Ends StagedIntervalTest::extend_right(const Ends& e) const {
  const int b = e.b + 1;
  if (!e.ok) return {e.a, b, Matrix(), false};
  const Matrix d = diag(b, true);
  if (e.a == e.b) return {e.a, b, assemble({&e.S, &d}, {{1, 0, coupling(e.b, true, true)}}), true};
  const Index da = dim(e.a, true), db = dim(e.b, true);
  const Matrix Saa = e.S.topLeftCorner(da, da), Sbb = e.S.bottomRightCorner(db, db);
  // Blocks a and b + 1 kept, b (the old end) eliminated.
  bool ok = false;
  Matrix S = schur_onto_leading(
      assemble({&Saa, &d, &Sbb}, {{2, 0, e.S.bottomLeftCorner(db, da)},
                                  {2, 1, coupling(e.b, true, true).transpose()}}),
      da + d.rows(), &ok);
  return {e.a, b, std::move(S), ok};
}

StagedIntervalTest::Ends StagedIntervalTest::extend_left(const Ends& e) const {
  const int a = e.a - 1;
  if (!e.ok) return {a, e.b, Matrix(), false};
  const Matrix d = diag(a, true);
  if (e.a == e.b) return {a, e.b, assemble({&d, &e.S}, {{1, 0, coupling(a, true, true)}}), true};
  const Index da = dim(e.a, true), db = dim(e.b, true);
  const Matrix Saa = e.S.topLeftCorner(da, da), Sbb = e.S.bottomRightCorner(db, db);
  // Blocks a - 1 and b kept, a (the old end) eliminated.
  bool ok = false;
  Matrix S = schur_onto_leading(assemble({&d, &Sbb, &Saa}, {{2, 0, coupling(a, true, true)},
                                                            {2, 1, e.S.topRightCorner(da, db)}}),
                                d.rows() + db, &ok);
  return {a, e.b, std::move(S), ok};
}

StagedIntervalTest::Reduced StagedIntervalTest::front_of(const Ends& e) const {
  if (!e.ok || (e.a > 1 && !prefix_ok_[static_cast<size_t>(e.a) - 1])) return {Matrix(), false};
  const Index da = dim(e.a, true), db = dim(e.b, true);
  const Matrix Sbb = e.S.bottomRightCorner(db, db), Saa = e.S.topLeftCorner(da, da);
  std::vector<const Matrix*> nodes = {&Sbb};
  std::vector<Lower> lower;
  int node_a = 0;
  if (e.a < e.b) {
    nodes.push_back(&Saa);
    lower.push_back({1, 0, e.S.topRightCorner(da, db)});
    node_a = 1;
  }
  if (e.a > 1) {
    nodes.push_back(&prefix_[static_cast<size_t>(e.a) - 1]);
    lower.push_back(
        {static_cast<int>(nodes.size()) - 1, node_a, coupling(e.a - 1, false, true).transpose()});
  }
  bool ok = false;
  Matrix S = schur_onto_leading(assemble(nodes, lower), db, &ok);
  return {std::move(S), ok};
}

StagedIntervalTest::Reduced StagedIntervalTest::back_of(const Ends& e) const {
  const auto after = static_cast<size_t>(e.b) + 1;
  if (!e.ok || !suffix_ok_[after]) return {Matrix(), false};
  const Index da = dim(e.a, true), db = dim(e.b, true);
  const Matrix Saa = e.S.topLeftCorner(da, da), Sbb = e.S.bottomRightCorner(db, db);
  std::vector<const Matrix*> nodes = {&Saa};
  std::vector<Lower> lower;
  int node_b = 0;
  if (e.b > e.a) {
    nodes.push_back(&Sbb);
    lower.push_back({1, 0, e.S.bottomLeftCorner(db, da)});
    node_b = 1;
  }
  nodes.push_back(&suffix_[after]);
  lower.push_back({static_cast<int>(nodes.size()) - 1, node_b, coupling(e.b, true, false)});
  bool ok = false;
  Matrix S = schur_onto_leading(assemble(nodes, lower), da, &ok);
  return {std::move(S), ok};
}

void StagedIntervalTest::rebuild(int s, int e) {
  lo_ = s;
  mid_ = top_ = e;
  Ends cur = single(e);
  front_[static_cast<size_t>(e)] = front_of(cur);
  for (int i = e - 1; i >= s; --i) {
    cur = extend_left(cur);
    front_[static_cast<size_t>(i)] = front_of(cur);
  }
}

bool StagedIntervalTest::positive_definite(int s, int e) {
  if (s < 1 || e < s || e >= stages_) return false;
  if (lo_ == 0 || s < lo_ || s > mid_ || e < mid_) rebuild(s, e);
  while (top_ < e) {
    back_ends_ = top_ == mid_ ? single(mid_ + 1) : extend_right(back_ends_);
    ++top_;
    back_[static_cast<size_t>(top_)] = back_of(back_ends_);
  }
  const Reduced& f = front_[static_cast<size_t>(s)];
  if (!f.ok) return false;
  const auto right = static_cast<size_t>(mid_) + 1;
  if (e == mid_)  // nothing of S after mid: the suffix follows
    return suffix_ok_[right] &&
           positive_definite_matrix(
               assemble({&f.S, &suffix_[right]}, {{1, 0, coupling(mid_, true, false)}}));
  const Reduced& b = back_[static_cast<size_t>(e)];
  return b.ok &&
         positive_definite_matrix(assemble({&f.S, &b.S}, {{1, 0, coupling(mid_, true, true)}}));
}

}  // namespace coordkit::classify
