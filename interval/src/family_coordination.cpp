#include "coordkit/interval/family_coordination.hpp"

namespace coordkit::interval {

std::optional<FamilyCoordination> solve_family(const std::vector<double>& c,
                                               const std::vector<double>& q,
                                               const std::vector<double>& fbar,
                                               const std::vector<bool>& excluded,
                                               double pays_threshold) {
  std::vector<double> cc, qq, ff;
  std::vector<int> included;
  for (size_t k = 0; k < c.size(); ++k) {
    if (excluded[k]) continue;
    included.push_back(static_cast<int>(k));
    cc.push_back(c[k]);
    qq.push_back(q[k]);
    ff.push_back(fbar[k]);
  }
  if (included.empty()) return std::nullopt;
  FamilyCoordination out;
  const CoordinationSolution sol = solve_coordination(cc, qq, ff);
  out.p.assign(c.size(), 0.0);
  for (size_t j = 0; j < included.size(); ++j) out.p[static_cast<size_t>(included[j])] = sol.p[j];
  out.objective = sol.objective;
  out.multiplier = sol.multiplier;
  out.kkt_residual = sol.kkt_residual;
  out.price = price_of_communication(cc, qq, ff, pays_threshold);
  out.price.sets = included;
  return out;
}

}  // namespace coordkit::interval
