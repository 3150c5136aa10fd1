#include "coordkit/problems/parse.hpp"

#include <cctype>
#include <charconv>
#include <cstdlib>

#include "op_eval.hpp"

namespace coordkit::problems {

const char* to_string(Relation r) {
  switch (r) {
    case Relation::GreaterEqual:
      return ">=";
    case Relation::LessEqual:
      return "<=";
    case Relation::Equal:
      return "==";
  }
  return "?";
}

namespace {

// Recursive-descent parser. Precedence, loosest first: comparison, + -, * /, unary minus, ^.
// `^` is right-associative and binds tighter than unary minus, so -x^2 is -(x^2).
class Parser {
 public:
  explicit Parser(std::string_view text) : s_(text) {}

  Expr expression_only() {
    Expr e = sum();
    skip_space();
    if (at_relation()) fail("a comparison (>=, <=, ==) is not allowed here");
    expect_end();
    return e;
  }

  Comparison comparison() {
    Comparison c;
    c.lhs = sum();
    skip_space();
    if (!at_relation()) fail("expected a comparison operator (>=, <= or ==)");
    const char a = s_[i_];
    c.relation = a == '>'   ? Relation::GreaterEqual
                 : a == '<' ? Relation::LessEqual
                            : Relation::Equal;
    i_ += 2;
    c.rhs = sum();
    skip_space();
    if (at_relation()) fail("only one comparison operator is allowed");
    expect_end();
    return c;
  }

 private:
  // A character for a message: itself when printable, else its code (a NUL byte printed raw
  // cut the message short).
  static std::string shown(char c) {
    if (std::isprint(static_cast<unsigned char>(c))) return "'" + std::string(1, c) + "'";
    return "byte " + std::to_string(static_cast<unsigned char>(c));
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw ExprSyntaxError(static_cast<int>(i_), what);
  }
  int recursion_ = 0;
  [[noreturn]] void fail_at(size_t pos, const std::string& what) const {
    throw ExprSyntaxError(static_cast<int>(pos), what);
  }

  void skip_space() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool peek(char c) {
    skip_space();
    return i_ < s_.size() && s_[i_] == c;
  }
  bool accept(char c) {
    if (!peek(c)) return false;
    ++i_;
    return true;
  }
  bool at_relation() const {
    if (i_ + 1 >= s_.size()) return false;
    const char a = s_[i_], b = s_[i_ + 1];
    return b == '=' && (a == '>' || a == '<' || a == '=');
  }
  void expect_end() {
    skip_space();
    if (i_ < s_.size()) {
      if (s_[i_] == '>' || s_[i_] == '<' || s_[i_] == '=')
        fail("expected '>=', '<=' or '==' (a single " + shown(s_[i_]) + " is not an operator)");
      fail("unexpected " + shown(s_[i_]) + ": expected an operator or the end");
    }
  }

  // Up to kLongSum terms a sum is the usual left-leaning chain; a longer one is built as a
  // balanced tree of (negated) terms, so that its depth grows as log2 of its length.
  static constexpr size_t kLongSum = 256;

  Expr sum() {
    const size_t start = i_;
    std::vector<Expr> terms{product()};
    std::vector<std::pair<bool, int>> ops;  // (minus, position) before each further term
    for (;;) {
      skip_space();
      const size_t pos = i_;
      if (accept('+')) {
        ops.emplace_back(false, static_cast<int>(pos));
      } else if (peek('-')) {
        ++i_;
        ops.emplace_back(true, static_cast<int>(pos));
      } else {
        break;
      }
      terms.push_back(product());
    }
    Expr e;
    if (terms.size() <= kLongSum) {
      e = left_chain(terms, ops, Op::Add, Op::Sub);
    } else {
      for (size_t k = 1; k < terms.size(); ++k)
        if (ops[k - 1].first) terms[k] = apply(Op::Neg, {terms[k]}, ops[k - 1].second);
      e = balanced(Op::Add, std::move(terms));
    }
    check_depth(e, start);
    return e;
  }

  // The operands as the usual left-leaning chain: before operand k + 1, `inverse` (- or /) where
  // ops[k] says so, else `plain` (+ or *), at the operator's position.
  Expr left_chain(const std::vector<Expr>& operands, const std::vector<std::pair<bool, int>>& ops,
                  Op plain, Op inverse) {
    Expr e = operands[0];
    for (size_t k = 1; k < operands.size(); ++k)
      e = apply(ops[k - 1].first ? inverse : plain, {e, operands[k]}, ops[k - 1].second);
    return e;
  }

  // op over the operands as a balanced binary tree (depth log2 of their number).
  Expr balanced(Op op, std::vector<Expr> operands) {
    while (operands.size() > 1) {
      std::vector<Expr> next;
      for (size_t k = 0; k + 1 < operands.size(); k += 2)
        next.push_back(apply(op, {operands[k], operands[k + 1]}, operands[k + 1]->pos));
      if (operands.size() % 2) next.push_back(operands.back());
      operands.swap(next);
    }
    return operands[0];
  }

  // Up to kLongSum factors a product is the usual left-leaning chain of * and /; a longer one is
  // (balanced product of the factors multiplied) / (balanced product of those divided by), so
  // that its depth grows as log2 of its length. Its second derivatives cost about 50 graph nodes
  // per factor (sums: a few per term), hence a limit on factors: 10^4 compile in seconds.
  static constexpr size_t kMaxFactors = 10000;
  Expr product() {
    const size_t start = i_;
    std::vector<Expr> factors{unary()};
    std::vector<std::pair<bool, int>> ops;  // (divide, position) before each further factor
    for (;;) {
      skip_space();
      const size_t pos = i_;
      if (accept('*')) {
        ops.emplace_back(false, static_cast<int>(pos));
      } else if (accept('/')) {
        ops.emplace_back(true, static_cast<int>(pos));
      } else {
        break;
      }
      factors.push_back(unary());
      if (factors.size() > kMaxFactors)
        fail_at(start,
                "a product of more than " + std::to_string(kMaxFactors) + " factors: split it");
    }
    Expr e;
    if (factors.size() <= kLongSum) {
      e = left_chain(factors, ops, Op::Mul, Op::Div);
    } else {
      std::vector<Expr> multiplied{factors[0]}, divided;
      int first_division = -1;
      for (size_t k = 1; k < factors.size(); ++k) {
        (ops[k - 1].first ? divided : multiplied).push_back(factors[k]);
        if (ops[k - 1].first && first_division < 0) first_division = ops[k - 1].second;
      }
      e = balanced(Op::Mul, std::move(multiplied));
      if (!divided.empty())
        e = apply(Op::Div, {e, balanced(Op::Mul, std::move(divided))}, first_division);
    }
    check_depth(e, start);
    return e;
  }

  // Later passes over the tree recurse: a tree deeper than kMaxDepth is an error here, not a
  // stack overflow there.
  static constexpr int kMaxDepth = 400;
  static constexpr int kMaxStage = 1000000000;  // t + offset stays an int
  void check_depth(const Expr& e, size_t start) const {
    if (e->depth > kMaxDepth)
      fail_at(start, "the expression is nested more than " + std::to_string(kMaxDepth) +
                         " levels deep (parentheses, signs or powers): split it");
  }

  Expr unary() {
    // The parser recurses once per level of parentheses, signs and powers.
    struct Level {
      int& depth;
      explicit Level(int& d) : depth(++d) {}
      ~Level() { --depth; }
    } level(recursion_);
    if (recursion_ > kMaxDepth)
      fail("the expression is nested more than " + std::to_string(kMaxDepth) +
           " levels deep (parentheses, signs or powers): split it");
    skip_space();
    const size_t pos = i_;
    if (accept('-')) return apply(Op::Neg, {unary()}, static_cast<int>(pos));
    if (accept('+')) return unary();
    return power();
  }

  Expr power() {
    Expr base = primary();
    skip_space();
    const size_t pos = i_;
    if (accept('^')) return apply(Op::Pow, {base, unary()}, static_cast<int>(pos));
    return base;
  }

  static bool ident_start(char c) {
    return std::isalpha(static_cast<unsigned char>(c)) || c == '_';
  }
  static bool ident_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

  std::string identifier() {
    const size_t start = i_;
    while (i_ < s_.size() && ident_char(s_[i_])) ++i_;
    return std::string(s_.substr(start, i_ - start));
  }

  int integer() {
    skip_space();
    const size_t start = i_;
    while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    if (start == i_) fail("expected an integer");
    // from_chars leaves the value at 0 when it does not fit: a[t+99999999999] was read as a[t].
    int value = 0;
    const auto [end, ec] = std::from_chars(s_.data() + start, s_.data() + i_, value);
    if (ec != std::errc() || value > kMaxStage)
      fail_at(start, "a stage offset of " + std::string(s_.substr(start, i_ - start)) +
                         ": at most " + std::to_string(kMaxStage));
    return value;
  }

  // [t], [t-1], [t+2], [3], [T], [T+1]
  StageRef stage_ref() {
    StageRef ref;
    skip_space();
    if (i_ < s_.size() && (s_[i_] == 't' || s_[i_] == 'T') &&
        (i_ + 1 >= s_.size() || !ident_char(s_[i_ + 1]))) {
      ref.base = s_[i_] == 't' ? StageRef::Base::Current : StageRef::Base::Horizon;
      ++i_;
      if (accept('+')) {
        ref.offset = integer();
      } else if (accept('-')) {
        ref.offset = -integer();
      }
    } else if (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) {
      ref.base = StageRef::Base::Absolute;
      ref.offset = integer();
    } else {
      fail("expected a stage: t, t+k, t-k, T, T+k, T-k or a number");
    }
    if (!accept(']')) fail("expected ']' to close the stage index");
    return ref;
  }

  // The arguments of a call, from its '(' to its ')'.
  std::vector<Expr> arguments(const std::string& function) {
    ++i_;
    std::vector<Expr> args;
    if (!peek(')')) {
      do {
        args.push_back(sum());
      } while (accept(','));
    }
    if (!accept(')')) fail("expected ',' or ')' in the arguments of " + function + "()");
    return args;
  }

  Expr primary() {
    skip_space();
    const size_t pos = i_;
    const int ipos = static_cast<int>(pos);
    if (i_ >= s_.size()) fail("expected a number, a name or '(' but the expression ended");
    const char c = s_[i_];
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      // strtod needs a terminated string: copy only the characters a number can have (copying
      // the rest of the text for every number made long expressions quadratic).
      size_t span = i_;
      while (span < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[span])) ||
                                  s_[span] == '.' || s_[span] == '+' || s_[span] == '-'))
        ++span;
      char* end = nullptr;
      const std::string copy(s_.substr(i_, span - i_));
      const double v = std::strtod(copy.c_str(), &end);
      const size_t used = static_cast<size_t>(end - copy.c_str());
      if (used == 0) fail("malformed number");
      i_ += used;
      return number(v, ipos);
    }
    if (accept('(')) {
      Expr e = sum();
      if (!accept(')')) fail("expected ')'");
      return e;
    }
    if (accept('[')) {  // a vector literal [a, b, ...]
      std::vector<Expr> elements;
      do {
        elements.push_back(sum());
      } while (accept(','));
      if (!accept(']')) fail("expected ',' or ']' in the vector");
      return vector(std::move(elements), ipos);
    }
    if (!ident_start(c)) fail("unexpected " + shown(c) + ": expected a number, a name or '('");
    std::string name = identifier();
    if (peek('(') && vector_function_arity(name) > 0) {
      std::vector<Expr> args = arguments(name);
      const int n = vector_function_arity(name);
      if (static_cast<int>(args.size()) != n)
        fail_at(pos, name + "() takes " + std::to_string(n) + " vector" + (n == 1 ? "" : "s") +
                         ", got " + std::to_string(args.size()) + " arguments");
      return vector_call(std::move(name), std::move(args), ipos);
    }
    if (peek('(')) {
      Op op;
      if (!function_from_name(name, op)) fail_at(pos, "unknown function '" + name + "'");
      std::vector<Expr> args = arguments(name);
      if (static_cast<int>(args.size()) != arity(op))
        fail_at(pos, name + "() takes " + std::to_string(arity(op)) + " argument" +
                         (arity(op) == 1 ? "" : "s") + ", got " + std::to_string(args.size()));
      return apply(op, std::move(args), ipos);
    }
    std::string agent;
    if (i_ < s_.size() && s_[i_] == '.') {
      ++i_;
      if (i_ >= s_.size() || !ident_start(s_[i_])) fail("expected a variable name after '.'");
      agent = std::move(name);
      name = identifier();
    }
    if (agent.empty() && (name == "t" || name == "T")) {
      if (peek('[')) fail("the stage index " + name + " cannot be indexed");
      return name == "t" ? stage_index(ipos) : horizon(ipos);
    }
    if (accept('[')) return var(std::move(agent), std::move(name), stage_ref(), ipos);
    if (!agent.empty()) return var(std::move(agent), std::move(name), StageRef{}, ipos);
    return symbol(std::move(name), ipos);
  }

  std::string_view s_;
  size_t i_ = 0;
};

}  // namespace

Expr parse_expression(std::string_view text) { return Parser(text).expression_only(); }
Comparison parse_comparison(std::string_view text) { return Parser(text).comparison(); }

double evaluate_named(const Expr& e,
                      const std::function<std::optional<double>(const std::string&)>& lookup,
                      int horizon) {
  switch (e->kind) {
    case ExprNode::Kind::Number:
      return e->number;
    case ExprNode::Kind::Horizon:
      return horizon;
    case ExprNode::Kind::Symbol: {
      if (const auto v = lookup(e->name)) return *v;
      if (const auto k = named_constant(e->name)) return *k;
      throw ExprSyntaxError(e->pos < 0 ? 0 : e->pos, "unknown name '" + e->name + "'");
    }
    case ExprNode::Kind::Apply: {
      const double a = evaluate_named(e->args[0], lookup, horizon);
      const double b = e->args.size() > 1 ? evaluate_named(e->args[1], lookup, horizon) : 0.0;
      return detail::eval_op(e->op, a, b);
    }
    default:
      throw ExprSyntaxError(e->pos < 0 ? 0 : e->pos, "expected an expression of numbers and names");
  }
}

}  // namespace coordkit::problems
