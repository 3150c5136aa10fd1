#include "vector_expansion.hpp"

#include <string>
#include <unordered_map>
#include <vector>

namespace coordkit::problems {

namespace {

// A subexpression's value: one scalar expression, or the components of a vector.
struct Value {
  std::vector<Expr> parts;
  bool is_vector = false;
};

class Expander {
 public:
  Expander(const Game& game, const std::unordered_map<std::string, int>& agents, int agent,
           const SourceLocation& where)
      : game_(game), agents_(agents), agent_(agent), where_(where) {}

  Expr scalar(const Expr& e) {
    if (!needs_expansion(e)) return e;
    Value v = expand(e);
    if (v.is_vector)
      fail(*e, "this is a vector of size " + std::to_string(v.parts.size()) +
                   ": a term, constraint or dynamics must be a number (norm(), sq_norm() or "
                   "dot() make one)");
    return v.parts[0];
  }

 private:
  [[noreturn]] void fail(const ExprNode& n, const std::string& msg) const {
    throw InputError(where_, n.pos, msg);
  }

  const AgentSpec* agent_of(const std::string& name) const {
    if (name.empty()) return agent_ >= 0 ? &game_.agents[static_cast<size_t>(agent_)] : nullptr;
    const auto it = agents_.find(name);
    return it == agents_.end() ? nullptr : &game_.agents[static_cast<size_t>(it->second)];
  }
  const VectorSpec* vector_of(const ExprNode& n) const {
    if (n.kind != ExprNode::Kind::Var && n.kind != ExprNode::Kind::Symbol) return nullptr;
    const AgentSpec* a = agent_of(n.kind == ExprNode::Kind::Var ? n.agent : "");
    return a ? a->find_vector(n.name) : nullptr;
  }
  bool needs_expansion(const Expr& e) const {
    bool found = false;
    for_each_node(e, [&](const ExprNode& n) {
      found = found || n.kind == ExprNode::Kind::Vector || n.kind == ExprNode::Kind::VectorCall ||
              vector_of(n) != nullptr;
    });
    return found;
  }

  Expr as_scalar(const Value& v, const ExprNode& at, const std::string& role) const {
    if (v.is_vector)
      fail(at, role + " is a vector of size " + std::to_string(v.parts.size()) +
                   ": expected a number here");
    return v.parts[0];
  }
  static Value scalar_value(Expr e) { return {{std::move(e)}, false}; }

  // A balanced sum: a vector of 10^5 components must not make a chain 10^5 deep (the passes
  // after this one recurse).
  static Expr sum_of(std::vector<Expr> parts, int pos) {
    while (parts.size() > 1) {
      std::vector<Expr> next;
      for (size_t k = 0; k + 1 < parts.size(); k += 2)
        next.push_back(apply(Op::Add, {parts[k], parts[k + 1]}, pos));
      if (parts.size() % 2) next.push_back(parts.back());
      parts.swap(next);
    }
    return parts[0];
  }

  Value expand(const Expr& e) {
    const ExprNode& n = *e;
    if (const VectorSpec* vs = vector_of(n)) {
      Value v{{}, true};
      for (const std::string& c : vs->components)
        v.parts.push_back(n.kind == ExprNode::Kind::Var ? var(n.agent, c, n.stage, n.pos)
                                                        : symbol(c, n.pos));
      return v;
    }
    switch (n.kind) {
      case ExprNode::Kind::Vector: {
        Value v{{}, true};
        for (const Expr& a : n.args) v.parts.push_back(as_scalar(expand(a), *a, "an element"));
        return v;
      }
      case ExprNode::Kind::VectorCall:
        return scalar_value(vector_function(n));
      case ExprNode::Kind::Apply:
        return operation(n);
      default:
        return scalar_value(e);
    }
  }

  Expr vector_function(const ExprNode& n) {
    std::vector<Value> args;
    for (const Expr& a : n.args) {
      args.push_back(expand(a));
      if (!args.back().is_vector)
        fail(*a, n.name +
                     "() takes vectors: this argument is a number (write [x, y] or a "
                     "vector variable)");
    }
    if (n.name == "dot") {
      if (args[0].parts.size() != args[1].parts.size())
        fail(n, "dot() of vectors of sizes " + std::to_string(args[0].parts.size()) + " and " +
                    std::to_string(args[1].parts.size()));
      std::vector<Expr> products;
      for (size_t k = 0; k < args[0].parts.size(); ++k)
        products.push_back(apply(Op::Mul, {args[0].parts[k], args[1].parts[k]}, n.pos));
      return sum_of(std::move(products), n.pos);
    }
    std::vector<Expr> squares;
    for (const Expr& p : args[0].parts) squares.push_back(apply(Op::Sq, {p}, n.pos));
    Expr s = sum_of(std::move(squares), n.pos);
    return n.name == "norm" ? apply(Op::Sqrt, {s}, n.pos) : s;
  }

  Value operation(const ExprNode& n) {
    std::vector<Value> args;
    bool any_vector = false;
    for (const Expr& a : n.args) {
      args.push_back(expand(a));
      any_vector = any_vector || args.back().is_vector;
    }
    if (!any_vector) {
      std::vector<Expr> parts;
      for (auto& a : args) parts.push_back(a.parts[0]);
      return scalar_value(apply(n.op, std::move(parts), n.pos));
    }
    const std::string op = to_string(n.op);
    auto elementwise = [&](auto combine) {
      Value out{{}, true};
      const Value* vec = args[0].is_vector ? &args[0] : &args[1];
      for (size_t k = 0; k < vec->parts.size(); ++k) out.parts.push_back(combine(k));
      return out;
    };
    auto part = [&](const Value& v, size_t k) { return v.is_vector ? v.parts[k] : v.parts[0]; };
    switch (n.op) {
      case Op::Neg:
        return elementwise([&](size_t k) { return apply(Op::Neg, {args[0].parts[k]}, n.pos); });
      case Op::Add:
      case Op::Sub:
        if (!args[0].is_vector || !args[1].is_vector)
          fail(n, "'" + op + "' of a vector and a number: both sides must be vectors");
        if (args[0].parts.size() != args[1].parts.size())
          fail(n, "'" + op + "' of vectors of sizes " + std::to_string(args[0].parts.size()) +
                      " and " + std::to_string(args[1].parts.size()));
        return elementwise([&](size_t k) {
          return apply(n.op, {args[0].parts[k], args[1].parts[k]}, n.pos);
        });
      case Op::Mul:
        if (args[0].is_vector && args[1].is_vector)
          fail(n, "'*' of two vectors: use dot(u, v) for the inner product");
        return elementwise([&](size_t k) {
          return apply(Op::Mul, {part(args[0], k), part(args[1], k)}, n.pos);
        });
      case Op::Div:
        if (args[1].is_vector) fail(n, "division by a vector");
        return elementwise([&](size_t k) {
          return apply(Op::Div, {args[0].parts[k], args[1].parts[0]}, n.pos);
        });
      default:
        fail(n, op + "() of a vector: it takes numbers (norm(), sq_norm() or dot() make one)");
    }
  }

  const Game& game_;
  const std::unordered_map<std::string, int>& agents_;  // by name
  int agent_;
  const SourceLocation& where_;
};

}  // namespace

Game expand_vectors(const Game& game) {
  Game out = game;
  std::unordered_map<std::string, int> agents;
  for (size_t a = 0; a < game.agents.size(); ++a) agents[game.agents[a].name] = static_cast<int>(a);
  for_each_expression(out, [&](Expr& e, int agent, const SourceLocation& where) {
    e = Expander(game, agents, agent, where).scalar(e);
  });
  return out;
}

}  // namespace coordkit::problems
