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

// Hostile nesting is an error at its place, not a stack overflow (200 000 parentheses used to
// crash `check`); a long sum or product is fine: past 256 terms it is built as a balanced tree.
TEST(Parse, DeepNestingIsAnErrorAndLongSumsAreBalanced) {
  auto error_of = [](const std::string& text) -> std::string {
    try {
      cp::parse_expression(text);
    } catch (const cp::ExprSyntaxError& e) {
      return e.what();
    }
    return "";
  };
  const std::string parens = std::string(100000, '(') + "x" + std::string(100000, ')');
  EXPECT_NE(error_of(parens).find("nested more than 400 levels"), std::string::npos);
  EXPECT_NE(error_of(std::string(100000, '-') + "x").find("nested more than 400"),
            std::string::npos);
  // A long product is (balanced product of the factors multiplied) / (that of the divisors).
  std::string product = "x1";
  for (int k = 2; k <= 10000; ++k) product += (k % 4 ? " * x" : " / x") + std::to_string(k);
  const cp::Expr p = cp::parse_expression(product);
  EXPECT_LE(p->depth, 16);
  int factors = 0, divisions = 0;
  cp::for_each_node(p, [&](const cp::ExprNode& n) {
    factors += n.kind == cp::ExprNode::Kind::Symbol;
    divisions += n.kind == cp::ExprNode::Kind::Apply && n.op == cp::Op::Div;
  });
  EXPECT_EQ(factors, 10000);
  EXPECT_EQ(divisions, 1);
  ASSERT_EQ(p->op, cp::Op::Div);
  EXPECT_EQ(cp::to_string(cp::parse_expression("a * b / c * d")), "(((a * b) / c) * d)");
  // Beyond 10^4 factors: an error at the product (its second derivatives would take minutes).
  EXPECT_NE(error_of("y + " + product + " * x").find("a product of more than 10000 factors"),
            std::string::npos);
  // 300 levels parse.
  EXPECT_EQ(error_of(std::string(300, '(') + "x" + std::string(300, ')')), "");
  std::string sum = "x1";
  for (int k = 2; k <= 100000; ++k) sum += (k % 3 ? " + x" : " - x") + std::to_string(k);
  const cp::Expr e = cp::parse_expression(sum);
  EXPECT_LE(e->depth, 20);  // log2(100 000) + a negation and a leaf
  // Short sums keep their left-leaning chain (the same rounding as before).
  EXPECT_EQ(cp::to_string(cp::parse_expression("a + b - c + d")), "(((a + b) - c) + d)");
  int terms = 0, negated = 0;
  cp::for_each_node(e, [&](const cp::ExprNode& n) {
    terms += n.kind == cp::ExprNode::Kind::Symbol;
    negated += n.kind == cp::ExprNode::Kind::Apply && n.op == cp::Op::Neg;
  });
  EXPECT_EQ(terms, 100000);
  EXPECT_EQ(negated, 33333);  // the terms k with k % 3 == 0
}
