// Ipopt (joint problem) and NLopt (best responses) as independent checks of the classification.
#include <gtest/gtest.h>

#include <cmath>

#include "coordkit/interval/checks.hpp"
#include "coordkit/problems/loader.hpp"
#include "test_support.hpp"

namespace cp = coordkit::problems;
namespace ci = coordkit::interval;
namespace cs = coordkit::solvers;

TEST(Ipopt, LeavesTheUncoordinatedOriginForTheCoordinatedCost) {
  const auto g = coordkit::test::compile_data("paper/static.yaml");
  const auto r = cs::solve_joint_ipopt(g, Eigen::Vector2d(1e-3, -2e-3));
  ASSERT_TRUE(r.converged) << r.status;
  EXPECT_NEAR(r.cost, 0.886142, 1e-6);
  EXPECT_NEAR(r.x(0), -r.x(1), 1e-8);
  EXPECT_EQ(r.status, "solve succeeded");
  EXPECT_GT(r.iterations, 0);
}

// Ipopt is opened at its first use (solvers/src/ipopt_c_api.hpp): its statuses, iteration count
// and last point come back through the C interface. Two iterations of the swap cannot solve it.
TEST(Ipopt, StopsAtItsIterationLimitWithItsLastPoint) {
  const auto g = coordkit::test::compile_data("robots/swap_2d.yaml");
  const auto x0 = coordkit::test::random_point(g.num_variables(), 3, 0.1);
  const Eigen::Map<const Eigen::VectorXd> start(x0.data(), static_cast<long>(x0.size()));
  cs::JointSolveSettings few;
  few.max_iterations = 2;
  const auto r = cs::solve_joint_ipopt(g, start, few);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.status, "iteration limit");
  EXPECT_EQ(r.iterations, 2);
  ASSERT_EQ(r.x.size(), start.size());
  EXPECT_GT((r.x - start).norm(), 0.0);  // it moved
  EXPECT_EQ(r.multipliers.size(), static_cast<long>(g.num_constraints()));
  // The full solve from the same start takes more iterations than the limit.
  const auto full = cs::solve_joint_ipopt(g, start);
  ASSERT_TRUE(full.converged) << full.status;
  EXPECT_GT(full.iterations, 2);
}

TEST(Ipopt, JointProblemWithConstraintsIsFeasible) {
  const auto g = coordkit::test::compile_data("robots/swap_2d.yaml");
  const auto x0 = coordkit::test::random_point(g.num_variables(), 3, 0.1);
  const auto r = cs::solve_joint_ipopt(
      g, Eigen::Map<const Eigen::VectorXd>(x0.data(), static_cast<long>(x0.size())));
  ASSERT_TRUE(r.converged) << r.status;
  auto ws = g.make_workspace();
  std::vector<double> x(r.x.data(), r.x.data() + r.x.size()), f(1), c(g.num_constraints());
  g.evaluate(x, f, c, ws);
  for (size_t j = 0; j < c.size(); ++j) {
    if (g.constraints()[j].kind == cp::ConstraintKind::Equality) {
      EXPECT_NEAR(c[j], 0.0, 1e-8) << g.constraints()[j].label;
    } else {
      EXPECT_GE(c[j], -1e-8) << g.constraints()[j].label;
      EXPECT_GE(r.multipliers(static_cast<long>(j)), -1e-8);  // our sign convention: y >= 0
    }
  }
  EXPECT_NEAR(r.cost, f[0], 1e-12);
}

TEST(NloptBestResponse, NoAgentImprovesAtANashPointButOneDoesAtASaddle) {
  const auto g = coordkit::test::compile_data("paper/static.yaml");
  // (0, 0): each agent's own problem is locally convex there: no improvement.
  const Eigen::Vector2d origin(0, 0);
  for (int i = 0; i < 2; ++i) {
    const auto br = cs::best_response_nlopt(g, i, origin, Eigen::Vector2d(0.01, -0.02));
    ASSERT_TRUE(br.converged) << br.status;
    EXPECT_NEAR(br.best_cost, br.cost_at_solution, 1e-10);
  }
  // T = 6 at the origin: a first-order point whose agent blocks are indefinite.
  const auto t6 = coordkit::test::compile_data("paper/dynamic_T6.yaml");
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(12);
  Eigen::VectorXd start = zero;
  start(2) = 1e-2;
  const auto br = cs::best_response_nlopt(t6, 0, zero, start);
  ASSERT_TRUE(br.converged) << br.status;
  EXPECT_LT(br.best_cost, br.cost_at_solution - 1e-3);
}

// An evaluation limit is no convergence; a radius keeps the search local; a point off the
// constraints proves nothing.
TEST(NloptBestResponse, LimitsRadiusAndFeasibilityAreHonoured) {
  const auto t6 = coordkit::test::compile_data("paper/dynamic_T6.yaml");
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(12);
  Eigen::VectorXd start = zero;
  start(2) = 1e-2;
  cs::BestResponseSettings few;
  few.max_evaluations = 2;
  const auto limited = cs::best_response_nlopt(t6, 0, zero, start, few);
  EXPECT_FALSE(limited.converged);
  EXPECT_EQ(limited.status, "evaluation limit");
  cs::BestResponseSettings local;
  local.radius = 0.05;
  const auto boxed = cs::best_response_nlopt(t6, 0, zero, start, local);
  ASSERT_TRUE(boxed.converged) << boxed.status;
  EXPECT_LE((boxed.x - zero).lpNorm<Eigen::Infinity>(), 0.05 + 1e-12);
  EXPECT_LT(boxed.best_cost, boxed.cost_at_solution);  // the saddle is left even locally
  // A feasibility tolerance no point can meet: the run is reported infeasible, not converged.
  const auto g = coordkit::test::compile_data("gnep/harker.yaml");
  cs::BestResponseSettings strict;
  strict.feasibility_tolerance = -1;
  const auto off =
      cs::best_response_nlopt(g, 0, Eigen::Vector2d(5, 9), Eigen::Vector2d(4, 9), strict);
  EXPECT_FALSE(off.converged);
  EXPECT_EQ(off.status, "infeasible");
}

TEST(CrossChecks, StaticGameAllPassAndAreNotVacuous) {
  const auto g = coordkit::test::compile_data("paper/static.yaml");
  ci::AnalysisSettings s;
  s.multistart.starts = 100;
  const auto a = ci::run_analysis(g, s);
  ci::CheckSettings cs;
  cs.ipopt_starts = 40;
  const auto c = ci::run_cross_checks(g, a, cs);
  EXPECT_TRUE(c.all_passed);
  for (size_t id = 0; id < a.multistart.solutions.size(); ++id) {
    const auto& k = c.solutions[id];
    EXPECT_EQ(k.ipopt_runs, cs.perturbations);
    if (a.classified[id].verdict.solution_class == coordkit::classify::SolutionClass::Coordinated) {
      EXPECT_EQ(k.ipopt_recovered, cs.perturbations);
    } else {
      EXPECT_EQ(k.ipopt_lower_cost, cs.perturbations);
      EXPECT_NEAR(k.ipopt_best_cost, 0.886142, 1e-6);
    }
    EXPECT_EQ(k.nash_verdict, "pass");
  }
  EXPECT_EQ(c.starts.starts, 40);
  EXPECT_GT(c.starts.local_minima, 30);
  EXPECT_EQ(c.starts.matched, c.starts.local_minima);
}

TEST(CrossChecks, AMissedSolutionIsReported) {
  // With one start the multistart finds one solution of the static game; Ipopt from the first 40
  // starts of the same stream finds the coordinated ones and reports those the multistart missed.
  const auto g = coordkit::test::compile_data("paper/static.yaml");
  ci::AnalysisSettings s;
  s.multistart.starts = 1;
  s.multistart.symmetry_completion = false;  // the mirror image would be the missed solution
  const auto a = ci::run_analysis(g, s);
  ASSERT_EQ(a.multistart.solutions.size(), 1u);
  ci::CheckSettings cs;
  cs.ipopt_starts = 40;
  ci::Analysis a40 = a;
  a40.settings.multistart.starts = 40;  // Ipopt uses the first 40 of the same stream of starts
  const auto c = ci::run_cross_checks(g, a40, cs);
  EXPECT_FALSE(c.all_passed);
  EXPECT_EQ(c.starts.verdict, "fail");
  EXPECT_GE(c.starts.missed.size(), 1u);
  for (const auto& m : c.starts.missed) EXPECT_NEAR(m.cost, 0.886142, 1e-6);
}

TEST(CrossChecks, IpoptFromStartsClassifiesConstrainedMinimaOnTheCriticalCone) {
  // HS071: Ipopt's points are vertex or constrained minima whose Hessian is indefinite on the
  // whole space; on the critical cone they are minima. With 40 multistart starts the search
  // misses some of them (30.697 and 129.485 here), which the check must report.
  const auto g = coordkit::test::compile_data("mcp/hs071.yaml");
  ci::AnalysisSettings s;
  s.multistart.starts = 40;
  s.multistart.distribution.scale = 3;
  s.multistart.distribution.multiplier_scale = 1;
  const auto a = ci::run_analysis(g, s);
  ci::CheckSettings cs;
  cs.perturbations = 1;
  const auto c = ci::run_cross_checks(g, a, cs);
  EXPECT_GE(c.starts.converged, 35);
  EXPECT_EQ(c.starts.local_minima, c.starts.converged);
  EXPECT_GT(c.starts.matched, 20);  // most reach a minimum the multistart has, e.g. 17.014
  for (const auto& m : c.starts.missed) EXPECT_GE(m.cost, 17.014 - 1e-6);
}
