#include "equilibria_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace coordkit::app {

using json = nlohmann::ordered_json;

namespace {
std::string set_name(const std::vector<int>& stages, bool contiguous) {
  std::ostringstream os;
  if (contiguous) {
    os << '[' << stages.front() << ", " << stages.back() << ']';
  } else {
    os << '{';
    for (size_t t = 0; t < stages.size(); ++t) os << (t ? "," : "") << stages[t];
    os << '}';
  }
  return os.str();
}
json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
}  // namespace

json equilibria_json(const problems::CompiledGame& game, const interval::Analysis& a) {
  const auto& e = *a.equilibria;
  const bool contiguous = a.settings.coordination.family == interval::Family::Contiguous;
  const auto n = static_cast<Eigen::Index>(game.num_variables());
  json sets = json::array();
  for (const auto& s : e.sets) {
    json set;
    if (contiguous) {
      set["start"] = s.stages.front();
      set["end"] = s.stages.back();
    } else {
      set["stages"] = s.stages;
    }
    set["coalition"] = json::array();
    for (int i : s.coalition) set["coalition"].push_back(game.agents()[static_cast<size_t>(i)]);
    set["converged"] = s.converged;
    set["failed"] = s.failed;
    set["solves"] = s.solves;
    json eqs = json::array();
    for (const auto& q : s.equilibria) {
      json agents = json::array();
      for (const auto& b : q.verdict.agents) agents.push_back(finite_or_null(b.min_eigenvalue));
      eqs.push_back(
          {{"team_cost", q.team_cost},
           {"agent_costs", q.agent_costs},
           {"hits", q.hits},
           {"from_solution", q.from_solution},
           {"first_random_start", q.first_random_start},
           {"residual", q.residual},
           {"passes", q.verdict.passes()},
           {"coalition_min_eigenvalue", finite_or_null(q.verdict.coalition.min_eigenvalue)},
           {"agent_min_eigenvalues", agents},
           {"x", std::vector<double>(q.z.data(), q.z.data() + n)},
           {"multipliers", std::vector<double>(q.z.data() + n, q.z.data() + q.z.size())}});
    }
    set["equilibria"] = eqs;
    set["members"] = s.members;
    set["excluded"] = s.excluded;
    set["fbar"] = s.excluded ? json(nullptr) : json(s.fbar);
    set["q"] = s.q;
    set["c"] = s.c;
    set["p"] = s.p;
    sets.push_back(set);
  }
  return {{"random_starts", e.random_starts},
          {"warm_starts", e.warm_starts},
          {"seconds", e.seconds},
          {"solved", e.solved},
          {"objective", e.objective},
          {"kkt_residual", e.kkt_residual},
          {"multiplier", e.multiplier},
          {"sets", sets}};
}

std::string equilibria_summary(const interval::Analysis& a) {
  if (!a.equilibria) return {};
  const auto& e = *a.equilibria;
  std::ostringstream os;
  char line[256];
  int equilibria = 0;
  for (const auto& s : e.sets) equilibria += static_cast<int>(s.equilibria.size());
  std::snprintf(line, sizeof line,
                "coordinated equilibria (the team chooses the controls of S jointly): %d "
                "equilibria over %zu sets (%d warm and %d random starts each, %.2f s)\n",
                equilibria, e.sets.size(), e.warm_starts, e.random_starts, e.seconds);
  os << line;
  if (!e.solved) {
    os << "  no partially coordinated game has an equilibrium that passes its tests\n";
    return os.str();
  }
  std::vector<size_t> top(e.sets.size());
  for (size_t i = 0; i < top.size(); ++i) top[i] = i;
  std::stable_sort(top.begin(), top.end(),
                   [&](size_t x, size_t y) { return e.sets[x].p > e.sets[y].p; });
  const bool contiguous = a.settings.coordination.family == interval::Family::Contiguous;
  for (size_t k = 0; k < std::min<size_t>(5, top.size()) && e.sets[top[k]].p > 0; ++k) {
    const auto& s = e.sets[top[k]];
    std::snprintf(line, sizeof line, "    p = %.4f  %s  |SOL_S| = %zu  fbar = %.6f\n", s.p,
                  set_name(s.stages, contiguous).c_str(), s.members.size(), s.fbar);
    os << line;
  }
  return os.str();
}

}  // namespace coordkit::app
