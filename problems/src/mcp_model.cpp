#include "coordkit/problems/mcp_model.hpp"

#include <map>

namespace coordkit::problems {

namespace {

NodeId instantiate(const Expr& e, Graph& g, const std::map<std::string, int>& vars,
                   const std::map<std::string, double>& params, const SourceLocation& where) {
  switch (e->kind) {
    case ExprNode::Kind::Number:
      return g.constant(e->number);
    case ExprNode::Kind::Symbol: {
      if (auto v = vars.find(e->name); v != vars.end()) return g.input(v->second);
      if (auto p = params.find(e->name); p != params.end()) return g.constant(p->second);
      throw InputError(where, e->pos,
                       "unknown name '" + e->name + "': not a variable or a parameter");
    }
    case ExprNode::Kind::Apply: {
      const NodeId a = instantiate(e->args[0], g, vars, params, where);
      if (e->args.size() == 1) return g.unary(e->op, a);
      return g.binary(e->op, a, instantiate(e->args[1], g, vars, params, where));
    }
    default:
      throw InputError(where, e->pos, "an MCP has no stages or agents: use the variables' names");
  }
}

}  // namespace

CompiledMcpModel compile(const McpModel& m) {
  if (m.variables.empty())
    throw InputError(SourceLocation::named("mcp"), -1, "the problem has no variables");
  std::map<std::string, int> vars;
  std::map<std::string, double> params(m.parameters.begin(), m.parameters.end());
  CompiledMcpModel out;
  out.name_ = m.name;
  for (const auto& v : m.variables) {
    if (!vars.emplace(v.name, static_cast<int>(vars.size())).second)
      throw InputError(v.where, -1, "duplicate variable '" + v.name + "'");
    if (params.count(v.name))
      throw InputError(v.where, -1, "variable '" + v.name + "' has the name of a parameter");
    if (v.bounds.lower > v.bounds.upper)
      throw InputError(v.where, -1, "lower bound above upper bound for " + v.name);
    out.names_.push_back(v.name);
    out.bounds_.push_back(v.bounds);
  }
  Graph g;
  Differentiator d(g);
  std::vector<NodeId> F, J;
  out.pattern_.cols = static_cast<int>(m.variables.size());
  for (const auto& v : m.variables) {
    if (!v.function) throw InputError(v.where, -1, "variable '" + v.name + "' has no function F");
    F.push_back(instantiate(v.function, g, vars, params, v.where));
  }
  for (const NodeId f : F) {
    for (const auto& [col, node] : d.gradient(f)) {
      out.pattern_.col.push_back(col);
      J.push_back(node);
    }
    out.pattern_.row_start.push_back(static_cast<int>(out.pattern_.col.size()));
    ++out.pattern_.rows;
  }
  out.values_ = std::make_shared<const Tape>(g, F);
  out.jacobian_ = std::make_shared<const Tape>(g, J);
  return out;
}

CompiledMcpModel::Workspace CompiledMcpModel::make_workspace() const {
  Workspace w;
  w.values = values_->make_workspace();
  w.jacobian = jacobian_->make_workspace();
  return w;
}

void CompiledMcpModel::evaluate(std::span<const double> z, std::span<double> F,
                                Workspace& ws) const {
  values_->evaluate(z, F, ws.values);
}

void CompiledMcpModel::jacobian(std::span<const double> z, std::span<double> values,
                                Workspace& ws) const {
  jacobian_->evaluate(z, values, ws.jacobian);
}

}  // namespace coordkit::problems
