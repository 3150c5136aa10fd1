#pragma once
// The report's `coordinated_equilibria` section (general-sum coordination,
// interval/coordinated_equilibria.hpp) and its lines in the summary.
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "coordkit/interval/analysis.hpp"

namespace coordkit::app {

nlohmann::ordered_json equilibria_json(const problems::CompiledGame& game,
                                       const interval::Analysis& analysis);
std::string equilibria_summary(const problems::CompiledGame& game,
                               const interval::Analysis& analysis);

// Per coalition (CoordinatedEquilibria::coalitions order): its total mass in p* and in q, how
// many of its sets have members, its best fbar and the set with the most mass (-1: none).
struct CoalitionMass {
  std::vector<int> agents;
  double p = 0.0, q = 0.0, best_fbar = INFINITY;
  int sets_with_members = 0;
  int leading = -1;  // index into CoordinatedEquilibria::sets
};
std::vector<CoalitionMass> coalition_masses(const interval::Analysis& analysis);
// The report's `coalitions` section (analysis.coalitions pairs or all).
nlohmann::ordered_json coalitions_json(const problems::CompiledGame& game,
                                       const interval::Analysis& analysis);

}  // namespace coordkit::app
