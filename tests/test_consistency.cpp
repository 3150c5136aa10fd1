// One problem, several methods, the same answer: generated over the problem files in data/.
#include <gtest/gtest.h>

#include "coordkit/interval/checks.hpp"
#include "coordkit/problems/loader.hpp"
#include "coordkit/solvers/game_mcp.hpp"
#include "test_support.hpp"

namespace cp = coordkit::problems;
namespace ci = coordkit::interval;
namespace cs = coordkit::solvers;

namespace {

class Consistency : public ::testing::TestWithParam<const char*> {
 protected:
  cp::CompiledGame game() const {
    return cp::compile(cp::load_game(coordkit::test::data_path(GetParam())));
  }
  static ci::Analysis analyse(const cp::CompiledGame& g, cs::LinearSolverChoice linear,
                              int starts) {
    ci::AnalysisSettings s;
    s.multistart.starts = starts;
    s.multistart.newton.linear_solver = linear;
    return ci::run_analysis(g, s);
  }
};

}  // namespace

// Iterates of a nonconvex multistart may part ways on rounding, so per-start outcomes are not
// compared; instead every solution one linear solver finds is a root for the other (it stays put
// when polished from there) with the same classification.
TEST_P(Consistency, DenseAndSparseLinearAlgebraAgreeOnEverySolution) {
  const auto g = game();
  const int starts = g.num_variables() > 100 ? 10 : 60;
  for (const auto& [found_by, polished_by] :
       {std::pair{cs::LinearSolverChoice::DenseLu, cs::LinearSolverChoice::Klu},
        std::pair{cs::LinearSolverChoice::Klu, cs::LinearSolverChoice::DenseLu}}) {
    const auto a = analyse(g, found_by, starts);
    ASSERT_GE(a.multistart.solutions.size(), 1u);
    cs::GameMcp mcp(g);
    cs::SemismoothNewtonSettings polish;
    polish.linear_solver = polished_by;
    for (size_t k = 0; k < a.multistart.solutions.size(); ++k) {
      const auto& sol = a.multistart.solutions[k];
      const auto r = cs::solve_semismooth_newton(mcp, sol.z, polish);
      ASSERT_EQ(r.status, cs::SolveStatus::Solved) << r.message;
      EXPECT_LE(r.iterations, 3);
      EXPECT_LT((r.z - sol.z).lpNorm<Eigen::Infinity>(), 1e-8);
      EXPECT_EQ(r.linear_solver, polished_by == cs::LinearSolverChoice::Klu
                                     ? cs::LinearSolverKind::Klu
                                     : cs::LinearSolverKind::DenseLu);
      ci::AnalysisSettings settings;
      EXPECT_EQ(ci::classify_solution(g, r.z, settings).verdict.solution_class,
                a.classified[k].verdict.solution_class);
    }
  }
}

TEST_P(Consistency, IpoptRecoversEveryCoordinatedSolution) {
  if (std::string(GetParam()) == "paper/remark_quadratic.yaml")
    GTEST_SKIP()
        << "no coordinated solution: the origin is a saddle of a quadratic unbounded below";
  const auto g = game();
  const auto a = analyse(g, cs::LinearSolverChoice::Automatic, 100);
  const int n = static_cast<int>(g.num_variables());
  int coordinated = 0;
  for (size_t k = 0; k < a.multistart.solutions.size(); ++k) {
    if (a.classified[k].verdict.solution_class != coordkit::classify::SolutionClass::Coordinated)
      continue;
    ++coordinated;
    const auto& sol = a.multistart.solutions[k];
    cs::JointSolveSettings polish;
    polish.polish = true;
    const auto r = cs::solve_joint_ipopt(g, sol.z.head(n), polish);
    ASSERT_TRUE(r.converged) << r.status;
    EXPECT_LT((r.x - sol.z.head(n)).lpNorm<Eigen::Infinity>(),
              1e-6 * std::max(1.0, sol.z.head(n).lpNorm<Eigen::Infinity>()));
    EXPECT_NEAR(r.cost, sol.team_cost, 1e-9 * std::max(1.0, std::abs(sol.team_cost)));
    // The multipliers agree too (one per constraint, shared ones shared).
    if (g.num_constraints() > 0) {
      EXPECT_LT((r.multipliers - sol.z.tail(static_cast<long>(g.num_constraints())))
                    .lpNorm<Eigen::Infinity>(),
                1e-5);
    }
  }
  EXPECT_GE(coordinated, 1);
}

// The critical-cone tests of every solution of the constrained problems, through dense null-space
// eigenvalues and through the inertia of sparse KKT matrices: the same classes, the same
// coordinated intervals, the same maximal sets.
class ConeRoutes : public ::testing::TestWithParam<const char*> {};

TEST_P(ConeRoutes, DenseAndSparseRoutesClassifyEverySolutionAlike) {
  const auto g = cp::compile(cp::load_game(coordkit::test::data_path(GetParam())));
  ci::AnalysisSettings s;
  s.multistart.starts = 30;
  s.cone.route = coordkit::classify::ConeRoute::Dense;
  const auto a = ci::run_analysis(g, s);
  ASSERT_GE(a.multistart.solutions.size(), 1u);
  ci::AnalysisSettings sparse = s;
  sparse.cone.route = coordkit::classify::ConeRoute::Sparse;
  int staged_sweeps = 0;
  for (size_t k = 0; k < a.multistart.solutions.size(); ++k) {
    const auto& dense = a.classified[k];
    const auto other = ci::classify_solution(g, a.multistart.solutions[k].z, sparse);
    EXPECT_EQ(dense.route, coordkit::classify::ConeRoute::Dense);
    EXPECT_EQ(other.route, coordkit::classify::ConeRoute::Sparse);
    EXPECT_EQ(dense.verdict.solution_class, other.verdict.solution_class) << "solution " << k;
    EXPECT_EQ(dense.contiguous_end, other.contiguous_end) << "solution " << k;
    EXPECT_EQ(dense.maximal_sets, other.maximal_sets) << "solution " << k;
    // The whole-horizon shortcut changes nothing but the number of tests.
    ci::AnalysisSettings swept = sparse;
    swept.whole_horizon_first = false;
    const auto full = ci::classify_solution(g, a.multistart.solutions[k].z, swept);
    EXPECT_EQ(full.contiguous_end, other.contiguous_end) << "solution " << k;
    EXPECT_GE(full.cone_tests, other.cone_tests);
    // The stage recursion over every interval (the sweep without the shortcut), whatever the
    // size of the tests: the same intervals.
    ci::AnalysisSettings staged = swept;
    staged.cone.route = coordkit::classify::ConeRoute::Staged;
    const auto by_stages = ci::classify_solution(g, a.multistart.solutions[k].z, staged);
    EXPECT_EQ(by_stages.contiguous_end, other.contiguous_end) << "solution " << k;
    EXPECT_EQ(by_stages.maximal_sets, other.maximal_sets) << "solution " << k;
    if (by_stages.team.satisfied && by_stages.agents_pass() && g.horizon() > 1) {
      EXPECT_GE(by_stages.staged_tests, 1) << "solution " << k;
      ++staged_sweeps;
    }
    for (size_t i = 0; i < dense.verdict.agents.size(); ++i)
      EXPECT_EQ(dense.verdict.agents[i].positive_definite,
                other.verdict.agents[i].positive_definite)
          << "solution " << k << " agent " << i;
  }
  if (g.horizon() > 1) {
    EXPECT_GE(staged_sweeps, 1);
  }
}

INSTANTIATE_TEST_SUITE_P(Data, ConeRoutes,
                         ::testing::Values("robots/swap_2d.yaml", "robots/intersection.yaml",
                                           "robots/three_robots.yaml", "gnep/harker.yaml",
                                           "gnep/river_basin.yaml"));

INSTANTIATE_TEST_SUITE_P(Data, Consistency,
                         ::testing::Values("paper/static.yaml", "paper/dynamic_T6.yaml",
                                           "paper/dynamic_T10.yaml", "paper/remark_quadratic.yaml",
                                           "robots/swap_2d.yaml", "mcp/hs071.yaml"));
