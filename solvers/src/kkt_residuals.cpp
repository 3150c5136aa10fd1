#include "coordkit/solvers/kkt_residuals.hpp"

#include <algorithm>
#include <cmath>

namespace coordkit::solvers {

double KktResiduals::max() const {
  double m = std::max({bound_violation, inequality_violation, equality_violation, complementarity,
                       multiplier_sign});
  for (double s : stationarity) m = std::max(m, s);
  return m;
}

std::vector<double> lagrangian_gradient(const problems::CompiledGame& g, std::span<const double> x,
                                        std::span<const double> y) {
  auto ws = g.make_workspace();
  std::vector<double> grad(g.gradient_pattern().nnz()), jac(g.jacobian_pattern().nnz());
  g.first_derivatives(x, grad, jac, ws);
  const auto& vars = g.variables();
  std::vector<double> dL(vars.size(), 0.0);
  const auto& gp = g.gradient_pattern();
  for (int k = 0; k < gp.rows; ++k)
    for (int e = gp.row_start[static_cast<size_t>(k)]; e < gp.row_start[static_cast<size_t>(k) + 1];
         ++e) {
      const int v = gp.col[static_cast<size_t>(e)];
      if (g.objective_of(vars[static_cast<size_t>(v)].agent) == k)
        dL[static_cast<size_t>(v)] += grad[static_cast<size_t>(e)];
    }
  const auto& jp = g.jacobian_pattern();
  for (int j = 0; j < jp.rows; ++j)
    for (int e = jp.row_start[static_cast<size_t>(j)]; e < jp.row_start[static_cast<size_t>(j) + 1];
         ++e) {
      const int v = jp.col[static_cast<size_t>(e)];
      if (g.in_lagrangian(vars[static_cast<size_t>(v)].agent, j))
        dL[static_cast<size_t>(v)] -= y[static_cast<size_t>(j)] * jac[static_cast<size_t>(e)];
    }
  return dL;
}

KktResiduals kkt_residuals(const problems::CompiledGame& g, std::span<const double> x,
                           std::span<const double> y) {
  auto ws = g.make_workspace();
  std::vector<double> f(g.num_objectives()), c(g.num_constraints());
  g.evaluate(x, f, c, ws);
  const auto& vars = g.variables();
  const std::vector<double> dL = lagrangian_gradient(g, x, y);
  KktResiduals r;
  r.stationarity.assign(g.num_agents(), 0.0);
  for (size_t v = 0; v < vars.size(); ++v) {
    const auto& b = vars[v].bounds;
    // mid(x - u, dL, x - l): x - mid(l, u, x - dL) without losing dL against a huge x.
    const double s = std::abs(std::max(x[v] - b.upper, std::min(dL[v], x[v] - b.lower)));
    auto& slot = r.stationarity[static_cast<size_t>(vars[v].agent)];
    slot = std::max(slot, s);
    r.bound_violation = std::max({r.bound_violation, b.lower - x[v], x[v] - b.upper});
  }
  for (size_t j = 0; j < c.size(); ++j) {
    if (g.constraints()[j].kind == problems::ConstraintKind::Equality) {
      r.equality_violation = std::max(r.equality_violation, std::abs(c[j]));
    } else {
      r.inequality_violation = std::max(r.inequality_violation, -c[j]);
      r.complementarity = std::max(r.complementarity, std::abs(y[j] * c[j]));
      r.multiplier_sign = std::max(r.multiplier_sign, -y[j]);
    }
  }
  return r;
}

}  // namespace coordkit::solvers
