#include "coordkit/classify/cone.hpp"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>

#include "coordkit/classify/definiteness.hpp"
#include "coordkit/classify/null_space.hpp"
#include "coordkit/classify/symmetric_matrices.hpp"

namespace coordkit::classify {

const char* to_string(ConeRoute r) {
  switch (r) {
    case ConeRoute::Auto:
      return "auto";
    case ConeRoute::Dense:
      return "dense";
    case ConeRoute::Sparse:
      return "sparse";
    case ConeRoute::Staged:
      return "staged";
  }
  return "?";
}

const char* to_string(ConeAnswer a) {
  switch (a) {
    case ConeAnswer::PositiveDefinite:
      return "positive definite";
    case ConeAnswer::NotPositiveDefinite:
      return "not positive definite";
    case ConeAnswer::Inconclusive:
      return "inconclusive";
  }
  return "?";
}

std::string ConeSettings::validate() const {
  if (dense_limit < 0) return "dense_limit must be >= 0";
  if (!(regularization > 0 && regularization < 1e-2))
    return "regularization = " + std::to_string(regularization) + " must be in (0, 0.01)";
  if (max_weak < 0 || max_weak > 20) return "max_weak must be in [0, 20]";
  return {};
}

namespace {

SparseMatrix select(const SparseMatrix& M, const std::vector<int>& col_map, int new_cols,
                    const std::vector<int>* row_map, int new_rows, bool drop_empty_rows) {
  std::vector<Eigen::Triplet<double>> t;
  std::vector<int> row_of(static_cast<size_t>(M.rows()), -1);
  if (row_map) row_of = *row_map;
  std::vector<char> has(static_cast<size_t>(M.rows()), 0);
  for (int k = 0; k < M.outerSize(); ++k) {
    const int c = col_map[static_cast<size_t>(k)];
    if (c < 0) continue;
    for (SparseMatrix::InnerIterator it(M, k); it; ++it)
      if (it.value() != 0.0) has[static_cast<size_t>(it.row())] = 1;
  }
  if (!row_map) {
    int next = 0;
    for (size_t r = 0; r < row_of.size(); ++r)
      if (!drop_empty_rows || has[r]) row_of[r] = next++;
    new_rows = next;
  }
  for (int k = 0; k < M.outerSize(); ++k) {
    const int c = col_map[static_cast<size_t>(k)];
    if (c < 0) continue;
    for (SparseMatrix::InnerIterator it(M, k); it; ++it) {
      const int r = row_of[static_cast<size_t>(it.row())];
      if (r >= 0) t.emplace_back(r, c, it.value());
    }
  }
  SparseMatrix out(new_rows, new_cols);
  out.setFromTriplets(t.begin(), t.end());
  return out;
}

SparseMatrix stack(const SparseMatrix& A, const SparseMatrix& B) {
  SparseMatrix C(A.rows() + B.rows(), std::max(A.cols(), B.cols()));
  std::vector<Eigen::Triplet<double>> t;
  for (int k = 0; k < A.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(A, k); it; ++it)
      t.emplace_back(it.row(), it.col(), it.value());
  for (int k = 0; k < B.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(B, k); it; ++it)
      t.emplace_back(A.rows() + it.row(), it.col(), it.value());
  C.setFromTriplets(t.begin(), t.end());
  return C;
}

// The weakly active constraints seen through the quadratic's minimum: v = B d ranges over the
// subspace R = B(null(A)) with orthonormal basis U (v = U u), and min { d'(H - tau I)d : A d = 0,
// B d = U u } = u'Su. The cone's part that matters is { u : U u >= 0 }.
struct Reduced {
  Eigen::MatrixXd U, S;
  double residual = 0.0;  // max |B d - U u| of the minimisers: ~0 unless the solves failed
};

// Extreme rays (columns, unit length) of the pointed cone { u : M u >= 0 } (M with full column
// rank k): each lies on k - 1 independent facets. Stops after `cap` rays (returns cap + 1 then).
Eigen::MatrixXd extreme_rays(const Eigen::MatrixXd& M, int cap) {
  const auto w = static_cast<int>(M.rows()), k = static_cast<int>(M.cols());
  std::vector<Eigen::VectorXd> rays;
  if (k == 0) return Eigen::MatrixXd(0, 0);  // only u = 0
  auto add = [&](const Eigen::VectorXd& u) {
    for (double sign : {1.0, -1.0}) {
      const Eigen::VectorXd v = sign * u.normalized();
      if ((M * v).minCoeff() < -1e-10) continue;
      if (std::none_of(rays.begin(), rays.end(),
                       [&](const Eigen::VectorXd& r) { return (r - v).norm() < 1e-8; }))
        rays.push_back(v);
    }
  };
  if (k == 1) {
    add(Eigen::VectorXd::Ones(1));
  } else {
    std::vector<int> pick(static_cast<size_t>(k - 1));
    for (int i = 0; i < k - 1; ++i) pick[static_cast<size_t>(i)] = i;
    while (k - 1 <= w && static_cast<int>(rays.size()) <= cap) {
      Eigen::MatrixXd F(k - 1, k);
      for (int i = 0; i < k - 1; ++i) F.row(i) = M.row(pick[static_cast<size_t>(i)]);
      Eigen::FullPivLU<Eigen::MatrixXd> lu(F);
      if (lu.rank() == k - 1) add(lu.kernel().col(0));
      int i = k - 2;  // next combination of k - 1 rows out of w
      while (i >= 0 && pick[static_cast<size_t>(i)] == w - (k - 1) + i) --i;
      if (i < 0) break;
      ++pick[static_cast<size_t>(i)];
      for (int j = i + 1; j < k - 1; ++j)
        pick[static_cast<size_t>(j)] = pick[static_cast<size_t>(j) - 1] + 1;
    }
  }
  Eigen::MatrixXd R(k, static_cast<Eigen::Index>(rays.size()));
  for (size_t j = 0; j < rays.size(); ++j) R.col(static_cast<Eigen::Index>(j)) = rays[j];
  return R;
}

// The dense route. Hs = H - tau I; Z spans null(A).
class DenseRoute {
 public:
  DenseRoute(const Cone& c, double tau, bool directions) : tau_(tau), directions_(directions) {
    Z_ = condensed_null_space_basis(c.A, 1e-10, 0.1, c.control);
    // H is sparse: H Z costs nnz(H) columns-of-Z operations, not n^2.
    const Eigen::MatrixXd HZ = c.H * Z_;
    Hr_ = Z_.transpose() * HZ;
    Hr_ = (0.5 * (Hr_ + Hr_.transpose())).eval();  // eval: the right side reads Hr_'s transpose
    Hr_.diagonal().array() -= tau;
    Br_ = Eigen::MatrixXd(c.B) * Z_;
    // One rank decision for B on null(A), shared by the necessary test and reduced(). B's rows
    // have unit length (decide_on_cone), so the tolerance is absolute.
    if (Br_.rows() == 0 || Br_.cols() == 0) return;  // k = 0
    svd_.compute(Br_, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::VectorXd& sv = svd_.singularValues();
    while (k_ < sv.size() && sv(k_) > 1e-10) ++k_;
  }
  SubspaceTest sufficient() const { return test(Hr_, Z_); }
  SubspaceTest necessary() const {
    if (k_ == 0) return test(Hr_, Z_);
    const Eigen::MatrixXd W = svd_.matrixV().rightCols(Hr_.rows() - k_);
    return test(W.transpose() * Hr_ * W, Z_ * W);
  }
  // The weakly active part of the cone in the coordinates u of R = B(null(A)) (see Reduced).
  Reduced reduced() const {
    Reduced out;
    if (k_ == 0) {  // B vanishes on null(A): nothing left of the weakly active part
      out.U = Eigen::MatrixXd(Br_.rows(), 0);
      out.S = Eigen::MatrixXd(0, 0);
      return out;
    }
    const Eigen::Index r = Hr_.rows(), k = k_;
    const auto& svd = svd_;
    const Eigen::VectorXd& sv = svd.singularValues();
    out.U = svd.matrixU().leftCols(k);
    // The least-norm preimage of each U column, then its best move within null(Br).
    const Eigen::MatrixXd Y0 = svd.matrixV().leftCols(k) * sv.head(k).cwiseInverse().asDiagonal();
    const Eigen::MatrixXd W = svd.matrixV().rightCols(r - k);
    const Eigen::MatrixXd HW = Hr_ * W;
    const Eigen::MatrixXd Y =
        W.cols() ? Eigen::MatrixXd(Y0 - W * (W.transpose() * HW).ldlt().solve(HW.transpose() * Y0))
                 : Y0;
    out.residual = k ? (Br_ * Y - out.U).cwiseAbs().maxCoeff() : 0.0;
    out.S = Y.transpose() * Hr_ * Y;
    return out;
  }

 private:
  // M = basis' (H - tau I) basis: its smallest eigenvalue and that eigenvector in the cone's
  // coordinates (a direction of least curvature; of negative curvature when it is < tau).
  SubspaceTest test(const Eigen::MatrixXd& M, const Eigen::MatrixXd& basis) const {
    SubspaceTest t;
    t.dimension = static_cast<int>(M.rows());
    if (M.rows() == 0) {
      t.positive_definite = true;
      t.min_eigenvalue = std::numeric_limits<double>::infinity();
      return t;
    }
    const Eigen::MatrixXd symmetric = 0.5 * (M + M.transpose());
    if (!directions_) {
      const double m = symmetric_eigenvalues(symmetric)(0);
      t.positive_definite = m > 0;
      t.min_eigenvalue = m + tau_;
      return t;
    }
    const SymmetricEigen eig = symmetric_eigen(symmetric);
    const double m = eig.values(0);
    t.positive_definite = m > 0;
    t.min_eigenvalue = m + tau_;
    t.direction = basis * eig.vectors.col(0);
    return t;
  }
  double tau_;
  bool directions_;
  Eigen::MatrixXd Z_, Hr_, Br_;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd_;
  Eigen::Index k_ = 0;  // rank of Br
};

// The sparse route: inertia of [H - tau I, C'; C, -delta I] by a simplicial LDL'.
class SparseRoute {
 public:
  SparseRoute(const Cone& c, double tau, double delta) : c_(c), tau_(tau), delta_(delta) {}

  // Positive definite on null(C); `zero_pivot` when the factorisation met an exact zero pivot.
  bool on_null_space(const SparseMatrix& C, bool* zero_pivot) {
    factor(C);
    *zero_pivot = ldlt_.info() != Eigen::Success || (ldlt_.vectorD().array() == 0.0).any();
    const auto negatives = (ldlt_.vectorD().array() < 0.0).count();
    return !*zero_pivot && negatives == C.rows();
  }
  // After on_null_space([A; B]): as DenseRoute::reduced. R is the range of B P Bt with P the
  // projector onto null(A), applied through the quasi-definite system [I, A'; A, -eps I] (stable
  // in any pivot order); the minimisers for v = U u reuse the factorisation of the KKT matrix.
  Reduced reduced() {
    Reduced out;
    const Eigen::Index n = c_.H.rows(), ma = c_.A.rows(), w = c_.B.rows();
    std::vector<Eigen::Triplet<double>> t;
    for (Eigen::Index i = 0; i < n; ++i) t.emplace_back(i, i, 1.0);
    for (int k = 0; k < c_.A.outerSize(); ++k)
      for (SparseMatrix::InnerIterator it(c_.A, k); it; ++it)
        t.emplace_back(n + it.row(), it.col(), it.value());
    for (Eigen::Index r = 0; r < ma; ++r) t.emplace_back(n + r, n + r, -1e-12);
    SparseMatrix P(n + ma, n + ma);
    P.setFromTriplets(t.begin(), t.end());
    Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>> projector(P);
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n + ma, w);
    rhs.topRows(n) = Eigen::MatrixXd(c_.B.transpose());
    const Eigen::MatrixXd PBt = Eigen::MatrixXd(projector.solve(rhs)).topRows(n);
    const Eigen::MatrixXd G = c_.B * PBt;
    const SymmetricEigen eig = symmetric_eigen(0.5 * (G + G.transpose()));
    const double top = std::max(0.0, eig.values.maxCoeff());
    std::vector<Eigen::Index> keep;
    for (Eigen::Index i = 0; i < w; ++i)
      if (eig.values(i) > 1e-9 * top && top > 0) keep.push_back(i);
    out.U.resize(w, static_cast<Eigen::Index>(keep.size()));
    for (size_t j = 0; j < keep.size(); ++j)
      out.U.col(static_cast<Eigen::Index>(j)) = eig.vectors.col(keep[j]);
    Eigen::MatrixXd v = Eigen::MatrixXd::Zero(n + ma + w, out.U.cols());
    v.bottomRows(w) = out.U;
    // Iterative refinement towards the unregularised system (the -delta I blocks removed), so
    // that B D = U to rounding rather than to O(delta |multiplier|).
    Eigen::MatrixXd X = ldlt_.solve(v);
    for (int step = 0; step < 3; ++step) {
      Eigen::MatrixXd r = v - K_.selfadjointView<Eigen::Lower>() * X;
      r.bottomRows(ma + w) -= delta_ * X.bottomRows(ma + w);
      X += Eigen::MatrixXd(ldlt_.solve(r));
    }
    const Eigen::MatrixXd D = X.topRows(n);
    out.residual = keep.empty() ? 0.0 : (c_.B * D - out.U).cwiseAbs().maxCoeff();
    const Eigen::MatrixXd S = D.transpose() * (c_.H * D - tau_ * D);
    out.S = 0.5 * (S + S.transpose());
    return out;
  }

 private:
  void factor(const SparseMatrix& C) {
    const Eigen::Index n = c_.H.rows(), m = C.rows();
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(static_cast<size_t>(c_.H.nonZeros() + C.nonZeros() + n + m));
    for (int k = 0; k < c_.H.outerSize(); ++k)
      for (SparseMatrix::InnerIterator it(c_.H, k); it; ++it)
        if (it.row() >= it.col()) t.emplace_back(it.row(), it.col(), it.value());
    for (Eigen::Index i = 0; i < n; ++i) t.emplace_back(i, i, -tau_);
    for (int k = 0; k < C.outerSize(); ++k)
      for (SparseMatrix::InnerIterator it(C, k); it; ++it)
        t.emplace_back(n + it.row(), it.col(), it.value());
    for (Eigen::Index r = 0; r < m; ++r) t.emplace_back(n + r, n + r, -delta_);
    K_.resize(n + m, n + m);
    K_.setFromTriplets(t.begin(), t.end());
    ldlt_.compute(K_);
  }

  const Cone& c_;
  double tau_, delta_;
  SparseMatrix K_;  // lower triangle of the last KKT matrix factored
  Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt_;
};

}  // namespace

Cone restrict_to(const Cone& c, const std::vector<int>& keep) {
  const auto n = static_cast<size_t>(c.H.cols());
  std::vector<int> map(n, -1);
  for (size_t k = 0; k < keep.size(); ++k) map[static_cast<size_t>(keep[k])] = static_cast<int>(k);
  const int m = static_cast<int>(keep.size());
  Cone r;
  r.H = select(c.H, map, m, &map, m, false);
  r.A = select(c.A, map, m, nullptr, 0, true);
  r.B = select(c.B, map, m, nullptr, 0, true);
  if (!c.control.empty())
    for (const int k : keep) r.control.push_back(c.control[static_cast<size_t>(k)]);
  return r;
}

bool strictly_copositive(const Eigen::MatrixXd& S, bool* ambiguous) {
  const auto w = static_cast<int>(S.rows());
  if (ambiguous) *ambiguous = false;
  if (w == 0) return true;  // nothing to test: v = 0 only
  const double scale = std::max(1.0, S.cwiseAbs().maxCoeff());
  for (std::uint32_t mask = 1; mask < (1u << w); ++mask) {
    std::vector<int> idx;
    for (int i = 0; i < w; ++i)
      if ((mask >> i) & 1u) idx.push_back(i);
    const auto k = static_cast<Eigen::Index>(idx.size());
    Eigen::MatrixXd M(k, k);
    for (Eigen::Index i = 0; i < k; ++i)
      for (Eigen::Index j = 0; j < k; ++j)
        M(i, j) = S(idx[static_cast<size_t>(i)], idx[static_cast<size_t>(j)]);
    const SymmetricEigen eig = symmetric_eigen(M);
    const Eigen::VectorXd& ev = eig.values;
    for (Eigen::Index e = 0; e < k && ev(e) <= 0.0; ++e) {
      const Eigen::VectorXd u = eig.vectors.col(e);
      if ((u.array() > 0).all() || (u.array() < 0).all()) return false;
      if (ambiguous && e + 1 < k && ev(e + 1) - ev(e) <= 1e-12 * scale) *ambiguous = true;
    }
  }
  return true;
}

namespace {
// The same rows scaled to unit length (zero rows dropped): the null space and the cone do not
// change, and the sparse route's regularisation then means the same for every row.
SparseMatrix unit_rows(const SparseMatrix& M) {
  Eigen::VectorXd norm2 = Eigen::VectorXd::Zero(M.rows());
  for (int k = 0; k < M.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(M, k); it; ++it) norm2(it.row()) += it.value() * it.value();
  std::vector<int> row(static_cast<size_t>(M.rows()), -1);
  int next = 0;
  for (Eigen::Index r = 0; r < M.rows(); ++r)
    if (norm2(r) > 0) row[static_cast<size_t>(r)] = next++;
  std::vector<Eigen::Triplet<double>> t;
  for (int k = 0; k < M.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(M, k); it; ++it)
      if (row[static_cast<size_t>(it.row())] >= 0)
        t.emplace_back(row[static_cast<size_t>(it.row())], it.col(),
                       it.value() / std::sqrt(norm2(it.row())));
  SparseMatrix out(next, M.cols());
  out.setFromTriplets(t.begin(), t.end());
  return out;
}
}  // namespace

double penalty_delta(const SparseMatrix& H, const ConeSettings& s) {
  // The penalty C'C / delta must dominate H on the range of C' (unit rows): delta relative to
  // the scale of H, bounded by its largest absolute row sum.
  double rows = 0;
  for (int k = 0; k < H.outerSize(); ++k) {
    double sum = 0;
    for (SparseMatrix::InnerIterator it(H, k); it; ++it) sum += std::abs(it.value());
    rows = std::max(rows, sum);
  }
  return s.regularization / std::max(1.0, rows);
}

ConeDecision decide_on_cone(const Cone& cone, double tau, const ConeSettings& s, bool directions) {
  const Cone c{cone.H, unit_rows(cone.A), unit_rows(cone.B), cone.control};
  ConeDecision d;
  const auto n = static_cast<int>(c.H.rows());
  const bool dense =
      s.route == ConeRoute::Dense || (s.route != ConeRoute::Sparse && n <= s.dense_limit);
  d.route = dense ? ConeRoute::Dense : ConeRoute::Sparse;
  const Eigen::Index w = c.B.rows();
  std::optional<DenseRoute> dr;
  std::optional<SparseRoute> sr;
  bool zero_pivot = false;
  if (dense) {
    dr.emplace(c, tau, directions);
    d.necessary = dr->necessary();
    d.sufficient = w == 0 ? d.necessary : dr->sufficient();
  } else {
    sr.emplace(c, tau, penalty_delta(c.H, s));
    if (w > 0) {
      d.sufficient.positive_definite = sr->on_null_space(c.A, &zero_pivot);
      if (zero_pivot) {
        d.reason = "zero pivot in the LDL' factorisation of the KKT matrix";
        return d;
      }
    }
    // Factored last, so that the copositivity solves below reuse it.
    d.necessary.positive_definite = sr->on_null_space(stack(c.A, c.B), &zero_pivot);
    if (zero_pivot) {
      d.reason = "zero pivot in the LDL' factorisation of the KKT matrix";
      return d;
    }
    if (w == 0) d.sufficient = d.necessary;
  }
  if (!d.necessary.positive_definite) {
    d.answer = ConeAnswer::NotPositiveDefinite;
    return d;
  }
  if (d.sufficient.positive_definite) {
    d.answer = ConeAnswer::PositiveDefinite;
    return d;
  }
  if (w > s.max_weak) {
    d.reason = std::to_string(w) + " weakly active constraints (exact decision up to " +
               std::to_string(s.max_weak) + ")";
    return d;
  }
  const Reduced red = dense ? dr->reduced() : sr->reduced();
  if (!(red.residual <= 1e-6)) {
    d.reason = "the solves for the weakly active constraints failed (residual " +
               std::to_string(red.residual) + ")";
    return d;
  }
  // The cone is { R lambda : lambda >= 0 } in u, so the question is copositivity of R'SR.
  const Eigen::MatrixXd R = extreme_rays(red.U, s.max_weak);
  if (R.cols() > s.max_weak) {
    d.reason = "the weakly active part of the cone has more than " + std::to_string(s.max_weak) +
               " extreme rays";
    return d;
  }
  bool ambiguous = false;
  const bool copositive = strictly_copositive(R.transpose() * red.S * R, &ambiguous);
  if (copositive && ambiguous) {
    d.reason = "a repeated nonpositive eigenvalue in the copositivity test";
    return d;
  }
  d.answer = copositive ? ConeAnswer::PositiveDefinite : ConeAnswer::NotPositiveDefinite;
  return d;
}

}  // namespace coordkit::classify
