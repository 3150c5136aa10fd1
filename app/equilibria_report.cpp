#include "equilibria_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>

#include "price_report.hpp"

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
      json point = {
          {"team_cost", q.team_cost},
          {"agent_costs", q.agent_costs},
          {"hits", q.hits},
          {"from_solution", q.from_solution},
          {"first_random_start", q.first_random_start},
          {"residual", q.residual},
          {"passes", q.verdict.passes()},
          {"coalition_min_eigenvalue", finite_or_null(q.verdict.coalition.min_eigenvalue)},
          {"agent_min_eigenvalues", agents},
          {"solution", q.solution}};
      // A point the game's solutions hold already is named, not repeated (three robots with
      // every pair wrote 178 MB of the same points).
      if (q.solution < 0) {
        point["x"] = std::vector<double>(q.z.data(), q.z.data() + n);
        point["multipliers"] = std::vector<double>(q.z.data() + n, q.z.data() + q.z.size());
      }
      eqs.push_back(std::move(point));
    }
    set["equilibria"] = std::move(eqs);
    set["members"] = s.members;
    set["excluded"] = s.excluded;
    set["fbar"] = s.excluded ? json(nullptr) : json(s.fbar);
    set["q"] = s.q;
    set["c"] = s.c;
    set["p"] = s.p;
    sets.push_back(std::move(set));
  }
  json links = json::array();
  for (const auto& l : a.settings.coordination.links)
    links.push_back({{"agents", {l.a, l.b}}, {"cost", l.cost}});
  json price = nullptr;
  if (e.price)
    price = price_json(*e.price, [&](int k) {
      const auto& s = e.sets[static_cast<size_t>(k)];
      json set = contiguous ? json{{"start", s.stages.front()}, {"end", s.stages.back()}}
                            : json{{"stages", s.stages}};
      json names = json::array();
      for (int i : s.coalition) names.push_back(game.agents()[static_cast<size_t>(i)]);
      set["coalition"] = std::move(names);
      return set;
    });
  return {{"coalitions", interval::to_string(a.settings.equilibria.coalitions)},
          {"links", links},
          {"random_starts", e.random_starts},
          {"warm_starts", e.warm_starts},
          {"seconds", e.seconds},
          {"solved", e.solved},
          {"objective", e.objective},
          {"kkt_residual", e.kkt_residual},
          {"multiplier", e.multiplier},
          {"price_of_communication", std::move(price)},
          {"sets", std::move(sets)}};
}

std::vector<CoalitionMass> coalition_masses(const interval::Analysis& a) {
  const auto& e = *a.equilibria;
  std::vector<CoalitionMass> out;
  const size_t per = e.coalitions.empty() ? 0 : e.sets.size() / e.coalitions.size();
  for (size_t c = 0; c < e.coalitions.size(); ++c) {
    CoalitionMass m;
    m.agents = e.coalitions[c];
    for (size_t k = c * per; k < (c + 1) * per; ++k) {
      const auto& s = e.sets[k];
      m.p += s.p;
      m.q += s.q;
      if (s.excluded) continue;
      ++m.sets_with_members;
      if (m.leading < 0 || s.p > e.sets[static_cast<size_t>(m.leading)].p)
        m.leading = static_cast<int>(k);
      m.best_fbar = std::min(m.best_fbar, s.fbar);
    }
    out.push_back(m);
  }
  return out;
}

json coalitions_json(const problems::CompiledGame& game, const interval::Analysis& a) {
  const auto& e = *a.equilibria;
  const bool contiguous = a.settings.coordination.family == interval::Family::Contiguous;
  json out = json::array();
  for (const auto& m : coalition_masses(a)) {
    json agents = json::array();
    for (int i : m.agents) agents.push_back(game.agents()[static_cast<size_t>(i)]);
    json leading = nullptr;
    if (m.leading >= 0) {
      const auto& s = e.sets[static_cast<size_t>(m.leading)];
      leading = contiguous ? json{{"start", s.stages.front()}, {"end", s.stages.back()}}
                           : json{{"stages", s.stages}};
      leading["p"] = s.p;
      leading["fbar"] = s.fbar;
    }
    out.push_back({{"agents", agents},
                   {"p", m.p},
                   {"q", m.q},
                   {"sets_with_members", m.sets_with_members},
                   {"best_fbar", m.sets_with_members ? json(m.best_fbar) : json(nullptr)},
                   {"leading", leading}});
  }
  return out;
}

std::string equilibria_summary(const problems::CompiledGame& game, const interval::Analysis& a) {
  if (!a.equilibria) return {};
  const auto& e = *a.equilibria;
  const bool contiguous = a.settings.coordination.family == interval::Family::Contiguous;
  const bool coalitions = e.coalitions.size() > 1;
  auto coalition_name = [&](const std::vector<int>& c) {
    std::string name;
    for (size_t k = 0; k < c.size(); ++k)
      name += (k ? "+" : "") + game.agents()[static_cast<size_t>(c[k])];
    return name;
  };
  std::ostringstream os;
  char line[256];
  int equilibria = 0;
  for (const auto& s : e.sets) equilibria += static_cast<int>(s.equilibria.size());
  std::snprintf(line, sizeof line,
                "coordinated equilibria (%s chooses the controls of S jointly): %d equilibria "
                "over %zu sets (%d warm and %d random starts each, %.2f s)\n",
                coalitions ? "a coalition" : "the team", equilibria, e.sets.size(), e.warm_starts,
                e.random_starts, e.seconds);
  os << line;
  if (!e.solved) {
    os << "  no partially coordinated game has an equilibrium that passes its tests\n";
    return os.str();
  }
  if (coalitions) {
    os << "  coalitions by their mass in p* (q: nominal):\n";
    for (const auto& m : coalition_masses(a)) {
      std::snprintf(line, sizeof line, "    %-12s p = %.4f  q = %.4f",
                    coalition_name(m.agents).c_str(), m.p, m.q);
      os << line;
      if (m.leading >= 0) {
        const auto& s = e.sets[static_cast<size_t>(m.leading)];
        std::snprintf(line, sizeof line, "  most on %s (p = %.4f, fbar = %.6f)",
                      set_name(s.stages, contiguous).c_str(), s.p, s.fbar);
        os << line;
      }
      os << '\n';
    }
  }
  std::vector<size_t> top(e.sets.size());
  for (size_t i = 0; i < top.size(); ++i) top[i] = i;
  std::stable_sort(top.begin(), top.end(),
                   [&](size_t x, size_t y) { return e.sets[x].p > e.sets[y].p; });
  for (size_t k = 0; k < std::min<size_t>(5, top.size()) && e.sets[top[k]].p > 0; ++k) {
    const auto& s = e.sets[top[k]];
    const std::string name =
        (coalitions ? coalition_name(s.coalition) + " on " : "") + set_name(s.stages, contiguous);
    std::snprintf(line, sizeof line, "    p = %.4f  %s  |SOL_S| = %zu  fbar = %.6f\n", s.p,
                  name.c_str(), s.members.size(), s.fbar);
    os << line;
  }
  return os.str();
}

}  // namespace coordkit::app
