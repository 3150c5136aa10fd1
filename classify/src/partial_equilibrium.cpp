#include "coordkit/classify/partial_equilibrium.hpp"

#include <algorithm>

#include "coordkit/classify/lagrangian_cones.hpp"
#include "coordkit/classify/spectral_radius.hpp"

namespace coordkit::classify {

bool PartialEquilibriumVerdict::passes() const {
  return coalition.positive_definite &&
         std::all_of(agents.begin(), agents.end(),
                     [](const BlockEvidence& b) { return b.positive_definite; });
}

PartialEquilibriumVerdict classify_partial_equilibrium(const solvers::PartialGameMcp& mcp,
                                                       const Eigen::VectorXd& z,
                                                       const ClassificationSettings& settings) {
  const auto& g = mcp.game();
  const auto n = static_cast<size_t>(mcp.num_variables());
  const auto m = static_cast<size_t>(mcp.num_multipliers());
  const std::span<const double> x(z.data(), n), y(z.data() + n, m);
  // Activity: each variable's bound against the gradient of its controller's Lagrangian (F's row).
  Eigen::VectorXd F;
  mcp.evaluate(z, F);
  const ActiveSet active =
      active_set(g, x, y, std::span<const double>(F.data(), n), settings.activity);

  auto ws = g.make_workspace();
  std::vector<double> h(g.hessian_pattern().nnz());
  const std::vector<double> mc = mcp.coalition_multipliers(z);
  g.weighted_hessian(x, mcp.objective_weights(), mc, h, ws);
  const SparseMatrix Hc = sparse_hessian(g, h);

  PartialEquilibriumVerdict v;
  v.threshold = settings.second_order.relative_tolerance * std::max(1.0, spectral_radius(Hc));
  auto decide = [&](const Cone& cone) {
    const ConeDecision d = decide_on_cone(cone, v.threshold, settings.cone, false);
    if (d.answer == ConeAnswer::Inconclusive) {
      v.exact = false;
      if (v.inconclusive_reason.empty()) v.inconclusive_reason = d.reason;
    }
    return BlockEvidence{d.sufficient.min_eigenvalue, d.positive_definite()};
  };
  const auto& moving = mcp.coalition_variables();
  if (moving.empty()) {
    v.coalition = {std::numeric_limits<double>::infinity(), true};  // no coalition: nothing to test
  } else {
    const auto rows = active_rows(g, x, active, mcp.coalition_constraints());
    v.coalition = decide(restrict_to({Hc, rows.A, rows.B, control_flags(g)}, moving));
  }
  for (int i = 0; i < static_cast<int>(g.num_agents()); ++i)
    v.agents.push_back(decide(agent_cone(g, i, x, y, active, ws)));
  return v;
}

}  // namespace coordkit::classify
