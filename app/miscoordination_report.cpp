#include "miscoordination_report.hpp"

#include <cmath>
#include <cstdio>
#include <utility>

namespace coordkit::app {

using json = nlohmann::ordered_json;

json miscoordination_json(const problems::CompiledGame& game, const interval::Miscoordination& m) {
  json pairs = json::array();
  for (const auto& p : m.pairs)
    pairs.push_back({{"agent", game.agents()[static_cast<size_t>(p.agent)]},
                     {"executes", p.executes},
                     {"others_execute", p.others},
                     {"team_cost", p.team_cost},
                     {"max_violation", p.max_violation},
                     {"worst", p.worst}});
  return {
      {"solutions", m.solutions},
      {"weights", m.weights},
      {"agreed_cost", m.agreed_cost},
      {"expected_cost", m.expected_cost},
      {"feasible_expected_cost",
       std::isfinite(m.feasible_expected_cost) ? json(m.feasible_expected_cost) : json(nullptr)},
      {"violation_probability", m.violation_probability},
      {"tolerance", m.tolerance},
      {"profiles", m.profiles},
      {"sampled", m.sampled},
      {"one_agent_out_of_step", std::move(pairs)}};
}

std::string miscoordination_summary(const interval::Analysis& a) {
  if (!a.miscoordination) return {};
  const auto& m = *a.miscoordination;
  char line[320];
  std::snprintf(line, sizeof line,
                "miscoordination: agents that pick among the %zu non-rejected solutions on their "
                "own (by hits) expect team cost %.6f against %.6f when they agree; %.1f %% of "
                "their mixed profiles violate a constraint (%lld profiles%s)\n",
                m.solutions.size(), m.expected_cost, m.agreed_cost, 100 * m.violation_probability,
                m.profiles, m.sampled ? ", sampled" : "");
  return line;
}

}  // namespace coordkit::app
