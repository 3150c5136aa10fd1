// compile(): resolves a Game at every stage into one hash-consed graph, differentiates it
// symbolically and flattens values and derivatives into tapes.
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <unordered_map>

#include "coordkit/problems/compiled_game.hpp"
#include "geometry.hpp"
#include "vector_expansion.hpp"

namespace coordkit::problems {

const char* to_string(ConstraintKind k) {
  return k == ConstraintKind::Inequality ? "inequality" : "equality";
}
const char* to_string(ConstraintOrigin o) {
  switch (o) {
    case ConstraintOrigin::User:
      return "user";
    case ConstraintOrigin::StateBound:
      return "state bound";
    case ConstraintOrigin::Dynamics:
      return "dynamics";
  }
  return "?";
}

class Compiler {
 public:
  Compiler(const Game& game, const CompileOptions& options)
      : expanded_(prepared(game, options, out_.geometry_)), game_(expanded_) {
    T_ = options.horizon.value_or(game.horizon);
    if (T_ < 1 || T_ > kMaxHorizon)
      throw InputError(SourceLocation::named("horizon override"), -1,
                       "the horizon must be from 1 to " + std::to_string(kMaxHorizon) + ", got " +
                           std::to_string(T_));
    formulation_ = options.formulation.value_or(game.formulation);
    long long variables = 0;
    for (const auto& a : game.agents)
      variables +=
          static_cast<long long>(T_) *
          static_cast<long long>(a.controls.size() +
                                 (formulation_ == Formulation::Constrained ? a.states.size() : 0));
    if (variables > kMaxDecisionVariables) {
      const std::string what = "the problem unrolls to " + std::to_string(variables) +
                               " decision variables over " + std::to_string(T_) +
                               " stages: at most " + std::to_string(kMaxDecisionVariables) +
                               " are supported";
      if (!game.source_file.empty()) throw InputError(game.source_file, 0, 0, "", what);
      throw InputError(SourceLocation::named("problem size"), -1, what);
    }
    // Agents by name for the expressions (a search per variable reference was quadratic).
    for (size_t i = 0; i < game.agents.size(); ++i)
      agent_of_name_.emplace(game.agents[i].name, static_cast<int>(i));
    for (const auto& [n, v] : game.parameters) params_[n] = v;
    for (const auto& [n, v] : options.parameters) {
      if (!params_.count(n))
        throw InputError(SourceLocation::named("parameter override"), -1,
                         "unknown parameter '" + n + "'");
      if (!std::isfinite(v))
        throw InputError(
            SourceLocation::named("parameter override"), -1,
            "parameter '" + n + "' = " + std::to_string(v) + ": expected a finite number");
      params_[n] = v;
    }
  }

  CompiledGame run() {
    out_.name_ = game_.name;
    out_.horizon_ = T_;
    out_.formulation_ = formulation_;
    for (const auto& a : game_.agents) out_.agents_.push_back(a.name);
    for (const auto& [n, v] : game_.parameters) out_.parameters_.emplace_back(n, params_[n]);
    out_.num_objectives_ = game_.objectives.size();
    out_.team_weights_.assign(out_.num_objectives_, 1.0);
    if (out_.num_objectives_ > 1)
      for (size_t i = 0; i < game_.agents.size(); ++i)
        out_.team_weights_[i] = game_.agents[i].weight;
    layout_variables();
    build_states();
    build_objectives();
    build_constraints();
    collect_nonsmooth();
    differentiate_and_flatten();
    return std::move(out_);
  }

 private:
  struct Context {
    int agent = -1;           // whose unqualified names resolve to variables; -1: none
    int t = 1;                // current stage
    int max_state_stage = 0;  // > 0: dynamics, which may not look past stage t
    const SourceLocation* where = nullptr;
  };

  [[noreturn]] void fail(const Context& c, const ExprNode& n, const std::string& msg) const {
    throw InputError(*c.where, n.pos, msg);
  }

  void layout_variables() {
    const size_t N = game_.agents.size();
    control_slot_.resize(N);
    state_slot_.resize(N);
    out_.agent_variables_.resize(N);
    for (size_t a = 0; a < N; ++a) {
      const AgentSpec& ag = game_.agents[a];
      control_slot_[a].assign(ag.controls.size(),
                              std::vector<int>(static_cast<size_t>(T_) + 2, -1));
      state_slot_[a].assign(ag.states.size(), std::vector<int>(static_cast<size_t>(T_) + 2, -1));
      for (int t = 1; t <= T_ + 1; ++t) {
        if (t <= T_) {
          for (size_t c = 0; c < ag.controls.size(); ++c) {
            control_slot_[a][c][static_cast<size_t>(t)] =
                add_variable(static_cast<int>(a), ag.controls[c].name, t,
                             VariableInfo::Kind::Control, ag.controls[c].bounds);
          }
        }
        if (formulation_ == Formulation::Constrained && t >= 2) {
          for (size_t s = 0; s < ag.states.size(); ++s) {
            state_slot_[a][s][static_cast<size_t>(t)] =
                add_variable(static_cast<int>(a), ag.states[s].name, t, VariableInfo::Kind::State,
                             ag.states[s].bounds);
          }
        }
      }
    }
  }

  int add_variable(int agent, const std::string& name, int stage, VariableInfo::Kind kind,
                   Bounds b) {
    VariableInfo v;
    v.agent = agent;
    v.name = name;
    v.stage = stage;
    v.kind = kind;
    v.bounds = b;
    v.label = game_.agents[static_cast<size_t>(agent)].name + "." + name + "[" +
              std::to_string(stage) + "]";
    const int slot = static_cast<int>(out_.variables_.size());
    out_.variables_.push_back(std::move(v));
    out_.agent_variables_[static_cast<size_t>(agent)].push_back(slot);
    return slot;
  }

  // Resolves a variable of agent `a` named `name` at stage `s` into its graph node.
  NodeId variable_node(const Context& c, const ExprNode& n, int a, const std::string& name, int s) {
    const AgentSpec& ag = game_.agents[static_cast<size_t>(a)];
    const std::string label = ag.name + "." + name;
    for (size_t k = 0; k < ag.controls.size(); ++k) {
      if (ag.controls[k].name != name) continue;
      if (s < 1 || s > T_)
        fail(c, n,
             "stage " + std::to_string(s) + " of control " + label +
                 " is outside the horizon at t = " + std::to_string(c.t) +
                 ": controls exist at stages 1.." + std::to_string(T_));
      if (c.max_state_stage > 0 && s > c.t)
        fail(c, n,
             "dynamics may use controls up to stage t only, not " + label + "[" +
                 std::to_string(s) + "]");
      return graph_.input(control_slot_[static_cast<size_t>(a)][k][static_cast<size_t>(s)]);
    }
    for (size_t k = 0; k < ag.states.size(); ++k) {
      if (ag.states[k].name != name) continue;
      if (s < 1 || s > T_ + 1)
        fail(c, n,
             "stage " + std::to_string(s) + " of state " + label +
                 " is outside the horizon at t = " + std::to_string(c.t) +
                 ": states exist at stages 1.." + std::to_string(T_ + 1));
      if (c.max_state_stage > 0 && s > c.max_state_stage)
        fail(c, n,
             "dynamics may use states up to stage t only, not " + label + "[" + std::to_string(s) +
                 "]");
      const NodeId id = state_node_[static_cast<size_t>(a)][k][static_cast<size_t>(s)];
      if (id < 0) fail(c, n, "state " + label + "[" + std::to_string(s) + "] is not defined yet");
      return id;
    }
    fail(c, n, "agent '" + ag.name + "' has no control or state named '" + name + "'");
  }

  const StageData* data(const std::string& name) const {
    for (const auto& d : game_.data)
      if (d.name == name) return &d;
    return nullptr;
  }
  NodeId data_node(const Context& c, const ExprNode& n, const StageData& d, int stage) {
    if (stage < 1 || static_cast<size_t>(stage) > d.values.size())
      fail(c, n,
           "stage " + std::to_string(stage) + " of data '" + d.name +
               "' at t = " + std::to_string(c.t) + ": it has values for stages 1.." +
               std::to_string(d.values.size()));
    return graph_.constant(d.values[static_cast<size_t>(stage) - 1]);
  }

  // The stages of a term or constraint; a range that does not fit the horizon is an error at it.
  std::vector<int> stages_of(const StageSet& s, const SourceLocation& where) const {
    try {
      return s.resolve(T_);
    } catch (const std::domain_error& e) {
      throw InputError(where, -1, e.what());
    }
  }

  NodeId instantiate(const Expr& e, const Context& c) {
    const ExprNode& n = *e;
    switch (n.kind) {
      case ExprNode::Kind::Number:
        return graph_.constant(n.number);
      case ExprNode::Kind::StageIndex:
        return graph_.constant(c.t);
      case ExprNode::Kind::Horizon:
        return graph_.constant(T_);
      case ExprNode::Kind::Symbol: {
        if (c.agent >= 0) {
          const AgentSpec& ag = game_.agents[static_cast<size_t>(c.agent)];
          const bool is_var = std::any_of(ag.controls.begin(), ag.controls.end(),
                                          [&](const ControlSpec& v) { return v.name == n.name; }) ||
                              std::any_of(ag.states.begin(), ag.states.end(),
                                          [&](const StateSpec& v) { return v.name == n.name; });
          if (is_var) return variable_node(c, n, c.agent, n.name, c.t);
        }
        const auto it = params_.find(n.name);
        if (it != params_.end()) return graph_.constant(it->second);
        if (const StageData* d = data(n.name)) return data_node(c, n, *d, c.t);
        if (const auto k = named_constant(n.name)) return graph_.constant(*k);
        if (agent_of_name_.count(n.name))
          fail(c, n, "'" + n.name + "' is an agent: write " + n.name + ".<variable>");
        fail(c, n,
             "unknown name '" + n.name + "': not a parameter" +
                 (c.agent >= 0 ? std::string(" or a variable of agent '") +
                                     game_.agents[static_cast<size_t>(c.agent)].name + "'"
                               : std::string(" (variables need their agent: a." + n.name + ")")));
      }
      case ExprNode::Kind::Var: {
        if (n.agent.empty() &&
            !(c.agent >= 0 && game_.agents[static_cast<size_t>(c.agent)].has_variable(n.name)))
          if (const StageData* d = data(n.name))
            return data_node(c, n, *d, n.stage.resolve(c.t, T_));
        int a = c.agent;
        if (!n.agent.empty()) {
          const auto it = agent_of_name_.find(n.agent);
          if (it == agent_of_name_.end()) fail(c, n, "unknown agent '" + n.agent + "'");
          a = it->second;
        }
        if (a < 0)
          fail(c, n,
               "'" + n.name + "[" + n.stage.to_string() +
                   "]' needs its agent here: write <agent>." + n.name);
        return variable_node(c, n, a, n.name, n.stage.resolve(c.t, T_));
      }
      case ExprNode::Kind::Vector:
      case ExprNode::Kind::VectorCall:
        fail(c, n, "a vector here: it should have been expanded (vector_expansion.hpp)");
      case ExprNode::Kind::Apply: {
        const NodeId x = instantiate(n.args[0], c);
        if (n.args.size() == 1) return graph_.unary(n.op, x);
        return graph_.binary(n.op, x, instantiate(n.args[1], c));
      }
    }
    fail(c, n, "unsupported expression");
  }

  void build_states() {
    const size_t N = game_.agents.size();
    state_node_.resize(N);
    for (size_t a = 0; a < N; ++a) {
      const AgentSpec& ag = game_.agents[a];
      state_node_[a].assign(ag.states.size(), std::vector<NodeId>(static_cast<size_t>(T_) + 2, -1));
      for (size_t s = 0; s < ag.states.size(); ++s) {
        const StateSpec& st = ag.states[s];
        Context c{static_cast<int>(a), 1, 0, &st.where_initial};
        const NodeId init = instantiate(st.initial, c);
        if (!graph_.is_constant(init))
          throw InputError(st.where_initial, -1,
                           "the initial value of " + ag.name + "." + st.name +
                               " must be a number or an expression of parameters");
        const double v = graph_.node(init).value;
        if (v < st.bounds.lower || v > st.bounds.upper) {
          std::ostringstream os;
          os << "initial value " << v << " of " << ag.name << "." << st.name
             << " is outside its bounds [" << st.bounds.lower << ", " << st.bounds.upper << "]";
          throw InputError(st.where_initial, -1, os.str());
        }
        state_node_[a][s][1] = init;
        if (formulation_ == Formulation::Constrained)
          for (int t = 2; t <= T_ + 1; ++t)
            state_node_[a][s][static_cast<size_t>(t)] =
                graph_.input(state_slot_[a][s][static_cast<size_t>(t)]);
      }
    }
    unroll_dynamics([&](size_t a, size_t s, int t, NodeId next) {
      const AgentSpec& ag = game_.agents[a];
      if (formulation_ == Formulation::Substituted) {
        state_node_[a][s][static_cast<size_t>(t) + 1] = next;
      } else {
        const NodeId h = graph_.sub(state_node_[a][s][static_cast<size_t>(t) + 1], next);
        add_constraint(
            h, ConstraintKind::Equality, static_cast<int>(a), t, ConstraintOrigin::Dynamics, -1,
            "dynamics " + ag.name + "." + ag.states[s].name + "[" + std::to_string(t + 1) + "]");
      }
    });
    if (formulation_ == Formulation::Constrained) build_rollout();
    for (size_t a = 0; a < N; ++a) {
      const AgentSpec& ag = game_.agents[a];
      for (size_t s = 0; s < ag.states.size(); ++s) {
        for (int t = 1; t <= T_ + 1; ++t) {
          out_.states_.push_back(
              {static_cast<int>(a), ag.states[s].name, t,
               ag.name + "." + ag.states[s].name + "[" + std::to_string(t) + "]"});
          state_outputs_.push_back(state_node_[a][s][static_cast<size_t>(t)]);
        }
      }
    }
  }

  void build_objectives() {
    for (size_t k = 0; k < game_.objectives.size(); ++k) {
      std::vector<NodeId> parts;
      for (const Term& term : game_.objectives[k].terms) {
        for (int t : stages_of(term.stages, term.where)) {
          Context c{
              game_.is_team_game() ? (game_.agents.size() == 1 ? 0 : -1) : static_cast<int>(k), t,
              0, &term.where};
          parts.push_back(instantiate(term.expr, c));
        }
      }
      objective_nodes_.push_back(graph_.sum(std::move(parts)));
    }
  }

  // Unrolls the dynamics stage by stage (every agent's stage-t states exist before t + 1):
  // step(agent, state, t, next) with next the state's `next` expression on the current
  // state_node_ at stage t.
  template <class Step>
  void unroll_dynamics(Step step) {
    for (int t = 1; t <= T_; ++t)
      for (size_t a = 0; a < game_.agents.size(); ++a)
        for (size_t s = 0; s < game_.agents[a].states.size(); ++s) {
          const StateSpec& st = game_.agents[a].states[s];
          Context c{static_cast<int>(a), t, t, &st.where_next};
          step(a, s, t, instantiate(st.next, c));
        }
  }

  // The constrained formulation's roll-out (CompiledGame::follow_dynamics): the dynamics unrolled
  // a second time on rolled states r, r_{t+1} = clamp(x_{t+1} - h(r_t, u_t)) with
  // h = x_{t+1} - next the dynamics constraint, so that one pass does what a pass per stage of
  // "x_{t+1} -= h(x)" did, to the bit.
  void build_rollout() {
    const auto variables = state_node_;
    unroll_dynamics([&](size_t a, size_t s, int t, NodeId next) {
      const Bounds& b = game_.agents[a].states[s].bounds;
      const NodeId x = variables[a][s][static_cast<size_t>(t) + 1];
      NodeId r = graph_.sub(x, graph_.sub(x, next));
      if (std::isfinite(b.upper)) r = graph_.binary(Op::Min, r, graph_.constant(b.upper));
      if (std::isfinite(b.lower)) r = graph_.binary(Op::Max, graph_.constant(b.lower), r);
      state_node_[a][s][static_cast<size_t>(t) + 1] = r;
      out_.rollout_slots_.push_back(state_slot_[a][s][static_cast<size_t>(t) + 1]);
      rollout_outputs_.push_back(r);
    });
    state_node_ = variables;
  }

  void add_constraint(NodeId node, ConstraintKind kind, int owner, int stage,
                      ConstraintOrigin origin, int spec, std::string label) {
    ConstraintInfo info;
    info.label = std::move(label);
    info.kind = kind;
    info.owner = owner;
    info.stage = stage;
    info.origin = origin;
    info.spec = spec;
    if (spec >= 0) info.name = game_.constraints[static_cast<size_t>(spec)].name;
    out_.constraints_.push_back(std::move(info));
    constraint_nodes_.push_back(node);
  }

  void build_constraints() {
    for (size_t j = 0; j < game_.constraints.size(); ++j) {
      const ConstraintSpec& spec = game_.constraints[j];
      const int owner = spec.sharing == Sharing::Private ? agent_of_name_.at(spec.owner) : -1;
      for (int t : stages_of(spec.stages, spec.where)) {
        Context c{owner >= 0 ? owner : (game_.agents.size() == 1 ? 0 : -1), t, 0, &spec.where};
        const NodeId lhs = instantiate(spec.comparison.lhs, c);
        const NodeId rhs = instantiate(spec.comparison.rhs, c);
        const bool ineq = spec.comparison.relation != Relation::Equal;
        const NodeId g = spec.comparison.relation == Relation::LessEqual ? graph_.sub(rhs, lhs)
                                                                         : graph_.sub(lhs, rhs);
        if (graph_.is_constant(g)) {
          const double v = graph_.node(g).value;
          if ((ineq && v < 0.0) || (!ineq && v != 0.0)) {
            std::ostringstream os;
            os << "constraint '" << spec.name << "' at stage " << t
               << " depends on no decision variable and is violated (its value is " << v << ")";
            throw InputError(spec.where, -1, os.str());
          }
          ++out_.stats_.constant_constraints_dropped;
          continue;
        }
        add_constraint(g, ineq ? ConstraintKind::Inequality : ConstraintKind::Equality, owner, t,
                       ConstraintOrigin::User, static_cast<int>(j),
                       spec.name + "[" + std::to_string(t) + "]");
        sharing_.push_back(spec.sharing);
      }
    }
    // State bounds of the substituted form become private inequalities at stages 2..T+1; in the
    // constrained form they are variable bounds.
    if (formulation_ == Formulation::Substituted) {
      for (size_t a = 0; a < game_.agents.size(); ++a) {
        const AgentSpec& ag = game_.agents[a];
        for (size_t s = 0; s < ag.states.size(); ++s) {
          const Bounds& b = ag.states[s].bounds;
          for (int t = 2; t <= T_ + 1; ++t) {
            const NodeId z = state_node_[a][s][static_cast<size_t>(t)];
            const std::string label =
                ag.name + "." + ag.states[s].name + "[" + std::to_string(t) + "]";
            if (std::isfinite(b.lower))
              add_bound(graph_.sub(z, graph_.constant(b.lower)), static_cast<int>(a), t,
                        label + " >= lower bound");
            if (std::isfinite(b.upper))
              add_bound(graph_.sub(graph_.constant(b.upper), z), static_cast<int>(a), t,
                        label + " <= upper bound");
          }
        }
      }
    }
  }

  void add_bound(NodeId g, int agent, int stage, std::string label) {
    if (graph_.is_constant(g)) {
      ++out_.stats_.constant_constraints_dropped;
      return;
    }
    add_constraint(g, ConstraintKind::Inequality, agent, stage, ConstraintOrigin::StateBound, -1,
                   std::move(label));
  }

  void collect_nonsmooth() {
    auto scan = [this](const Expr& e) {
      if (!e) return;
      for_each_node(e, [this](const ExprNode& n) {
        if (n.kind == ExprNode::Kind::Apply && is_nonsmooth(n.op))
          out_.nonsmooth_.insert(to_string(n.op));
      });
    };
    for (const auto& o : game_.objectives)
      for (const auto& t : o.terms) scan(t.expr);
    for (const auto& c : game_.constraints) {
      scan(c.comparison.lhs);
      scan(c.comparison.rhs);
    }
    for (const auto& a : game_.agents)
      for (const auto& s : a.states) scan(s.next);
  }

  using Row = std::vector<std::pair<int, NodeId>>;  // (input slot, derivative node)

  // The MCP of the game (see CompiledGame::mcp_function) as one tape in two groups, F and its
  // Jacobian; the multipliers are graph inputs n..n+m-1 after the variables.
  void build_mcp(Differentiator& diff, const std::vector<Row>& objective_rows,
                 const std::vector<Row>& constraint_rows) {
    const int n = static_cast<int>(out_.variables_.size());
    const int m = static_cast<int>(constraint_nodes_.size());
    auto owner = [&](int v) { return out_.variables_[static_cast<size_t>(v)].agent; };
    std::vector<NodeId> own_gradient(static_cast<size_t>(n), graph_.zero());
    for (size_t k = 0; k < objective_rows.size(); ++k)
      for (const auto& [v, node] : objective_rows[k])
        if (v < n && out_.objective_of(owner(v)) == static_cast<int>(k))
          own_gradient[static_cast<size_t>(v)] = node;
    std::vector<std::vector<NodeId>> forces(static_cast<size_t>(n));
    for (int j = 0; j < m; ++j)
      for (const auto& [v, node] : constraint_rows[static_cast<size_t>(j)])
        if (v < n && out_.in_lagrangian(owner(v), j))
          forces[static_cast<size_t>(v)].push_back(graph_.mul(graph_.input(n + j), node));
    std::vector<NodeId> F(static_cast<size_t>(n + m));
    for (int v = 0; v < n; ++v)
      F[static_cast<size_t>(v)] = graph_.sub(own_gradient[static_cast<size_t>(v)],
                                             graph_.sum(std::move(forces[static_cast<size_t>(v)])));
    for (int j = 0; j < m; ++j)
      F[static_cast<size_t>(n + j)] = constraint_nodes_[static_cast<size_t>(j)];

    // Jacobian entries (row, column, node), then in compressed-column order. The x-block is each
    // agent's Lagrangian Hessian row; where rows v and w come from the same Lagrangian, entry
    // (v, w) with w > v is entry (w, v): the upper triangle costs no instruction then.
    bool one_lagrangian = out_.is_team_game();  // unless a private constraint crosses owners
    for (int j = 0; j < m && one_lagrangian; ++j) {
      const int o = out_.constraints_[static_cast<size_t>(j)].owner;
      if (o >= 0)
        for (const auto& [v, node] : constraint_rows[static_cast<size_t>(j)])
          if (v < n && owner(v) != o) one_lagrangian = false;
    }
    auto symmetric = [&](int v, int w) { return one_lagrangian || owner(v) == owner(w); };
    struct Entry {
      int row, col;
      NodeId node;
    };
    std::vector<Row> rows(static_cast<size_t>(n));
    for (int v = 0; v < n; ++v)
      rows[static_cast<size_t>(v)] = diff.gradient(F[static_cast<size_t>(v)]);
    std::vector<Entry> entries;
    for (int v = 0; v < n; ++v)
      for (const auto& [slot, node] : rows[static_cast<size_t>(v)]) {
        if (slot >= n + m) continue;
        if (slot < n && slot > v && symmetric(v, slot)) {
          const Row& mirror = rows[static_cast<size_t>(slot)];
          const auto it =
              std::lower_bound(mirror.begin(), mirror.end(), std::make_pair(v, NodeId{-1}));
          // An entry (w, v) that simplified to 0 is 0 here too: a structural zero then.
          if (it != mirror.end() && it->first == v) entries.push_back({v, slot, it->second});
          continue;
        }
        entries.push_back({v, slot, node});
      }
    for (int j = 0; j < m; ++j)
      for (const auto& [v, node] : constraint_rows[static_cast<size_t>(j)])
        if (v < n) entries.push_back({n + j, v, node});
    std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
      return a.col != b.col ? a.col < b.col : a.row < b.row;
    });
    ColumnPattern& p = out_.mcp_pattern_;
    p.rows = p.cols = n + m;
    p.col_start.assign(static_cast<size_t>(n + m) + 1, 0);
    std::vector<NodeId> jacobian;
    for (const Entry& e : entries) {
      p.row.push_back(e.row);
      ++p.col_start[static_cast<size_t>(e.col) + 1];
      jacobian.push_back(e.node);
    }
    for (int c = 0; c < n + m; ++c)
      p.col_start[static_cast<size_t>(c) + 1] += p.col_start[static_cast<size_t>(c)];
    out_.mcp_ = std::make_shared<const Tape>(Tape::grouped(graph_, {F, jacobian}));
    out_.stats_.mcp_function_instructions = out_.mcp_->num_instructions(0);
    out_.stats_.mcp_jacobian_instructions = out_.mcp_->num_instructions(1);
  }

  static void append_row(SparsePattern& p, const std::vector<std::pair<int, NodeId>>& entries,
                         std::vector<NodeId>& nodes, int max_col) {
    for (const auto& [col, node] : entries) {
      if (col > max_col) continue;
      p.col.push_back(col);
      nodes.push_back(node);
    }
    p.row_start.push_back(static_cast<int>(p.col.size()));
    ++p.rows;
  }

  void differentiate_and_flatten() {
    const int n = static_cast<int>(out_.variables_.size());
    const int K = static_cast<int>(objective_nodes_.size());
    const int m = static_cast<int>(constraint_nodes_.size());
    Differentiator diff(graph_);

    // First derivatives, and the owner of each constraint whose sharing is automatic.
    std::vector<NodeId> gradient_nodes, jacobian_nodes;
    std::vector<Row> objective_rows, constraint_rows;
    out_.gradient_pattern_.cols = n;
    for (NodeId f : objective_nodes_) {
      objective_rows.push_back(diff.gradient(f));
      append_row(out_.gradient_pattern_, objective_rows.back(), gradient_nodes, n - 1);
    }
    out_.jacobian_pattern_.cols = n;
    size_t user_index = 0;
    for (int j = 0; j < m; ++j) {
      constraint_rows.push_back(diff.gradient(constraint_nodes_[static_cast<size_t>(j)]));
      const Row& row = constraint_rows.back();
      append_row(out_.jacobian_pattern_, row, jacobian_nodes, n - 1);
      ConstraintInfo& info = out_.constraints_[static_cast<size_t>(j)];
      if (info.origin != ConstraintOrigin::User) continue;
      const Sharing sharing = sharing_[user_index++];
      if (sharing != Sharing::Auto) continue;
      std::set<int> owners;
      for (const auto& [col, node] : row)
        owners.insert(out_.variables_[static_cast<size_t>(col)].agent);
      info.owner = owners.size() == 1 ? *owners.begin() : -1;
    }

    // Hessian of W = sum_k w_k f_k - sum_j y_j c_j, with w and y as inputs after x.
    std::vector<NodeId> w_parts;
    for (int k = 0; k < K; ++k)
      w_parts.push_back(graph_.mul(graph_.input(n + k), objective_nodes_[static_cast<size_t>(k)]));
    for (int j = 0; j < m; ++j)
      w_parts.push_back(graph_.neg(
          graph_.mul(graph_.input(n + K + j), constraint_nodes_[static_cast<size_t>(j)])));
    const NodeId W = graph_.sum(std::move(w_parts));
    std::vector<NodeId> grad_w(static_cast<size_t>(n), graph_.zero());
    for (const auto& [slot, node] : diff.gradient(W))
      if (slot < n) grad_w[static_cast<size_t>(slot)] = node;
    std::vector<NodeId> hessian_nodes;
    out_.hessian_pattern_.cols = n;
    for (int j = 0; j < n; ++j)
      append_row(out_.hessian_pattern_, diff.gradient(grad_w[static_cast<size_t>(j)]),
                 hessian_nodes, j);

    std::vector<NodeId> value_nodes = objective_nodes_;
    value_nodes.insert(value_nodes.end(), constraint_nodes_.begin(), constraint_nodes_.end());
    out_.values_ = std::make_shared<const Tape>(graph_, value_nodes);
    out_.derivatives_ = std::make_shared<const Tape>(
        Tape::sharing(graph_, {gradient_nodes, jacobian_nodes, hessian_nodes}));
    out_.states_tape_ = std::make_shared<const Tape>(graph_, state_outputs_);
    out_.rollout_ = std::make_shared<const Tape>(graph_, rollout_outputs_);
    build_mcp(diff, objective_rows, constraint_rows);
    out_.stats_.graph_nodes = graph_.size();
    out_.stats_.value_instructions = out_.values_->num_instructions();
    const Tape& d = *out_.derivatives_;  // what each evaluation at a new x runs
    out_.stats_.first_order_instructions =
        d.num_instructions(0) + d.num_instructions(1) + d.num_instructions(2);
    out_.stats_.hessian_instructions = d.num_instructions(0) + d.num_instructions(3);
  }

  // The game as compile() reads it: validated, its collisions and obstacles lowered into
  // constraints at the horizon, its vectors expanded into scalars.
  static Game prepared(const Game& game, const CompileOptions& options, Geometry& geometry) {
    game.validate();
    const int T = options.horizon.value_or(game.horizon);
    if (T < 1 || T > kMaxHorizon) return game;  // reported by the constructor
    return expand_vectors(lower_geometry(game, T, geometry));
  }
  CompiledGame out_;
  const Game expanded_;
  const Game& game_;
  int T_ = 1;
  Formulation formulation_;
  std::map<std::string, double> params_;
  std::unordered_map<std::string, int> agent_of_name_;
  Graph graph_;
  std::vector<std::vector<std::vector<int>>> control_slot_, state_slot_;  // [agent][var][stage]
  std::vector<std::vector<std::vector<NodeId>>> state_node_;
  std::vector<NodeId> objective_nodes_, constraint_nodes_, state_outputs_, rollout_outputs_;
  std::vector<Sharing> sharing_;  // of each user constraint instance, in order
};

CompiledGame compile(const Game& game, const CompileOptions& options) {
  return Compiler(game, options).run();
}

}  // namespace coordkit::problems
