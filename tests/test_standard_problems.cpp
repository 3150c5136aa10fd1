// Standard complementarity and generalized Nash test problems in data/, solved from random
// starts through the game -> MCP layer and compared with their known solutions.
#include <gtest/gtest.h>

#include <cmath>

#include "coordkit/interval/analysis.hpp"
#include "test_support.hpp"

namespace ci = coordkit::interval;

namespace {

ci::Analysis solve(const char* file) {
  const auto g = coordkit::test::compile_data(file);
  ci::AnalysisSettings s;
  const auto game = coordkit::problems::load_game(coordkit::test::data_path(file));
  s.multistart.starts = game.analysis.starts.value_or(50);
  if (game.analysis.multiplier_scale)
    s.multistart.distribution.multiplier_scale = *game.analysis.multiplier_scale;
  return ci::run_analysis(g, s);
}

bool found(const ci::Analysis& a, const Eigen::VectorXd& x) {
  for (const auto& s : a.multistart.solutions) {
    if ((s.z.head(x.size()) - x).lpNorm<Eigen::Infinity>() < 1e-8) {
      EXPECT_LE(s.solve.natural_residual, 1e-9);
      return true;
    }
  }
  return false;
}

}  // namespace

TEST(StandardProblems, KojimaShindoBothSolutions) {
  const auto a = solve("mcp/kojima_shindo.yaml");
  EXPECT_TRUE(found(a, Eigen::Vector4d(1, 0, 3, 0)));
  EXPECT_TRUE(found(a, Eigen::Vector4d(std::sqrt(6.0) / 2, 0, 0, 0.5)));
  EXPECT_EQ(a.multistart.solutions.size(), 2u);
}

TEST(StandardProblems, Josephy) {
  const auto a = solve("mcp/josephy.yaml");
  EXPECT_TRUE(found(a, Eigen::Vector4d(std::sqrt(6.0) / 2, 0, 0, 0.5)));
  EXPECT_EQ(a.multistart.solutions.size(), 1u);
}

TEST(StandardProblems, BoxConstrainedLcpWithBothBoundsActive) {
  // By hand: c = 0 at its lower bound (F3 > 0), a = 2 at its upper bound (F1 = -2.25 < 0),
  // b = 1/4 strictly inside (F2 = 4b - 1 = 0).
  const auto a = solve("mcp/box_lcp.yaml");
  EXPECT_TRUE(found(a, Eigen::Vector3d(2, 0.25, 0)));
  ASSERT_EQ(a.multistart.solutions.size(), 1u);
  EXPECT_NEAR(a.multistart.solutions[0].team_cost, -12.125, 1e-12);
  EXPECT_EQ(a.classified[0].active.bounds_strong.size(), 2u);
}

TEST(StandardProblems, HarkerVariationalEquilibrium) {
  const auto a = solve("gnep/harker.yaml");
  EXPECT_TRUE(found(a, Eigen::Vector2d(5, 9)));
  for (const auto& s : a.multistart.solutions) {
    // The capacity constraint is slack there (14 < 15): its multiplier is 0.
    if ((s.z.head(2) - Eigen::Vector2d(5, 9)).norm() < 1e-8) {
      EXPECT_NEAR(s.z(2), 0.0, 1e-9);
    }
  }
}
