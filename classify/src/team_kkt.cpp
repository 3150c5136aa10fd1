#include "coordkit/classify/team_kkt.hpp"

#include <Eigen/SparseCore>
#include <Eigen/SparseQR>
#include <algorithm>
#include <cmath>

namespace coordkit::classify {

std::string TeamKktSettings::validate() const {
  if (!(tolerance > 0) || !std::isfinite(tolerance))
    return "team_kkt_tolerance = " + std::to_string(tolerance) + " must be finite and > 0";
  return {};
}

namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;

// A candidate multiplier: a constraint's gradient or a bound's unit row, sign-constrained
// (inequalities and bounds) or free (equalities and fixed variables).
struct Column {
  int constraint = -1, variable = -1;
  bool free = false;
};

// min |g - M(:, P) t| over t: dense QR while small, sparse QR (COLAMD) beyond.
Eigen::VectorXd least_squares(const SparseMatrix& M, const std::vector<int>& P,
                              const Eigen::VectorXd& g) {
  Eigen::VectorXd t = Eigen::VectorXd::Zero(M.cols());
  if (P.empty()) return t;
  SparseMatrix MP(M.rows(), static_cast<Eigen::Index>(P.size()));
  std::vector<Eigen::Triplet<double>> trip;
  for (size_t k = 0; k < P.size(); ++k)
    for (SparseMatrix::InnerIterator it(M, P[k]); it; ++it)
      trip.emplace_back(it.row(), static_cast<int>(k), it.value());
  MP.setFromTriplets(trip.begin(), trip.end());
  Eigen::VectorXd tp;
  if (static_cast<double>(M.rows()) * static_cast<double>(P.size()) <= 250000.0) {
    // Minimum-norm solution with a rank decision: degenerate active sets (more active
    // constraints than directions) get no huge cancelling multipliers.
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
    cod.setThreshold(1e-10);
    cod.compute(Eigen::MatrixXd(MP));
    tp = cod.solve(g);
  } else {
    MP.makeCompressed();
    Eigen::SparseQR<SparseMatrix, Eigen::COLAMDOrdering<int>> qr(MP);
    tp = qr.solve(g);
  }
  for (size_t k = 0; k < P.size(); ++k) t(P[k]) = tp(static_cast<Eigen::Index>(k));
  return t;
}

// Lawson-Hanson with free columns, started from a feasible t.
Eigen::VectorXd sign_constrained_fit(const SparseMatrix& M, const std::vector<Column>& cols,
                                     const Eigen::VectorXd& g, Eigen::VectorXd t) {
  const auto m = static_cast<int>(cols.size());
  std::vector<char> in(static_cast<size_t>(m), 0);
  for (int k = 0; k < m; ++k)
    in[static_cast<size_t>(k)] = cols[static_cast<size_t>(k)].free || t(k) > 0;
  auto passive = [&] {
    std::vector<int> P;
    for (int k = 0; k < m; ++k)
      if (in[static_cast<size_t>(k)]) P.push_back(k);
    return P;
  };
  for (int outer = 0; outer < 3 * m + 10; ++outer) {
    for (int inner = 0; inner <= m; ++inner) {
      const Eigen::VectorXd z = least_squares(M, passive(), g);
      double alpha = 1.0;
      for (int k = 0; k < m; ++k)
        if (in[static_cast<size_t>(k)] && !cols[static_cast<size_t>(k)].free && z(k) <= 0)
          alpha = std::min(alpha, t(k) / std::max(1e-300, t(k) - z(k)));
      t += alpha * (z - t);
      if (alpha >= 1.0) break;
      for (int k = 0; k < m; ++k)
        if (in[static_cast<size_t>(k)] && !cols[static_cast<size_t>(k)].free && t(k) <= 1e-14) {
          in[static_cast<size_t>(k)] = 0;
          t(k) = 0;
        }
    }
    // The most violated dual condition among the columns held at zero.
    const Eigen::VectorXd r = g - M * t;
    const Eigen::VectorXd w = M.transpose() * r;
    int best = -1;
    double best_w = 1e-12 * std::max(1.0, r.lpNorm<Eigen::Infinity>());
    for (int k = 0; k < m; ++k)
      if (!in[static_cast<size_t>(k)] && w(k) > best_w) best_w = w(k), best = k;
    if (best < 0) break;
    in[static_cast<size_t>(best)] = 1;
  }
  return t;
}

}  // namespace

TeamKkt team_kkt(const problems::CompiledGame& game, std::span<const double> x,
                 std::span<const double> y, const ActiveSet& active, const std::vector<int>& moving,
                 const TeamKktSettings& s) {
  const int n = static_cast<int>(game.num_variables());
  auto ws = game.make_workspace();
  std::vector<double> grad(game.gradient_pattern().nnz()), jac(game.jacobian_pattern().nnz());
  game.first_derivatives(x, grad, jac, ws);

  // The rows: the moving variables.
  std::vector<int> row_of(static_cast<size_t>(n), -1);
  int rows = 0;
  for (int v = 0; v < n; ++v)
    if (moving.empty() || std::binary_search(moving.begin(), moving.end(), v))
      row_of[static_cast<size_t>(v)] = rows++;

  // grad F over all variables.
  Eigen::VectorXd gF = Eigen::VectorXd::Zero(n);
  const auto& gp = game.gradient_pattern();
  for (int k = 0; k < gp.rows; ++k)
    for (int e = gp.row_start[static_cast<size_t>(k)]; e < gp.row_start[static_cast<size_t>(k) + 1];
         ++e)
      gF(gp.col[static_cast<size_t>(e)]) +=
          game.team_weights()[static_cast<size_t>(k)] * grad[static_cast<size_t>(e)];

  // The columns: active constraints that involve a moving variable, active bounds of moving
  // variables.
  const auto& jp = game.jacobian_pattern();
  std::vector<Column> cols;
  std::vector<Eigen::Triplet<double>> trip;
  auto add_constraint = [&](int j, bool free) {
    const auto jj = static_cast<size_t>(j);
    bool touches = false;
    for (int e = jp.row_start[jj]; e < jp.row_start[jj + 1]; ++e) {
      const int r = row_of[static_cast<size_t>(jp.col[static_cast<size_t>(e)])];
      if (r < 0 || jac[static_cast<size_t>(e)] == 0.0) continue;
      trip.emplace_back(r, static_cast<int>(cols.size()), jac[static_cast<size_t>(e)]);
      touches = true;
    }
    if (touches) cols.push_back({j, -1, free});
  };
  for (int j : active.equalities) add_constraint(j, true);
  for (const auto* list : {&active.strongly_active, &active.weakly_active})
    for (int j : *list) add_constraint(j, false);
  for (const auto* list : {&active.bounds_strong, &active.bounds_weak})
    for (int v : *list) {
      const int r = row_of[static_cast<size_t>(v)];
      if (r < 0) continue;
      const auto& b = game.variables()[static_cast<size_t>(v)].bounds;
      const bool at_lower = std::abs(x[static_cast<size_t>(v)] - b.lower) <=
                            std::abs(b.upper - x[static_cast<size_t>(v)]);
      trip.emplace_back(r, static_cast<int>(cols.size()), at_lower ? 1.0 : -1.0);
      cols.push_back({-1, v, b.lower == b.upper});
    }
  // Columns scaled to unit length (infinity norm), so that the fit, its rank decisions and its
  // dual test do not depend on how a constraint is scaled; t = multiplier * column norm.
  const auto m = static_cast<Eigen::Index>(cols.size());
  std::vector<double> norm(cols.size(), 0.0);
  for (const auto& e : trip)
    norm[static_cast<size_t>(e.col())] =
        std::max(norm[static_cast<size_t>(e.col())], std::abs(e.value()));
  for (auto& e : trip) e = {e.row(), e.col(), e.value() / norm[static_cast<size_t>(e.col())]};
  SparseMatrix M(rows, m);
  M.setFromTriplets(trip.begin(), trip.end());
  Eigen::VectorXd g(rows);
  for (int v = 0; v < n; ++v)
    if (row_of[static_cast<size_t>(v)] >= 0) g(row_of[static_cast<size_t>(v)]) = gF(v);
  // The force scale of the solution, the same for every restriction: the team gradient and the
  // equilibrium's constraint forces over all variables (not the fit's, which a degenerate active
  // set can make arbitrarily large).
  double scale = std::max(1.0, gF.lpNorm<Eigen::Infinity>());
  for (size_t j = 0; j < game.num_constraints(); ++j)
    for (int e = jp.row_start[j]; e < jp.row_start[j + 1]; ++e)
      scale = std::max(scale, std::abs(y[j] * jac[static_cast<size_t>(e)]));

  // First the equilibrium's multipliers, with each bound taking the force it can take.
  Eigen::VectorXd t = Eigen::VectorXd::Zero(m);
  for (Eigen::Index k = 0; k < m; ++k) {
    const Column& c = cols[static_cast<size_t>(k)];
    if (c.constraint >= 0)
      t(k) = norm[static_cast<size_t>(k)] *
             (c.free ? y[static_cast<size_t>(c.constraint)]
                     : std::max(0.0, y[static_cast<size_t>(c.constraint)]));
  }
  Eigen::VectorXd r = g - M * t;
  for (Eigen::Index k = 0; k < m; ++k) {
    const Column& c = cols[static_cast<size_t>(k)];
    if (c.variable < 0) continue;
    for (SparseMatrix::InnerIterator it(M, k); it; ++it) {
      const double take = r(it.row()) / it.value();
      t(k) = c.free ? take : std::max(0.0, take);
      r(it.row()) -= t(k) * it.value();
    }
  }
  TeamKkt out;
  out.scale = scale;
  out.equilibrium_multipliers = r.lpNorm<Eigen::Infinity>() <= s.tolerance * scale;
  if (!out.equilibrium_multipliers) {
    // Start Lawson-Hanson from the feasible part of the equilibrium's multipliers.
    for (Eigen::Index k = 0; k < m; ++k)
      if (cols[static_cast<size_t>(k)].variable >= 0 && !cols[static_cast<size_t>(k)].free)
        t(k) = 0;
    t = sign_constrained_fit(M, cols, g, t);
    r = g - M * t;
  }
  out.residual = r.lpNorm<Eigen::Infinity>();
  out.satisfied = out.residual <= s.tolerance * out.scale;

  out.multipliers.assign(game.num_constraints(), 0.0);
  for (Eigen::Index k = 0; k < m; ++k)
    if (cols[static_cast<size_t>(k)].constraint >= 0)
      out.multipliers[static_cast<size_t>(cols[static_cast<size_t>(k)].constraint)] =
          t(k) / norm[static_cast<size_t>(k)];
  // Bound forces over all variables: grad F - J' lambda.
  out.dL.assign(gF.data(), gF.data() + n);
  for (size_t j = 0; j < game.num_constraints(); ++j)
    for (int e = jp.row_start[j]; e < jp.row_start[j + 1]; ++e)
      out.dL[static_cast<size_t>(jp.col[static_cast<size_t>(e)])] -=
          out.multipliers[j] * jac[static_cast<size_t>(e)];
  if (!out.satisfied) {
    out.improving_direction = Eigen::VectorXd::Zero(n);
    for (int v = 0; v < n; ++v)
      if (row_of[static_cast<size_t>(v)] >= 0)
        out.improving_direction(v) = -r(row_of[static_cast<size_t>(v)]) / out.residual;
  }
  return out;
}

}  // namespace coordkit::classify
