#include "coordkit/problems/expr.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace coordkit::problems {

namespace {
struct OpInfo {
  const char* name;
  int arity;
  bool nonsmooth;
  bool is_function;  // callable by name in the language
};

const OpInfo& info(Op op) {
  static const OpInfo table[] = {
      {"const", 0, false, false}, {"input", 0, false, false}, {"+", 2, false, false},
      {"-", 2, false, false},     {"*", 2, false, false},     {"/", 2, false, false},
      {"^", 2, false, false},     {"neg", 1, false, false},   {"exp", 1, false, true},
      {"log", 1, false, true},    {"sqrt", 1, false, true},   {"sin", 1, false, true},
      {"cos", 1, false, true},    {"tan", 1, false, true},    {"tanh", 1, false, true},
      {"atan", 1, false, true},   {"atan2", 2, false, true},  {"sinh", 1, false, true},
      {"cosh", 1, false, true},   {"sq", 1, false, true},     {"hypot", 2, true, true},
      {"abs", 1, true, true},     {"min", 2, true, true},     {"max", 2, true, true},
      {"sign", 1, true, false},   {"le", 2, true, false},     {"gate", 2, false, false},
  };
  return table[static_cast<int>(op)];
}
}  // namespace

const char* to_string(Op op) { return info(op).name; }
int arity(Op op) { return info(op).arity; }
bool is_nonsmooth(Op op) { return info(op).nonsmooth; }

bool function_from_name(const std::string& name, Op& op) {
  for (int i = 0; i <= static_cast<int>(Op::Le); ++i) {
    const Op candidate = static_cast<Op>(i);
    if (info(candidate).is_function && name == info(candidate).name) {
      op = candidate;
      return true;
    }
  }
  return false;
}

int StageRef::resolve(int t, int horizon) const {
  switch (base) {
    case Base::Current:
      return t + offset;
    case Base::Absolute:
      return offset;
    case Base::Horizon:
      return horizon + offset;
  }
  return offset;
}

std::string StageRef::to_string() const {
  auto with_offset = [this](const char* b) {
    std::string s = b;
    if (offset > 0) s.push_back('+');
    if (offset != 0) s.append(std::to_string(offset));
    return s;
  };
  switch (base) {
    case Base::Current:
      return with_offset("t");
    case Base::Absolute:
      return std::to_string(offset);
    case Base::Horizon:
      return with_offset("T");
  }
  return "?";
}

namespace {
Expr make(ExprNode n) { return std::make_shared<const ExprNode>(std::move(n)); }
}  // namespace

Expr number(double value, int pos) {
  ExprNode n;
  n.kind = ExprNode::Kind::Number;
  n.number = value;
  n.pos = pos;
  return make(std::move(n));
}

Expr symbol(std::string name, int pos) {
  ExprNode n;
  n.kind = ExprNode::Kind::Symbol;
  n.name = std::move(name);
  n.pos = pos;
  return make(std::move(n));
}

Expr var(std::string agent, std::string name, StageRef stage, int pos) {
  ExprNode n;
  n.kind = ExprNode::Kind::Var;
  n.agent = std::move(agent);
  n.name = std::move(name);
  n.stage = stage;
  n.pos = pos;
  return make(std::move(n));
}

Expr stage_index(int pos) {
  ExprNode n;
  n.kind = ExprNode::Kind::StageIndex;
  n.pos = pos;
  return make(std::move(n));
}

Expr horizon(int pos) {
  ExprNode n;
  n.kind = ExprNode::Kind::Horizon;
  n.pos = pos;
  return make(std::move(n));
}

Expr apply(Op op, std::vector<Expr> args, int pos) {
  ExprNode n;
  n.kind = ExprNode::Kind::Apply;
  n.op = op;
  n.args = std::move(args);
  n.pos = pos;
  for (const Expr& a : n.args) n.depth = std::max(n.depth, a ? a->depth + 1 : 1);
  return make(std::move(n));
}

Expr vector(std::vector<Expr> elements, int pos) {
  ExprNode n;
  n.kind = ExprNode::Kind::Vector;
  n.args = std::move(elements);
  n.pos = pos;
  for (const Expr& a : n.args) n.depth = std::max(n.depth, a->depth + 1);
  return make(std::move(n));
}

Expr vector_call(std::string function, std::vector<Expr> args, int pos) {
  ExprNode n;
  n.kind = ExprNode::Kind::VectorCall;
  n.name = std::move(function);
  n.args = std::move(args);
  n.pos = pos;
  for (const Expr& a : n.args) n.depth = std::max(n.depth, a->depth + 1);
  return make(std::move(n));
}

Expr rewrite_leaves(const Expr& e, const std::function<Expr(const ExprNode&)>& replace) {
  if (e->args.empty()) {
    Expr r = replace(*e);
    return r ? r : e;
  }
  std::vector<Expr> args;
  bool changed = false;
  for (const Expr& a : e->args) {
    args.push_back(rewrite_leaves(a, replace));
    changed = changed || args.back() != a;
  }
  if (!changed) return e;
  ExprNode n = *e;
  n.args = std::move(args);
  n.depth = 1;
  for (const Expr& a : n.args) n.depth = std::max(n.depth, a->depth + 1);
  return make(std::move(n));
}

int vector_function_arity(const std::string& name) {
  if (name == "norm" || name == "sq_norm") return 1;
  if (name == "dot") return 2;
  return 0;
}

std::optional<double> named_constant(const std::string& name) {
  if (name == "pi") return 3.141592653589793238462643383279502884;
  if (name == "e") return 2.718281828459045235360287471352662498;
  return std::nullopt;
}

std::string to_string(const Expr& e) {
  std::ostringstream os;
  switch (e->kind) {
    case ExprNode::Kind::Number: {
      os.precision(17);
      os << e->number;
      break;
    }
    case ExprNode::Kind::Symbol:
      os << e->name;
      break;
    case ExprNode::Kind::Var:
      if (!e->agent.empty()) os << e->agent << '.';
      os << e->name << '[' << e->stage.to_string() << ']';
      break;
    case ExprNode::Kind::StageIndex:
      os << 't';
      break;
    case ExprNode::Kind::Horizon:
      os << 'T';
      break;
    case ExprNode::Kind::Vector:
    case ExprNode::Kind::VectorCall:
      os << (e->kind == ExprNode::Kind::Vector ? "[" : e->name + "(");
      for (size_t i = 0; i < e->args.size(); ++i) os << (i ? ", " : "") << to_string(e->args[i]);
      os << (e->kind == ExprNode::Kind::Vector ? "]" : ")");
      break;
    case ExprNode::Kind::Apply:
      if (e->op == Op::Neg) {
        os << "(-" << to_string(e->args[0]) << ')';
      } else if (info(e->op).is_function) {
        os << info(e->op).name << '(';
        for (size_t i = 0; i < e->args.size(); ++i) os << (i ? ", " : "") << to_string(e->args[i]);
        os << ')';
      } else {
        os << '(' << to_string(e->args[0]) << ' ' << info(e->op).name << ' '
           << to_string(e->args[1]) << ')';
      }
      break;
  }
  return os.str();
}

}  // namespace coordkit::problems
