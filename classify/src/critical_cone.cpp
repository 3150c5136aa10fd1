#include "coordkit/classify/critical_cone.hpp"

#include <algorithm>
#include <cmath>

namespace coordkit::classify {

ActiveSet active_set(const problems::CompiledGame& g, std::span<const double> x,
                     std::span<const double> y, std::span<const double> dL,
                     const ActiveSetSettings& s) {
  ActiveSet a;
  auto ws = g.make_workspace();
  std::vector<double> f(g.num_objectives()), c(g.num_constraints());
  g.evaluate(x, f, c, ws);
  for (size_t j = 0; j < c.size(); ++j) {
    const int jj = static_cast<int>(j);
    if (g.constraints()[j].kind == problems::ConstraintKind::Equality) {
      a.equalities.push_back(jj);
    } else if (std::abs(c[j]) <= s.activity_tolerance) {
      (y[j] > s.multiplier_tolerance ? a.strongly_active : a.weakly_active).push_back(jj);
    }
  }
  for (size_t v = 0; v < g.num_variables(); ++v) {
    const auto& b = g.variables()[v].bounds;
    const bool at_lower = x[v] - b.lower <= s.activity_tolerance,
               at_upper = b.upper - x[v] <= s.activity_tolerance;
    if (!at_lower && !at_upper) continue;
    // A fixed variable (lower = upper) cannot move either way: an equality whatever dL says.
    (std::abs(dL[v]) > s.multiplier_tolerance || b.lower == b.upper ? a.bounds_strong
                                                                    : a.bounds_weak)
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
