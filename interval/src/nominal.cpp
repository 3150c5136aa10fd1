#include "coordkit/interval/nominal.hpp"

#include <cmath>
#include <map>
#include <stdexcept>

#include "coordkit/problems/parse.hpp"

namespace coordkit::interval {

namespace {

// Per agent the state names of its position: its body's (geometry), else px and py when it has
// both (hand-written robots, as the figures read them), else none.
std::vector<std::vector<std::string>> position_names(const problems::CompiledGame& g) {
  std::vector<std::vector<std::string>> names = g.geometry().positions;
  names.resize(g.num_agents());
  for (size_t i = 0; i < names.size(); ++i) {
    if (!names[i].empty()) continue;
    bool px = false, py = false;
    for (const auto& s : g.states())
      if (static_cast<size_t>(s.agent) == i) px = px || s.name == "px", py = py || s.name == "py";
    if (px && py) names[i] = {"px", "py"};
  }
  return names;
}

// Positions of every agent at every state stage of x: pos[agent][stage] (stage 1..T+1).
using Positions = std::vector<std::vector<std::vector<double>>>;
Positions positions_of(const problems::CompiledGame& g, const Eigen::VectorXd& x) {
  const auto positions = position_names(g);
  Positions pos(g.num_agents(),
                std::vector<std::vector<double>>(static_cast<size_t>(g.horizon()) + 2));
  if (x.size() == 0) return pos;
  auto ws = g.make_workspace();
  std::vector<double> states(g.states().size());
  g.state_trajectory(std::span<const double>(x.data(), static_cast<size_t>(x.size())), states, ws);
  for (size_t k = 0; k < states.size(); ++k) {
    const auto& info = g.states()[k];
    const auto& names = positions[static_cast<size_t>(info.agent)];
    for (size_t c = 0; c < names.size(); ++c)
      if (names[c] == info.name) {
        auto& p = pos[static_cast<size_t>(info.agent)][static_cast<size_t>(info.stage)];
        p.resize(names.size());
        p[c] = states[k];
      }
  }
  return pos;
}

bool has_positions(const problems::CompiledGame& g) {
  for (const auto& p : position_names(g))
    if (!p.empty()) return true;
  return false;
}

double mean_distance(const Positions& pos, const std::vector<int>& coalition,
                     const std::vector<int>& stages) {
  double sum = 0;
  int count = 0;
  for (size_t a = 0; a < coalition.size(); ++a)
    for (size_t b = a + 1; b < coalition.size(); ++b)
      for (int t : stages) {
        const auto& pa = pos[static_cast<size_t>(coalition[a])][static_cast<size_t>(t)];
        const auto& pb = pos[static_cast<size_t>(coalition[b])][static_cast<size_t>(t)];
        if (pa.empty() || pa.size() != pb.size()) continue;
        double d2 = 0;
        for (size_t c = 0; c < pa.size(); ++c) d2 += (pa[c] - pb[c]) * (pa[c] - pb[c]);
        sum += std::sqrt(d2);
        ++count;
      }
  return count ? sum / count : 0.0;
}

struct Names {
  const problems::CompiledGame& g;
  std::map<std::string, double> values;
  std::optional<double> operator()(const std::string& n) const {
    if (const auto it = values.find(n); it != values.end()) return it->second;
    for (const auto& [name, v] : g.parameters())
      if (name == n) return v;
    return std::nullopt;
  }
};

Names names_for(const problems::CompiledGame& g, const std::vector<int>& coalition,
                const std::vector<int>& stages, double distance) {
  Names n{g,
          {{"start", stages.front()},
           {"end", stages.back()},
           {"length", static_cast<double>(stages.size())},
           {"size", static_cast<double>(coalition.size())}}};
  if (has_positions(g)) n.values["distance"] = distance;
  return n;
}

}  // namespace

std::string check_nominal(const problems::CompiledGame& game, const std::string& text,
                          int* offset) {
  try {
    const problems::Expr e = problems::parse_expression(text);
    std::vector<int> all(game.num_agents());
    for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    problems::evaluate_named(e, names_for(game, all, {1}, 0.0), game.horizon());
  } catch (const problems::ExprSyntaxError& err) {
    if (offset) *offset = err.offset();
    std::string why = err.what();
    if (why.rfind("unknown name", 0) == 0)
      why += " (expected start, end, length, size, T, a parameter" +
             std::string(has_positions(game) ? ", distance" : "") + ")";
    return why;
  }
  return {};
}

std::vector<double> nominal_values(const problems::CompiledGame& game, const std::string& text,
                                   const std::vector<std::vector<int>>& coalitions,
                                   const std::vector<std::vector<int>>& sets,
                                   const Eigen::VectorXd& reference) {
  if (const std::string why = check_nominal(game, text); !why.empty())
    throw std::invalid_argument("nominal_q '" + text + "': " + why);
  const problems::Expr e = problems::parse_expression(text);
  const Positions pos = positions_of(game, reference);
  std::vector<double> out;
  double sum = 0;
  for (const auto& c : coalitions)
    for (const auto& s : sets) {
      const double v = problems::evaluate_named(e, names_for(game, c, s, mean_distance(pos, c, s)),
                                                game.horizon());
      if (!(v >= 0) || !std::isfinite(v))
        throw std::invalid_argument("nominal_q '" + text + "' is " + std::to_string(v) +
                                    " on stages " + std::to_string(s.front()) + ".." +
                                    std::to_string(s.back()) + ": expected a finite value >= 0");
      out.push_back(v);
      sum += v;
    }
  if (!(sum > 0)) throw std::invalid_argument("nominal_q '" + text + "' is 0 on every set");
  return out;
}

}  // namespace coordkit::interval
