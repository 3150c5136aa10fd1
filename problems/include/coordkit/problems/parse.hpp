#pragma once
// Parser of the expression language (docs/problem-format.md, "Expressions").
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "coordkit/problems/expr.hpp"

namespace coordkit::problems {

// A syntax error at character offset `offset` of the parsed text.
class ExprSyntaxError : public std::runtime_error {
 public:
  ExprSyntaxError(int offset, const std::string& message)
      : std::runtime_error(message), offset_(offset) {}
  int offset() const { return offset_; }

 private:
  int offset_;
};

enum class Relation { GreaterEqual, LessEqual, Equal };
const char* to_string(Relation r);

struct Comparison {
  Expr lhs;
  Relation relation = Relation::Equal;
  Expr rhs;
};

// Parses one expression; a comparison operator in it is an error.
Expr parse_expression(std::string_view text);
// Parses `lhs >= rhs`, `lhs <= rhs` or `lhs == rhs`.
Comparison parse_comparison(std::string_view text);

// The value of an expression of numbers, T (`horizon`), the language's named constants and the
// names that `lookup` knows (nullopt for any other). Throws ExprSyntaxError at the offending node
// for an unknown name or a node that is no number (a variable, a vector).
double evaluate_named(const Expr& e,
                      const std::function<std::optional<double>(const std::string&)>& lookup,
                      int horizon);

}  // namespace coordkit::problems
