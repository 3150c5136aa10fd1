#include "coordkit/classify/lagrangian_cones.hpp"

#include <algorithm>

namespace coordkit::classify {

SparseMatrix sparse_hessian(const problems::CompiledGame& g, std::span<const double> values) {
  const auto& p = g.hessian_pattern();
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(2 * p.nnz());
  for (int r = 0; r < p.rows; ++r)
    for (int e = p.row_start[static_cast<size_t>(r)]; e < p.row_start[static_cast<size_t>(r) + 1];
         ++e) {
      const int c = p.col[static_cast<size_t>(e)];
      t.emplace_back(r, c, values[static_cast<size_t>(e)]);
      if (c != r) t.emplace_back(c, r, values[static_cast<size_t>(e)]);
    }
  SparseMatrix H(p.rows, p.cols);
  H.setFromTriplets(t.begin(), t.end());
  return H;
}

std::vector<char> control_flags(const problems::CompiledGame& g) {
  std::vector<char> control;
  control.reserve(g.num_variables());
  for (const auto& info : g.variables())
    control.push_back(info.kind == problems::VariableInfo::Kind::Control);
  return control;
}

Cone agent_cone(const problems::CompiledGame& g, int agent, std::span<const double> x,
                std::span<const double> y, const ActiveSet& active,
                problems::CompiledGame::Workspace& ws) {
  std::vector<int> own_constraints;
  for (int j = 0; j < static_cast<int>(g.num_constraints()); ++j)
    if (g.in_lagrangian(agent, j)) own_constraints.push_back(j);
  std::vector<double> h(g.hessian_pattern().nnz());
  g.lagrangian_hessian(agent, x, y, h, ws);
  const auto rows = active_rows(g, x, active, own_constraints);
  std::vector<int> own = g.agent_variables(agent);
  std::sort(own.begin(), own.end());
  return restrict_to({sparse_hessian(g, h), rows.A, rows.B, control_flags(g)}, own);
}

}  // namespace coordkit::classify
