#include "coordkit/classify/critical_cone.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace coordkit::classify {

std::string ActiveSetSettings::validate() const {
  if (!(activity_tolerance >= 0) || !std::isfinite(activity_tolerance))
    return "activity_tolerance = " + std::to_string(activity_tolerance) +
           " must be finite and >= 0";
  if (!(multiplier_tolerance >= 0) || !std::isfinite(multiplier_tolerance))
    return "multiplier_tolerance = " + std::to_string(multiplier_tolerance) +
           " must be finite and >= 0";
  return {};
}

ActiveSet active_set(const problems::CompiledGame& g, std::span<const double> x,
                     std::span<const double> y, std::span<const double> dL,
                     const ActiveSetSettings& s) {
  ActiveSet a;
  auto ws = g.make_workspace();
  std::vector<double> f(g.num_objectives()), c(g.num_constraints());
  g.evaluate(x, f, c, ws);
  std::vector<double> grad(g.gradient_pattern().nnz()), jac(g.jacobian_pattern().nnz());
  g.first_derivatives(x, grad, jac, ws);
  // |grad g_j|_inf per constraint, and the scales of distances and forces.
  const auto& jp = g.jacobian_pattern();
  std::vector<double> norm(c.size(), 0.0);
  for (size_t j = 0; j < c.size(); ++j)
    for (int e = jp.row_start[j]; e < jp.row_start[j + 1]; ++e)
      norm[j] = std::max(norm[j], std::abs(jac[static_cast<size_t>(e)]));
  double x_scale = 1.0, force = 1.0;
  for (double v : x) x_scale = std::max(x_scale, std::abs(v));
  for (double v : grad) force = std::max(force, std::abs(v));
  for (size_t j = 0; j < c.size(); ++j) force = std::max(force, std::abs(y[j]) * norm[j]);
  const double near = s.activity_tolerance * x_scale, strong = s.multiplier_tolerance * force;
  for (size_t j = 0; j < c.size(); ++j) {
    const int jj = static_cast<int>(j);
    if (g.constraints()[j].kind == problems::ConstraintKind::Equality) {
      a.equalities.push_back(jj);
      continue;
    }
    const double distance = norm[j] > 0 ? std::abs(c[j]) / norm[j] : std::abs(c[j]);
    if (distance <= near)
      (y[j] * norm[j] > strong ? a.strongly_active : a.weakly_active).push_back(jj);
  }
  for (size_t v = 0; v < g.num_variables(); ++v) {
    const auto& b = g.variables()[v].bounds;
    const bool at_lower = x[v] - b.lower <= near, at_upper = b.upper - x[v] <= near;
    if (!at_lower && !at_upper) continue;
    // A fixed variable (lower = upper) cannot move either way: an equality whatever dL says.
    (std::abs(dL[v]) > strong || b.lower == b.upper ? a.bounds_strong : a.bounds_weak)
        .push_back(static_cast<int>(v));
  }
  return a;
}

ActiveRows active_rows(const problems::CompiledGame& g, std::span<const double> x,
                       const ActiveSet& a, const std::vector<int>& constraints_of) {
  auto ws = g.make_workspace();
  std::vector<double> grad(g.gradient_pattern().nnz()), jac(g.jacobian_pattern().nnz());
  g.first_derivatives(x, grad, jac, ws);
  const auto& p = g.jacobian_pattern();
  const auto n = static_cast<Eigen::Index>(g.num_variables());
  auto wanted = [&](int j) {
    return constraints_of.empty() ||
           std::binary_search(constraints_of.begin(), constraints_of.end(), j);
  };
  // Constraint rows first, then one unit row per bound.
  auto build = [&](std::initializer_list<const std::vector<int>*> lists,
                   const std::vector<int>& bounds, bool signed_bounds) {
    std::vector<Eigen::Triplet<double>> t;
    int r = 0;
    for (const auto* list : lists)
      for (int j : *list) {
        if (!wanted(j)) continue;
        const auto jj = static_cast<size_t>(j);
        for (int e = p.row_start[jj]; e < p.row_start[jj + 1]; ++e)
          t.emplace_back(r, p.col[static_cast<size_t>(e)], jac[static_cast<size_t>(e)]);
        ++r;
      }
    for (int v : bounds) {
      const auto& b = g.variables()[static_cast<size_t>(v)].bounds;
      const bool at_lower = std::abs(x[static_cast<size_t>(v)] - b.lower) <=
                            std::abs(b.upper - x[static_cast<size_t>(v)]);
      t.emplace_back(r++, v, signed_bounds && !at_lower ? -1.0 : 1.0);
    }
    Eigen::SparseMatrix<double> M(r, n);
    M.setFromTriplets(t.begin(), t.end());
    return M;
  };
  ActiveRows rows;
  rows.A = build({&a.equalities, &a.strongly_active}, a.bounds_strong, false);
  rows.B = build({&a.weakly_active}, a.bounds_weak, true);
  return rows;
}

}  // namespace coordkit::classify
