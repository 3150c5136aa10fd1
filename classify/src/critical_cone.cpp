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
    (std::abs(dL[v]) > s.multiplier_tolerance ? a.bounds_strong : a.bounds_weak)
        .push_back(static_cast<int>(v));
  }
  return a;
}

Eigen::MatrixXd active_jacobian(const problems::CompiledGame& g, std::span<const double> x,
                                const ActiveSet& a, const std::vector<int>& constraints_of) {
  auto ws = g.make_workspace();
  std::vector<double> grad(g.gradient_pattern().nnz()), jac(g.jacobian_pattern().nnz());
  g.first_derivatives(x, grad, jac, ws);
  std::vector<int> rows;
  for (const auto* list : {&a.equalities, &a.strongly_active})
    for (int j : *list)
      if (constraints_of.empty() ||
          std::binary_search(constraints_of.begin(), constraints_of.end(), j))
        rows.push_back(j);
  const auto n = static_cast<Eigen::Index>(g.num_variables());
  Eigen::MatrixXd A =
      Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows.size() + a.bounds_strong.size()), n);
  const auto& p = g.jacobian_pattern();
  for (size_t r = 0; r < rows.size(); ++r)
    for (int e = p.row_start[static_cast<size_t>(rows[r])];
         e < p.row_start[static_cast<size_t>(rows[r]) + 1]; ++e)
      A(static_cast<Eigen::Index>(r), p.col[static_cast<size_t>(e)]) = jac[static_cast<size_t>(e)];
  for (size_t k = 0; k < a.bounds_strong.size(); ++k)
    A(static_cast<Eigen::Index>(rows.size() + k), a.bounds_strong[k]) = 1.0;
  return A;
}

}  // namespace coordkit::classify
