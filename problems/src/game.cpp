#include "coordkit/problems/game.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "op_eval.hpp"

namespace coordkit::problems {

const char* to_string(Formulation f) {
  return f == Formulation::Substituted ? "substituted" : "constrained";
}

std::optional<Formulation> formulation_from_string(const std::string& s) {
  if (s == "substituted") return Formulation::Substituted;
  if (s == "constrained") return Formulation::Constrained;
  return std::nullopt;
}

AgentSpec& AgentSpec::add_control(std::string control, Bounds b) {
  controls.push_back({std::move(control), b, {}});
  return *this;
}

AgentSpec& AgentSpec::add_state(std::string state, Expr next, Expr initial, Bounds b) {
  StateSpec s;
  s.name = std::move(state);
  s.next = std::move(next);
  s.initial = std::move(initial);
  s.bounds = b;
  states.push_back(std::move(s));
  return *this;
}

AgentSpec& AgentSpec::add_vector(std::string vector_name, std::vector<std::string> components) {
  VectorSpec v;
  v.name = std::move(vector_name);
  v.components = std::move(components);
  vectors.push_back(std::move(v));
  return *this;
}

const VectorSpec* AgentSpec::find_vector(const std::string& v) const {
  for (const auto& x : vectors)
    if (x.name == v) return &x;
  return nullptr;
}

bool AgentSpec::has_variable(const std::string& v) const {
  return std::any_of(controls.begin(), controls.end(),
                     [&](const ControlSpec& c) { return c.name == v; }) ||
         std::any_of(states.begin(), states.end(), [&](const StateSpec& s) { return s.name == v; });
}

namespace {
// An end of a stage range at horizon T: numbers, T and arithmetic.
double range_end(const Expr& e, int horizon) {
  switch (e->kind) {
    case ExprNode::Kind::Number:
      return e->number;
    case ExprNode::Kind::Horizon:
      return horizon;
    case ExprNode::Kind::Apply: {
      const double a = range_end(e->args[0], horizon);
      const double b = e->args.size() > 1 ? range_end(e->args[1], horizon) : 0.0;
      return detail::eval_op(e->op, a, b);
    }
    default:
      throw std::domain_error("the ends of a stage range are integer expressions of T");
  }
}
}  // namespace

std::vector<int> StageSet::resolve(int horizon) const {
  std::vector<int> out;
  switch (kind) {
    case Kind::Controls:
      for (int t = 1; t <= horizon; ++t) out.push_back(t);
      break;
    case Kind::States:
      for (int t = 1; t <= horizon + 1; ++t) out.push_back(t);
      break;
    case Kind::Final:
      out.push_back(horizon + 1);
      break;
    case Kind::List:
      out = list;
      break;
    case Kind::Range: {
      const double a = range_end(first, horizon), b = range_end(last, horizon);
      auto stage = [&](double v) {
        std::ostringstream os;
        os << v;
        if (v != std::floor(v))
          throw std::domain_error("the stage range " + to_string() + " has an end " + os.str() +
                                  " at T = " + std::to_string(horizon) + ": expected an integer");
        if (v < 1 || v > horizon + 1)
          throw std::domain_error("the stage range " + to_string() + " reaches stage " + os.str() +
                                  " at T = " + std::to_string(horizon) + ": stages are 1.." +
                                  std::to_string(horizon + 1));
        return static_cast<int>(v);
      };
      const int s = stage(a), e = stage(b);
      if (s > e)
        throw std::domain_error("the stage range " + to_string() +
                                " is empty at T = " + std::to_string(horizon) + " (" +
                                std::to_string(s) + " > " + std::to_string(e) + ")");
      for (int t = s; t <= e; ++t) out.push_back(t);
      break;
    }
  }
  return out;
}

std::string StageSet::to_string() const {
  switch (kind) {
    case Kind::Controls:
      return "controls";
    case Kind::States:
      return "states";
    case Kind::Final:
      return "final";
    case Kind::List: {
      std::ostringstream os;
      os << '[';
      for (size_t i = 0; i < list.size(); ++i) os << (i ? ", " : "") << list[i];
      os << ']';
      return os.str();
    }
    case Kind::Range:
      return problems::to_string(first) + ".." + problems::to_string(last);
  }
  return "?";
}

Game& Game::set_parameter(const std::string& p, double value) {
  for (auto& [n, v] : parameters) {
    if (n == p) {
      v = value;
      return *this;
    }
  }
  parameters.emplace_back(p, value);
  return *this;
}

AgentSpec& Game::add_agent(std::string agent_name, std::string type) {
  AgentSpec a;
  a.name = std::move(agent_name);
  a.type = std::move(type);
  agents.push_back(std::move(a));
  return agents.back();
}

Game& Game::add_team_term(Expr expr, StageSet stages) {
  if (objectives.empty()) objectives.resize(1);
  Term t{std::move(expr), std::move(stages), {}, {}};
  t.where.what = "team objective term " + std::to_string(objectives[0].terms.size() + 1);
  objectives[0].terms.push_back(std::move(t));
  return *this;
}

Game& Game::add_agent_term(const std::string& agent, Expr expr, StageSet stages) {
  const int i = agent_index(agent);
  if (i < 0)
    throw InputError(SourceLocation::named("objective of '" + agent + "'"), -1,
                     "unknown agent '" + agent + "' (add agents before their objectives)");
  objectives.resize(agents.size());
  Term t{std::move(expr), std::move(stages), {}, {}};
  t.where.what = "objective of " + agent + ", term " +
                 std::to_string(objectives[static_cast<size_t>(i)].terms.size() + 1);
  objectives[static_cast<size_t>(i)].terms.push_back(std::move(t));
  return *this;
}

Game& Game::add_constraint(std::string constraint_name, Comparison c, StageSet stages,
                           Sharing sharing, std::string owner) {
  ConstraintSpec s;
  s.where.what = "constraint '" + constraint_name + "'";
  s.name = std::move(constraint_name);
  s.comparison = std::move(c);
  s.stages = std::move(stages);
  s.sharing = sharing;
  s.owner = std::move(owner);
  constraints.push_back(std::move(s));
  return *this;
}

int Game::agent_index(const std::string& agent) const {
  for (size_t i = 0; i < agents.size(); ++i)
    if (agents[i].name == agent) return static_cast<int>(i);
  return -1;
}

std::optional<double> Game::parameter(const std::string& p) const {
  for (const auto& [n, v] : parameters)
    if (n == p) return v;
  return std::nullopt;
}

namespace {
void check_bounds(const Bounds& b, const std::string& what, const SourceLocation& where) {
  if (b.lower > b.upper) {
    std::ostringstream os;
    os << "lower bound " << b.lower << " exceeds upper bound " << b.upper << " for " << what;
    throw InputError(where, -1, os.str());
  }
}
bool reserved(const std::string& n) { return n == "t" || n == "T"; }
}  // namespace

void Game::validate() const {
  const SourceLocation here = SourceLocation::named(name.empty() ? "game" : "game '" + name + "'");
  if (horizon < 1)
    throw InputError(here, -1, "horizon must be at least 1, got " + std::to_string(horizon));
  if (agents.empty()) throw InputError(here, -1, "the game has no agents");
  std::set<std::string> names;
  for (const auto& [p, v] : parameters) {
    if (reserved(p)) throw InputError(here, -1, "'" + p + "' is reserved for the stage index");
    if (!names.insert(p).second) throw InputError(here, -1, "duplicate parameter '" + p + "'");
  }
  std::set<std::string> agent_names;
  for (const auto& a : agents) {
    if (!agent_names.insert(a.name).second)
      throw InputError(a.where, -1, "duplicate agent name '" + a.name + "'");
    if (names.count(a.name))
      throw InputError(a.where, -1, "agent '" + a.name + "' has the name of a parameter");
    if (a.controls.empty() && a.states.empty())
      throw InputError(a.where, -1, "agent '" + a.name + "' has neither controls nor states");
    std::set<std::string> vars;
    for (const auto& c : a.controls) {
      if (reserved(c.name) || !vars.insert(c.name).second)
        throw InputError(c.where, -1,
                         "duplicate or reserved variable name '" + c.name + "' in " + a.name);
      check_bounds(c.bounds, a.name + "." + c.name, c.where);
    }
    for (const auto& s : a.states) {
      if (reserved(s.name) || !vars.insert(s.name).second)
        throw InputError(s.where_next, -1,
                         "duplicate or reserved variable name '" + s.name + "' in " + a.name);
      check_bounds(s.bounds, a.name + "." + s.name, s.where_next);
      if (!s.next)
        throw InputError(s.where_next, -1, "state " + a.name + "." + s.name + " has no dynamics");
      if (!s.initial)
        throw InputError(s.where_initial, -1,
                         "state " + a.name + "." + s.name + " has no initial value");
    }
  }
  if (objectives.empty()) throw InputError(here, -1, "the game has no objective");
  if (objectives.size() != 1 && objectives.size() != agents.size())
    throw InputError(here, -1,
                     "a game has one team objective or one objective per agent; got " +
                         std::to_string(objectives.size()) + " for " +
                         std::to_string(agents.size()) + " agents");
  std::set<std::string> constraint_names;
  for (const auto& c : constraints) {
    if (!constraint_names.insert(c.name).second)
      throw InputError(c.where, -1, "duplicate constraint name '" + c.name + "'");
    if (c.sharing == Sharing::Private && !agent_names.count(c.owner))
      throw InputError(c.where, -1, "unknown owner agent '" + c.owner + "'");
  }
  auto check_list = [this](const StageSet& s, const SourceLocation& where) {
    if (s.kind != StageSet::Kind::List) return;
    if (s.list.empty()) throw InputError(where, -1, "the list of stages is empty");
    for (int t : s.list)
      if (t < 1 || t > horizon + 1)
        throw InputError(where, -1,
                         "stage " + std::to_string(t) + " is outside the horizon 1.." +
                             std::to_string(horizon + 1));
  };
  for (const auto& o : objectives)
    for (const auto& t : o.terms) check_list(t.stages, t.where);
  for (const auto& c : constraints) check_list(c.stages, c.where);
}

void for_each_expression(Game& game,
                         const std::function<void(Expr&, int, const SourceLocation&)>& f) {
  const int single = game.agents.size() == 1 ? 0 : -1;
  std::unordered_map<std::string, int> owners;  // a search per constraint was quadratic
  for (size_t a = 0; a < game.agents.size(); ++a) owners[game.agents[a].name] = static_cast<int>(a);
  for (size_t k = 0; k < game.objectives.size(); ++k)
    for (Term& t : game.objectives[k].terms)
      f(t.expr, game.is_team_game() ? single : static_cast<int>(k), t.where);
  for (ConstraintSpec& c : game.constraints) {
    const auto it = owners.find(c.owner);
    const int owner =
        c.sharing == Sharing::Private ? (it == owners.end() ? -1 : it->second) : single;
    f(c.comparison.lhs, owner, c.where);
    f(c.comparison.rhs, owner, c.where);
  }
  for (size_t a = 0; a < game.agents.size(); ++a)
    for (StateSpec& s : game.agents[a].states) {
      if (s.next) f(s.next, static_cast<int>(a), s.where_next);
      if (s.initial) f(s.initial, static_cast<int>(a), s.where_initial);
    }
}

std::pair<std::string, int> split_stage(const std::string& label) {
  if (label.empty() || label.back() != ']') return {"", 0};
  const auto open = label.rfind('[');
  if (open == std::string::npos || open + 2 > label.size() - 1) return {"", 0};
  int stage = 0;
  for (size_t i = open + 1; i + 1 < label.size(); ++i) {
    if (label[i] < '0' || label[i] > '9' || stage > 100000000) return {"", 0};
    stage = 10 * stage + (label[i] - '0');
  }
  return {label.substr(0, open), stage};
}

namespace {

// The value at fraction f in [0, 1] of a polyline through equally spaced waypoints.
double along(const std::vector<double>& w, double f) {
  if (w.size() == 1) return w[0];
  const double p = f * static_cast<double>(w.size() - 1);
  const auto k = std::min(static_cast<size_t>(p), w.size() - 2);
  const double t = p - static_cast<double>(k);
  return (1 - t) * w[k] + t * w[k + 1];
}

}  // namespace

void NamedPoint::add(std::string label, double value, std::vector<double> series,
                     SourceLocation at) {
  names.push_back(std::move(label));
  values.push_back(value);
  waypoints.push_back(std::move(series));
  where.push_back(std::move(at));
}

std::vector<double> NamedPoint::over(const std::vector<std::string>& labels,
                                     std::vector<double> fill) const {
  std::unordered_map<std::string, size_t> index;
  std::unordered_map<std::string, std::vector<std::pair<int, size_t>>> series;
  for (size_t i = 0; i < labels.size(); ++i) {
    index.emplace(labels[i], i);
    if (auto [base, stage] = split_stage(labels[i]); !base.empty())
      series[base].emplace_back(stage, i);
  }
  for (auto& [base, stages] : series) std::sort(stages.begin(), stages.end());
  for (size_t k = 0; k < names.size(); ++k) {
    const std::string& n = names[k];
    const bool listed = k < waypoints.size() && !waypoints[k].empty();
    auto it = index.find(n);
    // One-stage labels are written without "[1]"; the full label names the same variable.
    if (it == index.end() && n.size() > 3 && n.compare(n.size() - 3, 3, "[1]") == 0)
      it = index.find(n.substr(0, n.size() - 3));
    if (it != index.end()) {
      if (listed)
        throw InputError(where[k], -1,
                         "a list of values for '" + n +
                             "', which is one variable: a list belongs to a series (a label "
                             "without its stage, such as a.px)");
      fill[it->second] = values[k];
      continue;
    }
    const auto s = series.find(n);
    if (s == series.end()) {
      std::string list;
      for (size_t i = 0; i < labels.size() && i < 8; ++i) list += (i ? ", " : "") + labels[i];
      if (labels.size() > 8) list += ", ...";
      throw InputError(where[k], -1,
                       "unknown variable '" + n + "': expected one of " + list +
                           " or a series of them without the stage");
    }
    const auto& stages = s->second;
    const double first = stages.front().first, span = stages.back().first - first;
    for (const auto& [stage, i] : stages)
      fill[i] = listed ? along(waypoints[k], span > 0 ? (stage - first) / span : 0.0) : values[k];
  }
  return fill;
}

}  // namespace coordkit::problems
