// Standard complementarity and generalized Nash test problems in data/, solved from random
// starts through the game -> MCP layer and compared with their known solutions.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>

#include "coordkit/interval/analysis.hpp"
#include "coordkit/interval/settings.hpp"
#include "coordkit/problems/loader.hpp"
#include "coordkit/solvers/game_mcp.hpp"
#include "coordkit/solvers/model_mcp.hpp"
#include "test_support.hpp"

namespace ci = coordkit::interval;
namespace cp = coordkit::problems;
namespace cs = coordkit::solvers;

namespace {

ci::Analysis solve(const char* file) {
  const auto g = coordkit::test::compile_data(file);
  ci::AnalysisSettings s;
  const auto game = coordkit::problems::load_game(coordkit::test::data_path(file));
  ci::RunSettings from_file;
  from_file.analysis.multistart.starts = 50;
  ci::apply_file_settings(game.analysis, from_file);
  s.multistart.starts = from_file.analysis.multistart.starts;
  s.multistart.distribution.multiplier_scale =
      from_file.analysis.multistart.distribution.multiplier_scale;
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

// Every standard problem of data/mcp and data/gnep from the standard start its file gives
// (`start:`): solved to a natural residual <= 1e-9 and, where the file lists known solutions,
// at one of them.
class StandardStart : public ::testing::TestWithParam<const char*> {};

TEST_P(StandardStart, SolvesFromTheFilesStartToTheKnownSolution) {
  const std::string file = coordkit::test::data_path(GetParam());
  std::unique_ptr<coordkit::problems::CompiledMcpModel> model;
  std::unique_ptr<coordkit::problems::CompiledGame> game;
  std::unique_ptr<cs::Mcp> mcp;
  std::optional<cp::NamedPoint> start;
  std::vector<cp::NamedPoint> known;
  double tolerance = 1e-6;
  if (cp::problem_kind(file) == "mcp") {
    const auto m = cp::load_mcp(file);
    model = std::make_unique<cp::CompiledMcpModel>(cp::compile(m));
    mcp = std::make_unique<cs::ModelMcp>(*model);
    start = m.start;
    known = m.solutions;
  } else {
    const auto g = cp::load_game(file);
    game = std::make_unique<cp::CompiledGame>(cp::compile(g));
    mcp = std::make_unique<cs::GameMcp>(*game);
    start = g.start;
    known = g.solutions;
    tolerance = ci::file_settings(g).solution_tolerance;
  }
  ASSERT_TRUE(start.has_value()) << "no start: in " << file;
  const auto labels = mcp->component_labels();
  const auto z0 = start->over(labels, std::vector<double>(labels.size(), 0.0));
  const auto r = cs::solve_semismooth_newton(
      *mcp, Eigen::Map<const Eigen::VectorXd>(z0.data(), static_cast<long>(z0.size())), {});
  ASSERT_EQ(r.status, cs::SolveStatus::Solved) << r.message;
  EXPECT_LE(r.natural_residual, 1e-9);
  // The residual recomputed here, not taken from the solver.
  Eigen::VectorXd F(mcp->dimension()), res(mcp->dimension());
  mcp->evaluate(r.z, F);
  cs::natural_residual(r.z, F, mcp->lower(), mcp->upper(), res);
  EXPECT_LE(res.lpNorm<Eigen::Infinity>(), 1e-9);
  if (known.empty()) return;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& k : known) {
    const auto v = k.over(labels, std::vector<double>(labels.size(), std::nan("")));
    double d = 0;
    for (size_t i = 0; i < v.size(); ++i)
      if (!std::isnan(v[i]))
        d = std::max(d, std::abs(r.z(static_cast<long>(i)) - v[i]) / std::max(1.0, std::abs(v[i])));
    best = std::min(best, d);
  }
  EXPECT_LE(best, tolerance) << "the standard start reached no known solution";
}

INSTANTIATE_TEST_SUITE_P(Data, StandardStart,
                         ::testing::Values("mcp/kojima_shindo_mcp.yaml", "mcp/kojima_shindo.yaml",
                                           "mcp/josephy.yaml", "mcp/box_lcp.yaml",
                                           "mcp/mathiesen.yaml", "gnep/harker.yaml",
                                           "gnep/river_basin.yaml", "gnep/nash_cournot.yaml",
                                           "mcp/hs071.yaml"));

TEST(StandardProblems, NashCournotFromOutputsOnTheirBound) {
  // At q = 0 the costs' second derivatives are infinite (q^(2.2/1.2) and q^(2.1/1.1)): the
  // solver starts a hair inside the bounds and reaches the equilibrium.
  const auto g = coordkit::test::compile_data("gnep/nash_cournot.yaml");
  cs::GameMcp mcp(g);
  const auto r = cs::solve_semismooth_newton(mcp, Eigen::VectorXd::Zero(5), {});
  ASSERT_EQ(r.status, cs::SolveStatus::Solved) << r.message;
  const Eigen::Matrix<double, 5, 1> q(36.933, 41.818, 43.707, 42.659, 39.179);
  EXPECT_LT((r.z - q).lpNorm<Eigen::Infinity>(), 1e-3);
  EXPECT_LE(r.natural_residual, 1e-9);
}

TEST(StandardProblems, NashCournotWithMaxPowersFromRandomStarts) {
  // Costs max(q, 0)^p with 1 < p < 2: the flat branch's second derivative is 0, not 0 * inf, so
  // random starts (normal(0, 1), half of them clamped onto q = 0) converge: at least 95 %.
  const auto a = solve("gnep/nash_cournot_max.yaml");
  EXPECT_GE(a.multistart.converged, 190) << "of 200";
  ASSERT_EQ(a.multistart.solutions.size(), 1u);
  const Eigen::Matrix<double, 5, 1> q(36.933, 41.818, 43.707, 42.659, 39.179);
  EXPECT_LT((a.multistart.solutions[0].z - q).lpNorm<Eigen::Infinity>(), 1e-3);
}

TEST(StandardProblems, MathiesenSolutionsLieOnItsSegment) {
  // The solution set is {(t, 0, 0, 0) : 0 <= t <= 3}: every root found, from any start, is on it.
  const auto m = cp::load_mcp(coordkit::test::data_path("mcp/mathiesen.yaml"));
  const auto compiled = cp::compile(m);
  cs::McpSearchSettings s;
  s.starts = 100;
  s.scale = 2.0;
  const auto r = cs::search_mcp(compiled, s);
  EXPECT_GE(r.converged, 90);
  ASSERT_GE(r.solutions.size(), 5u);  // not isolated: many distinct points
  for (const auto& sol : r.solutions) {
    EXPECT_LE(sol.solve.natural_residual, 1e-9);
    EXPECT_GE(sol.z.minCoeff(), 0.0) << "a reported solution outside its bounds";
    EXPECT_LE(sol.z(0), 3.0 + 1e-9);
    EXPECT_LT(sol.z.tail(3).lpNorm<Eigen::Infinity>(), 1e-9);
  }
}

TEST(StandardProblems, RiverBasinVariationalEquilibrium) {
  // Krawczyk and Uryasev: x = (21.1448, 16.0279, 2.7260); the first pollution constraint binds
  // with a positive shared multiplier, the second is slack.
  const auto a = solve("gnep/river_basin.yaml");
  ASSERT_EQ(a.multistart.solutions.size(), 1u);
  const auto& z = a.multistart.solutions[0].z;
  EXPECT_NEAR(z(0), 21.1448, 1e-4);
  EXPECT_NEAR(z(1), 16.0279, 1e-4);
  EXPECT_NEAR(z(2), 2.7260, 1e-4);
  EXPECT_GT(z(3), 0.1);
  EXPECT_NEAR(z(4), 0.0, 1e-9);
  EXPECT_EQ(a.classified[0].active.strongly_active.size(), 1u);
}

TEST(StandardProblems, OneStageLabelsWithOrWithoutTheirStage) {
  // "p1.x" and "p1.x[1]" name the same variable of a one-stage game; other names are errors.
  const auto g = coordkit::test::compile_data("gnep/harker.yaml");
  const auto labels = cs::GameMcp(g).component_labels();
  ASSERT_EQ(labels.size(), 3u);
  EXPECT_EQ(labels[0], "p1.x");
  EXPECT_EQ(labels[2], "y.capacity");
  cp::NamedPoint p;
  p.names = {"p1.x[1]", "y.capacity"};
  p.values = {4, 0.5};
  p.where.resize(2, cp::SourceLocation::named("test"));
  EXPECT_EQ(p.over(labels, {0, 0, 0}), (std::vector<double>{4, 0, 0.5}));
  p.names[0] = "p3.x";
  EXPECT_THROW(p.over(labels, {0, 0, 0}), cp::InputError);
}
