#pragma once
// Stage-templated expressions: the one expression language shared by the C++ builder and the
// YAML loader. An Expr is an immutable tree; `compile()` instantiates it at every stage of a term
// into the hash-consed graph (graph.hpp) that is differentiated and flattened into a tape.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace coordkit::problems {

// Operators and functions of the language. Kept in one enum so that the AST, the graph and the
// tape speak the same vocabulary.
enum class Op : unsigned char {
  // leaves
  Const,
  Input,  // graph/tape only: an input slot (decision variable or weight)
  // arithmetic
  Add,
  Sub,
  Mul,
  Div,
  Pow,
  Neg,
  // smooth functions
  Exp,
  Log,
  Sqrt,
  Sin,
  Cos,
  Tan,
  Tanh,
  Atan,
  Atan2,
  Sinh,
  Cosh,
  Sq,
  // non-smooth functions (flagged by `coordkit check`)
  Hypot,  // at (0, 0)
  Abs,
  Min,
  Max,
  // derivative helpers (graph/tape only): sign(a), and 1 if a <= b else 0
  Sign,
  Le,
  // gate(c, v) = 0 if c == 0, else c v: a branch factor c (piecewise constant) times a
  // derivative v, zero on a branch whose derivative is exactly zero even where v is not finite
  // (max(x, 0)^p with 1 < p < 2 at x <= 0: 0 * inf in the chain rule).
  Gate,
};

const char* to_string(Op op);
int arity(Op op);
bool is_nonsmooth(Op op);
// Looks a function name of the language up ("exp", "atan2", ...); false when there is none.
bool function_from_name(const std::string& name, Op& op);

// How a variable reference picks its stage: relative to the current stage t (`u[t-1]`, `u`),
// absolute (`u[1]`), or relative to the horizon (`z[T+1]`).
struct StageRef {
  enum class Base : unsigned char { Current, Absolute, Horizon };
  Base base = Base::Current;
  int offset = 0;
  // The stage this reference denotes at stage t of a game with horizon T.
  int resolve(int t, int horizon) const;
  std::string to_string() const;
};

class ExprNode;
using Expr = std::shared_ptr<const ExprNode>;

// One node of an expression tree. `pos` is the 0-based character offset of the node in its source
// text (-1 when the node was built in C++), used to put a caret under errors.
class ExprNode {
 public:
  enum class Kind : unsigned char {
    Number,
    Symbol,      // unqualified name without stage: a parameter or a variable of the current agent
    Var,         // variable reference: [agent.]name[stage]
    StageIndex,  // t
    Horizon,     // T
    Apply,       // an operator or function applied to args
    // Vectors (problem files): a literal [a, b, ...] and the vector functions norm, sq_norm and
    // dot. The loader expands them into scalar expressions (expand.hpp); compile() never sees
    // them.
    Vector,
    VectorCall,  // name: "norm", "sq_norm" or "dot"
  };
  Kind kind = Kind::Number;
  double number = 0.0;
  std::string agent;  // Var only; empty means "the agent in whose context the expression is"
  std::string name;   // Symbol / Var
  StageRef stage;     // Var only
  Op op = Op::Const;  // Apply only
  std::vector<Expr> args;
  int pos = -1;
  int depth = 1;  // levels of the tree from this node down (1 for a leaf)
};

// Leaf and node factories.
Expr number(double value, int pos = -1);
Expr symbol(std::string name, int pos = -1);
Expr var(std::string agent, std::string name, StageRef stage = {}, int pos = -1);
Expr stage_index(int pos = -1);
Expr horizon(int pos = -1);
Expr apply(Op op, std::vector<Expr> args, int pos = -1);
Expr vector(std::vector<Expr> elements, int pos = -1);
Expr vector_call(std::string function, std::vector<Expr> args, int pos = -1);
// The number of arguments of a vector function ("norm": 1, "dot": 2), 0 when there is none.
int vector_function_arity(const std::string& name);
// The named constants of the language: pi and e.
std::optional<double> named_constant(const std::string& name);

// Renders an expression back to the language (fully parenthesised where needed).
std::string to_string(const Expr& e);

// `e` with every leaf for which `replace` returns an expression replaced by it (nullptr keeps the
// leaf); subtrees without a replaced leaf are shared, not copied.
Expr rewrite_leaves(const Expr& e, const std::function<Expr(const ExprNode&)>& replace);

// Calls `visit` on every node of `e` (pre-order).
template <class F>
void for_each_node(const Expr& e, F&& visit) {
  std::vector<const ExprNode*> stack{e.get()};
  while (!stack.empty()) {
    const ExprNode* n = stack.back();
    stack.pop_back();
    visit(*n);
    for (const auto& a : n->args) stack.push_back(a.get());
  }
}

}  // namespace coordkit::problems
