// Standard complementarity and generalized Nash test problems in data/, solved from random
// starts through the game -> MCP layer and compared with their known solutions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <ostream>

#include "coordkit/interval/analysis.hpp"
#include "coordkit/interval/settings.hpp"
#include "coordkit/problems/loader.hpp"
#include "coordkit/solvers/game_mcp.hpp"
#include "coordkit/solvers/model_mcp.hpp"
#include "coordkit/solvers/multistart.hpp"
#include "coordkit/solvers/problem_file.hpp"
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

// Every standard problem of data/mcp and data/gnep (every file there) from every standard start
// its file gives (`start:` / `starts:`), solved as `coordkit solve` solves a given start
// (RestartingSolver: the restarts and the homotopy fallback): natural residual <= 1e-9,
// recomputed here, and, where the file lists known solutions, at one of them.
struct FileStart {
  std::string file;  // relative to data/
  std::string start;
};
std::ostream& operator<<(std::ostream& os, const FileStart& p) {
  return os << p.file << ":" << p.start;
}

std::vector<FileStart> standard_starts() {
  std::vector<FileStart> out;
  for (const char* dir : {"mcp", "gnep"}) {
    std::vector<std::string> files;
    for (const auto& e : std::filesystem::directory_iterator(coordkit::test::data_path(dir)))
      if (e.path().extension() == ".yaml") files.push_back(e.path().filename().string());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      const std::string rel = std::string(dir) + "/" + f;
      const std::string path = coordkit::test::data_path(rel);
      for (const auto& p : cs::load_problem_file(path).starts) out.push_back({rel, p.name});
    }
  }
  return out;
}

class StandardStart : public ::testing::TestWithParam<FileStart> {};

TEST_P(StandardStart, SolvesToAKnownSolution) {
  const cs::ProblemFile p = cs::load_problem_file(coordkit::test::data_path(GetParam().file));
  ci::RunSettings settings;
  ci::apply_file_settings(p.analysis, settings);
  const auto start = std::find_if(p.starts.begin(), p.starts.end(), [&](const cp::NamedPoint& s) {
    return s.name == GetParam().start;
  });
  ASSERT_NE(start, p.starts.end());
  const Eigen::VectorXd z0 =
      cs::point_over(*start, p, 0.0).cwiseMax(p.mcp->lower()).cwiseMin(p.mcp->upper());
  const auto r = cs::RestartingSolver(*p.mcp, settings.analysis.multistart.newton).solve(z0);
  ASSERT_EQ(r.status, cs::SolveStatus::Solved) << r.message;
  // The residual recomputed here, not taken from the solver.
  Eigen::VectorXd F(p.mcp->dimension()), res(p.mcp->dimension());
  p.mcp->evaluate(r.z, F);
  cs::natural_residual(r.z, F, p.mcp->lower(), p.mcp->upper(), res);
  EXPECT_LE(res.lpNorm<Eigen::Infinity>(), 1e-9);
  if (p.solutions.empty()) return;
  EXPECT_LE(cs::distance_to_known(r.z, p).first, settings.solution_tolerance)
      << "the start reached no known solution";
}

INSTANTIATE_TEST_SUITE_P(Data, StandardStart, ::testing::ValuesIn(standard_starts()),
                         [](const ::testing::TestParamInfo<FileStart>& info) {
                           std::string name = info.param.file + "_" + info.param.start;
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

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

TEST(StandardProblems, SeriesTakeOneValueOrWaypointsOverTheirStages) {
  // A label without its stage names the series: one value for every stage, or waypoints spread
  // linearly from its first stage to its last.
  const std::vector<std::string> labels = {"a.x[2]", "a.x[3]", "a.x[4]",   "a.x[5]",   "a.x[6]",
                                           "b.u[1]", "b.u[2]", "y.gap[3]", "y.gap[5]", "c.w"};
  const auto at = cp::SourceLocation::named("test");
  cp::NamedPoint p;
  p.add("a.x", -2, {-2, 2}, at);       // a straight line over stages 2..6
  p.add("b.u", 0.5, {}, at);           // every stage
  p.add("y.gap", 0, {0, 3, 1.5}, at);  // stages 3 and 5: the first and last waypoints
  p.add("c.w", 7, {}, at);             // a label
  const auto v = p.over(labels, std::vector<double>(labels.size(), 9.0));
  const std::vector<double> expected = {-2, -1, 0, 1, 2, 0.5, 0.5, 0, 1.5, 7};
  ASSERT_EQ(v.size(), expected.size());
  for (size_t i = 0; i < v.size(); ++i) EXPECT_NEAR(v[i], expected[i], 1e-15) << labels[i];
  // Three waypoints over five stages: the middle one at the middle stage, linear between.
  cp::NamedPoint bent;
  bent.add("a.x", 0, {0, 1, 0}, at);
  const auto b = bent.over(labels, std::vector<double>(labels.size(), 0.0));
  EXPECT_NEAR(b[1], 0.5, 1e-15);
  EXPECT_NEAR(b[2], 1.0, 1e-15);
  EXPECT_NEAR(b[3], 0.5, 1e-15);
  // Waypoints for one variable, and a name that is neither a label nor a series, are errors.
  cp::NamedPoint one;
  one.add("a.x[3]", 0, {0, 1}, at);
  EXPECT_THROW(one.over(labels, std::vector<double>(labels.size(), 0.0)), cp::InputError);
  cp::NamedPoint unknown;
  unknown.add("a.z", 1, {}, at);
  EXPECT_THROW(unknown.over(labels, std::vector<double>(labels.size(), 0.0)), cp::InputError);
}

// The robot teams of data/robots/ as a new user wrote them (../shared/problems/, unchanged):
// most default starts converge, thanks to the interior-point rescue (Ipopt on the team problem,
// then Newton on the game's MCP), and every solution found is a root of the MCP.
void expect_most_starts_converge(const char* file, int starts, int rescued_at_least) {
  const auto g = coordkit::test::compile_data(file);
  ci::RunSettings rs;
  ci::apply_file_settings(cp::load_game(coordkit::test::data_path(file)).analysis, rs);
  cs::MultistartSettings ms = rs.analysis.multistart;
  ms.starts = starts;
  const auto r = cs::run_multistart(g, ms);
  EXPECT_GE(r.converged, (4 * starts + 4) / 5) << file << ": below 80 %";
  for (const auto& s : r.solutions) EXPECT_LE(s.solve.natural_residual, 1e-10);
  ms.interior_point_rescue = false;
  const auto plain = cs::run_multistart(g, ms);
  EXPECT_GE(r.converged - plain.converged, rescued_at_least) << file;
}

TEST(RobotTeams, DoorwayUnicyclesConverge) {
  // Without the rescue, 2 of these 20 starts converge (walls and the other robot block the way).
  expect_most_starts_converge("robots/doorway_unicycles.yaml", 20, 10);
}

TEST(RobotTeams, FourDronesConverge) {
  // A general-sum game whose costs depend on each drone's own variables only: a potential game,
  // so the team problem's KKT points are its equilibria. Without the rescue 33 of 40 converge.
  expect_most_starts_converge("robots/four_drones_swap.yaml", 40, 3);
}
