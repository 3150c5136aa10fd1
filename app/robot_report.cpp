#include "robot_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <sstream>

namespace coordkit::app {

namespace {

using json = nlohmann::ordered_json;

// The trajectory of every state (CompiledGame::states() order) of solution s.
std::vector<double> states_of(const problems::CompiledGame& game,
                              const solvers::DistinctSolution& s,
                              problems::CompiledGame::Workspace& ws) {
  const size_t n = game.num_variables();
  std::vector<double> x(s.z.data(), s.z.data() + n), z(game.states().size());
  game.state_trajectory(x, z, ws);
  return z;
}

}  // namespace

json geometry_json(const problems::CompiledGame& game) {
  const problems::Geometry& g = game.geometry();
  bool any = false;
  for (const auto& p : g.positions) any = any || !p.empty();
  if (!any) return nullptr;
  json agents = json::object();
  for (size_t a = 0; a < game.num_agents(); ++a)
    if (!g.positions[a].empty())
      agents[game.agents()[a]] = {{"position", g.positions[a]}, {"radius", g.radii[a]}};
  json pairs = json::array();
  for (const auto& p : g.pairs)
    pairs.push_back(
        {{"name", p.name},
         {"agents",
          {game.agents()[static_cast<size_t>(p.a)], game.agents()[static_cast<size_t>(p.b)]}},
         {"distance", p.distance}});
  // One entry per obstacle of the file, with the agents that avoid it.
  json obstacles = json::array();
  std::map<std::string, size_t> index;
  for (const auto& o : g.obstacles) {
    if (!index.count(o.spec.name)) {
      index[o.spec.name] = obstacles.size();
      json e = {{"name", o.spec.name}, {"shape", problems::to_string(o.spec.shape)}};
      using S = problems::ObstacleSpec::Shape;
      switch (o.spec.shape) {
        case S::Circle:
          e["centre"] = o.spec.centre;
          e["radius"] = o.spec.radius;
          break;
        case S::Box:
          e["centre"] = o.spec.centre;
          e["size"] = o.spec.size;
          break;
        case S::Superellipse:
          e["centre"] = o.spec.centre;
          e["semi_axes"] = o.spec.size;
          e["exponent"] = o.spec.exponent;
          break;
        case S::Polygon:
          e["vertices"] = o.spec.vertices;
          break;
        case S::HalfPlane:
          e["normal"] = o.spec.normal;
          e["upper"] = o.spec.upper;
          break;
        case S::Lane:
          e["normal"] = o.spec.normal;
          e["lower"] = o.spec.lower;
          e["upper"] = o.spec.upper;
          break;
      }
      e["agents"] = json::array();
      obstacles.push_back(e);
    }
    obstacles[index[o.spec.name]]["agents"].push_back(game.agents()[static_cast<size_t>(o.agent)]);
  }
  return {{"agents", agents}, {"pairs", pairs}, {"obstacles", obstacles}};
}

std::vector<std::pair<std::string, int>> winding(const problems::CompiledGame& game,
                                                 std::span<const double> states) {
  const problems::Geometry& g = game.geometry();
  std::vector<std::pair<std::string, int>> out;
  // index of (agent, state name, stage) in `states`
  std::map<std::pair<int, std::string>, std::map<int, size_t>> at;
  for (size_t k = 0; k < game.states().size(); ++k)
    at[{game.states()[k].agent, game.states()[k].name}][game.states()[k].stage] = k;
  auto planar = [&](size_t a) { return g.positions[a].size() == 2; };
  for (size_t a = 0; a < game.num_agents(); ++a)
    for (size_t b = a + 1; b < game.num_agents(); ++b) {
      if (!planar(a) || !planar(b)) continue;
      double turned = 0, previous = 0;
      for (int t = 1; t <= game.horizon() + 1; ++t) {
        auto coord = [&](size_t agent, int c) {
          return states[at.at({static_cast<int>(agent), g.positions[agent][static_cast<size_t>(c)]})
                            .at(t)];
        };
        const double angle = std::atan2(coord(b, 1) - coord(a, 1), coord(b, 0) - coord(a, 0));
        if (t > 1) {
          double d = angle - previous;  // the smaller turn between two samples
          while (d > std::numbers::pi) d -= 2 * std::numbers::pi;
          while (d < -std::numbers::pi) d += 2 * std::numbers::pi;
          turned += d;
        }
        previous = angle;
      }
      out.emplace_back(game.agents()[a] + "/" + game.agents()[b],
                       static_cast<int>(std::lround(turned / std::numbers::pi)));
    }
  return out;
}

std::string behaviour_key(const std::vector<std::pair<std::string, int>>& w) {
  std::string key;
  for (const auto& [pair, n] : w)
    if (n != 0)
      key += (key.empty() ? "" : ", ") + pair + " " + (n > 0 ? "+" : "") + std::to_string(n);
  return key.empty() ? "no pair turns about the other" : key;
}

std::string robot_summary(const problems::CompiledGame& game, const interval::Analysis& a) {
  const problems::Geometry& g = game.geometry();
  bool planar = false;
  for (const auto& p : g.positions) planar = planar || p.size() == 2;
  if (g.empty() && !planar) return "";
  auto ws = game.make_workspace();
  std::ostringstream collisions, behaviour;
  size_t flagged = 0;
  std::map<std::string, std::vector<size_t>> kinds;  // behaviour -> solutions
  for (size_t id = 0; id < a.multistart.solutions.size(); ++id) {
    const auto z = states_of(game, a.multistart.solutions[id], ws);
    if (planar && a.classified[id].verdict.solution_class != classify::SolutionClass::Rejected)
      kinds[behaviour_key(winding(game, z))].push_back(id);
    const auto events = problems::continuous_collisions(g, game.states(), z);
    if (events.empty()) continue;
    const auto worst = std::max_element(events.begin(), events.end(),
                                        [](auto& p, auto& q) { return p.depth < q.depth; });
    char line[512];
    std::snprintf(line, sizeof line,
                  "  solution %zu: %zu violation%s between samples, deepest %s between stages %d "
                  "and %d (depth %.3g)\n",
                  id, events.size(), events.size() == 1 ? "" : "s", worst->name.c_str(),
                  worst->stage, worst->stage + 1, worst->depth);
    collisions << line;
    ++flagged;
  }
  std::string out;
  if (!g.empty())
    out += flagged == 0
               ? "continuous collision check: every solution keeps clear between samples\n"
               : "continuous collision check: " + std::to_string(flagged) + " of " +
                     std::to_string(a.multistart.solutions.size()) +
                     " solutions pass through a body or obstacle between samples (substeps: N in "
                     "the file's collisions or obstacles enforces clearance between them)\n" +
                     collisions.str();
  if (planar && !kinds.empty()) {
    out += std::to_string(kinds.size()) + " kind" + (kinds.size() == 1 ? "" : "s") +
           " of behaviour among the non-rejected solutions (winding of each pair in half-turns, "
           "+ counter-clockwise):\n";
    for (const auto& [key, ids] : kinds) {
      std::string list;
      for (size_t k = 0; k < ids.size(); ++k) list += (k ? " " : "") + std::to_string(ids[k]);
      out += "  " + key + ": solution" + (ids.size() == 1 ? " " : "s ") + list + "\n";
    }
  }
  return out;
}

}  // namespace coordkit::app
