#include <gtest/gtest.h>

#include "coordkit/problems/parse.hpp"

namespace cp = coordkit::problems;

TEST(Parse, PrecedenceFollowsMathematics) {
  EXPECT_EQ(cp::to_string(cp::parse_expression("1 + 2 * 3")), "(1 + (2 * 3))");
  EXPECT_EQ(cp::to_string(cp::parse_expression("-x^2")), "(-(x ^ 2))");
  EXPECT_EQ(cp::to_string(cp::parse_expression("2^3^2")), "(2 ^ (3 ^ 2))");
  EXPECT_EQ(cp::to_string(cp::parse_expression("a - b - c")), "((a - b) - c)");
  EXPECT_EQ(cp::to_string(cp::parse_expression("a / b * c")), "((a / b) * c)");
  EXPECT_EQ(cp::to_string(cp::parse_expression("2^-1")), "(2 ^ (-1))");
}

TEST(Parse, VariablesStagesAndFunctions) {
  EXPECT_EQ(cp::to_string(cp::parse_expression("a.u[t-1] + b.z[T+1] + u[2] + a.v")),
            "(((a.u[t-1] + b.z[T+1]) + u[2]) + a.v[t])");
  EXPECT_EQ(cp::to_string(cp::parse_expression("atan2(y, x) * exp(-t / T)")),
            "(atan2(y, x) * exp(((-t) / T)))");
  EXPECT_EQ(cp::to_string(cp::parse_expression("1.5e-3")), "0.0015");
}

TEST(Parse, Comparisons) {
  const auto c = cp::parse_comparison("a.x - b.x >= d");
  EXPECT_EQ(c.relation, cp::Relation::GreaterEqual);
  EXPECT_EQ(cp::to_string(c.rhs), "d");
  EXPECT_EQ(cp::parse_comparison("x <= 1").relation, cp::Relation::LessEqual);
  EXPECT_EQ(cp::parse_comparison("x == 1").relation, cp::Relation::Equal);
}

namespace {
int error_offset(const std::string& text, bool comparison = false) {
  try {
    if (comparison) {
      cp::parse_comparison(text);
    } else {
      cp::parse_expression(text);
    }
  } catch (const cp::ExprSyntaxError& e) {
    return e.offset();
  }
  return -1;
}
}  // namespace

TEST(Parse, SyntaxErrorsPointAtTheirColumn) {
  EXPECT_EQ(error_offset("1 + * 2"), 4);
  EXPECT_EQ(error_offset("(1 + 2"), 6);
  EXPECT_EQ(error_offset("foo(1)"), 0);       // unknown function
  EXPECT_EQ(error_offset("exp(1, 2)"), 0);    // arity
  EXPECT_EQ(error_offset("a.u[t*2]"), 5);     // stage syntax
  EXPECT_EQ(error_offset("x >= 1"), 2);       // comparison where none is allowed
  EXPECT_EQ(error_offset("x + 1", true), 5);  // comparison missing
  EXPECT_EQ(error_offset("x > 1", true), 2);  // single '>'
  EXPECT_EQ(error_offset("2 3"), 2);
}
