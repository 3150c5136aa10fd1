// Verdicts beyond the paper's case: a coordinated label needs a first-order point of the team
// problem (classify/team_kkt.hpp), and activity does not depend on how a constraint is scaled.
// Every expected number below is derived by hand in the comments and confirmed by Ipopt on the
// team problem.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "coordkit/classify/potential.hpp"
#include "coordkit/interval/analysis.hpp"
#include "coordkit/interval/settings.hpp"
#include "coordkit/problems/loader.hpp"
#include "coordkit/solvers/cross_checks.hpp"
#include "test_support.hpp"

namespace cp = coordkit::problems;
namespace ci = coordkit::interval;
namespace cc = coordkit::classify;
namespace cs = coordkit::solvers;

namespace {

ci::Analysis analyse(const cp::CompiledGame& g, int starts = 20) {
  ci::AnalysisSettings s;
  s.multistart.starts = starts;
  s.multistart.threads = 1;
  return ci::run_analysis(g, s);
}

cp::CompiledGame game_of(const std::string& yaml) {
  return cp::compile(cp::load_game_from_string(yaml));
}

// Ipopt on the team problem from x0 (an independent solver).
double team_optimum(const cp::CompiledGame& g, const Eigen::VectorXd& x0) {
  const auto r = cs::solve_joint_ipopt(g, x0);
  EXPECT_TRUE(r.converged) << r.status;
  return r.cost;
}

// The merge scenario of data/robots from 30 starts (its multipliers start at |N(0, 1)|).
ci::Analysis analyse_merge(const cp::CompiledGame& g) {
  ci::AnalysisSettings s;
  s.multistart.starts = 30;
  s.multistart.threads = 1;
  s.multistart.distribution.multiplier_scale = 1;
  return ci::run_analysis(g, s);
}

const char* kGeneralSum = R"(
agents:
  - {name: a, controls: [x]}
  - {name: b, controls: [x]}
objectives:
  a: [{expr: "(a.x - 1)^2"}]
  b: [{expr: "(b.x - 1)^2 + a.x * b.x"}]
)";

}  // namespace

// Nash: a.x = 1, then 2(b.x - 1) + a.x = 0 gives b.x = 0.5, team cost 0 + 0.25 + 0.5 = 0.75.
// The team gradient there is (2(a.x - 1) + b.x, 2(b.x - 1) + a.x) = (0.5, 0): not a team KKT
// point; the team optimum (2/3, 2/3) costs 2/3.
TEST(Verdicts, GeneralSumNashPointIsNotCoordinated) {
  const auto g = game_of(kGeneralSum);
  const auto a = analyse(g);
  ASSERT_EQ(a.multistart.solutions.size(), 1u);
  const auto& s = a.multistart.solutions[0];
  EXPECT_NEAR(s.z(0), 1.0, 1e-9);
  EXPECT_NEAR(s.z(1), 0.5, 1e-9);
  EXPECT_NEAR(s.team_cost, 0.75, 1e-12);
  const auto& c = a.classified[0];
  EXPECT_EQ(c.verdict.solution_class, cc::SolutionClass::Uncoordinated);
  EXPECT_FALSE(c.team.satisfied);
  EXPECT_NEAR(c.team.residual, 0.5, 1e-9);
  // The team improves along -grad F = (-1, 0) (unit infinity norm).
  ASSERT_EQ(c.improving_direction.size(), 2);
  EXPECT_EQ(c.improving_order, "first");
  EXPECT_NEAR(c.improving_direction(0), -1.0, 1e-9);
  EXPECT_NEAR(c.improving_direction(1), 0.0, 1e-9);
  EXPECT_TRUE(c.maximal_sets.empty());
  EXPECT_FALSE(a.coordination_solved);  // no solution is coordinated on any interval
  EXPECT_NEAR(team_optimum(g, Eigen::Vector2d(1.0, 0.5)), 2.0 / 3.0, 1e-8);
}

// A general-sum merge whose only coupling term sits in one car's cost: no equilibrium is a
// first-order point of the team objective, so none is coordinated (each Ipopt run from a
// perturbation reaches a lower team cost: analyze --checks in the regression suite).
TEST(Verdicts, GeneralSumMergeHasNoCoordinatedEquilibrium) {
  const auto g = coordkit::test::compile_data("robots/merge_general_sum.yaml");
  const auto a = analyse_merge(g);
  ASSERT_GE(a.classified.size(), 2u);
  for (const auto& c : a.classified) {
    EXPECT_NE(c.verdict.solution_class, cc::SolutionClass::Coordinated);
    if (c.verdict.solution_class == cc::SolutionClass::Uncoordinated) {
      EXPECT_FALSE(c.team.satisfied);
      EXPECT_GT(c.team.residual, 1e-3 * c.team.scale);
      EXPECT_EQ(c.improving_order, "first");
    }
  }
}

// Coordination on a set of stages S, checked independently: Ipopt minimises the team objective
// over the controls of S alone (every other control held, the states free with the dynamics)
// from the solution with those controls moved by 1e-3. Where the classification says
// "coordinated on S" it must come back; where the team's first order fails on S it must find a
// lower cost.
TEST(Verdicts, CoordinationOnStagesOfAGeneralSumGameAgreesWithIpopt) {
  const auto g = coordkit::test::compile_data("robots/merge_general_sum.yaml");
  const auto a = analyse_merge(g);
  const auto n = static_cast<Eigen::Index>(g.num_variables());
  int members = 0, improved = 0;
  for (size_t id = 0; id < a.classified.size(); ++id) {
    const auto& c = a.classified[id];
    if (!c.agents_pass()) continue;
    const Eigen::VectorXd x = a.multistart.solutions[id].z.head(n);
    const double cost = a.multistart.solutions[id].team_cost;
    for (int t = 1; t <= g.horizon(); ++t) {
      cs::JointSolveSettings js;
      js.polish = true;
      js.fixed.assign(static_cast<size_t>(n), 0);
      Eigen::VectorXd x0 = x;
      for (Eigen::Index v = 0; v < n; ++v) {
        const auto& info = g.variables()[static_cast<size_t>(v)];
        if (info.kind != cp::VariableInfo::Kind::Control) continue;
        if (info.stage != t) {
          js.fixed[static_cast<size_t>(v)] = 1;
        } else {
          const auto& b = info.bounds;
          x0(v) = std::clamp(x(v) + (v % 2 ? 1e-3 : -1e-3), b.lower, b.upper);
        }
      }
      const auto r = cs::solve_joint_ipopt(g, x0, js);
      ASSERT_TRUE(r.converged) << r.status;
      const bool coordinated = t <= c.contiguous_end[static_cast<size_t>(t)];
      if (coordinated) {
        ++members;
        EXPECT_NEAR(r.cost, cost, 1e-8 * std::max(1.0, cost))
            << "solution " << id << " S = {" << t << "}";
      } else {
        const auto moving = [&] {
          std::vector<int> m;
          for (Eigen::Index v = 0; v < n; ++v)
            if (!js.fixed[static_cast<size_t>(v)]) m.push_back(static_cast<int>(v));
          return m;
        }();
        const std::vector<double> xv(x.data(), x.data() + n),
            yv(a.multistart.solutions[id].z.data() + n,
               a.multistart.solutions[id].z.data() + a.multistart.solutions[id].z.size());
        if (cc::team_kkt(g, xv, yv, c.active, moving).satisfied)
          continue;  // a second-order failure
        ++improved;
        EXPECT_LT(r.cost, cost - 1e-9) << "solution " << id << " S = {" << t << "}";
      }
    }
  }
  EXPECT_GT(members, 0);
  EXPECT_GT(improved, 0);
}

// Weights: F = w_a f_a + w_b f_b; at (1, 0.5) grad F = (w_b * 0.5, 0).
TEST(Verdicts, AgentWeightsEnterTheTeamObjective) {
  std::string yaml = kGeneralSum;
  yaml.replace(yaml.find("{name: b, controls: [x]}"), 24, "{name: b, controls: [x], weight: 4}");
  const auto g = game_of(yaml);
  ASSERT_EQ(g.team_weights().size(), 2u);
  EXPECT_EQ(g.team_weights()[1], 4.0);
  const auto a = analyse(g);
  ASSERT_EQ(a.multistart.solutions.size(), 1u);
  EXPECT_NEAR(a.multistart.solutions[0].team_cost, 0.0 + 4 * 0.75, 1e-12);
  EXPECT_NEAR(a.classified[0].team.residual, 2.0, 1e-9);
  EXPECT_EQ(a.classified[0].verdict.solution_class, cc::SolutionClass::Uncoordinated);
}

TEST(Verdicts, WeightsAreCheckedWithTheirPlace) {
  try {
    cp::load_game_from_string(
        "agents:\n  - {name: a, controls: [x], weight: -1}\nobjective: [{expr: \"a.x^2\"}]\n");
    FAIL() << "a negative weight was accepted";
  } catch (const cp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("<string>:2:38"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("weight > 0"), std::string::npos) << e.what();
  }
  try {
    cp::load_game_from_string(
        "agents:\n  - {name: a, controls: [x], weight: 2}\nobjective: [{expr: \"a.x^2\"}]\n");
    FAIL() << "a weight in a team game was accepted";
  } catch (const cp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("general-sum"), std::string::npos) << e.what();
  }
}

// Team objective (a.x - 1)^2 + (b.x - 1)^2 with b.x >= a.x + 0.5 private to b. a ignores the
// constraint: a.x = 1; b: b.x = 1.5 with multiplier 1; team cost 0.25. The team's own fit of
// grad F = (0, 1) by lambda (-1, 1), lambda >= 0, leaves r = (0.5, 0.5): not a team KKT point.
// The team optimum (0.75, 1.25) costs 0.125. Shared, the same constraint gives that optimum as
// the equilibrium, coordinated.
TEST(Verdicts, ConstraintOwnedByOneAgentOnAnothersVariables) {
  const std::string base = R"(
agents:
  - {name: a, controls: [x]}
  - {name: b, controls: [x]}
objective: [{expr: "(a.x - 1)^2 + (b.x - 1)^2"}]
constraints:
  - {name: gap, expr: "b.x >= a.x + 0.5"OWNER}
)";
  std::string owned = base, shared = base;
  owned.replace(owned.find("OWNER"), 5, ", owner: b");
  shared.replace(shared.find("OWNER"), 5, "");
  {
    const auto g = game_of(owned);
    const auto a = analyse(g);
    ASSERT_EQ(a.multistart.solutions.size(), 1u);
    const auto& s = a.multistart.solutions[0];
    EXPECT_NEAR(s.z(0), 1.0, 1e-9);
    EXPECT_NEAR(s.z(1), 1.5, 1e-9);
    EXPECT_NEAR(s.team_cost, 0.25, 1e-9);
    const auto& c = a.classified[0];
    EXPECT_EQ(c.verdict.solution_class, cc::SolutionClass::Uncoordinated);
    EXPECT_NEAR(c.team.residual, 0.5, 1e-9);
    EXPECT_NEAR(c.team.multipliers[0], 0.5, 1e-9);
    // -r / |r| = (-1, -1): along the constraint (b.x - a.x stays 0.5), cost falls.
    EXPECT_NEAR(c.improving_direction(0), -1.0, 1e-9);
    EXPECT_NEAR(c.improving_direction(1), -1.0, 1e-9);
    EXPECT_NEAR(team_optimum(g, Eigen::Vector2d(1.001, 1.501)), 0.125, 1e-8);
  }
  {
    const auto g = game_of(shared);
    const auto a = analyse(g);
    ASSERT_EQ(a.multistart.solutions.size(), 1u);
    EXPECT_NEAR(a.multistart.solutions[0].team_cost, 0.125, 1e-10);
    EXPECT_EQ(a.classified[0].verdict.solution_class, cc::SolutionClass::Coordinated);
    EXPECT_TRUE(a.classified[0].team.satisfied);
    EXPECT_TRUE(a.classified[0].team.equilibrium_multipliers);
  }
}

// A team game is unchanged by the gate: the equilibrium's multipliers are the team's.
TEST(Verdicts, TeamGamesUseTheEquilibriumMultipliers) {
  const auto g = coordkit::test::compile_data("robots/swap_2d.yaml");
  const auto a = analyse(g, 20);
  ASSERT_FALSE(a.classified.empty());
  for (const auto& c : a.classified) {
    EXPECT_TRUE(c.team.satisfied);
    EXPECT_TRUE(c.team.equilibrium_multipliers);
    EXPECT_LT(c.team.residual, 1e-8);
  }
}

// The origin of f = a.x b.y + 0.1 (a.x^2 + b.y^2) with a.x >= -1 (inactive there, value 1):
// H = [[0.2, 1], [1, 0.2]] has eigenvalue -0.8, agent blocks 0.2: uncoordinated, whichever way
// the same feasible set is written. 1e-9 (a.x + 1) >= 0 has value 1e-9 at the origin, below an
// absolute activity tolerance of 1e-8 but at distance 1 from its boundary.
TEST(Verdicts, ActivityDoesNotDependOnHowAConstraintIsScaled) {
  for (const std::string c : {"a.x >= -1", "1e-9 * (a.x + 1) >= 0", "1e9 * (a.x + 1) >= 0"}) {
    const auto g = game_of(
        "agents:\n  - {name: a, controls: [x]}\n  - {name: b, controls: [y]}\n"
        "objective: [{expr: \"a.x * b.y + 0.1 * (a.x^2 + b.y^2)\"}]\n"
        "constraints: [{name: floor, expr: \"" +
        c + "\"}]\n");
    const auto cls = ci::classify_solution(g, Eigen::Vector3d(0, 0, 0), ci::AnalysisSettings{});
    EXPECT_TRUE(cls.active.weakly_active.empty()) << c;
    EXPECT_TRUE(cls.active.strongly_active.empty()) << c;
    EXPECT_EQ(cls.verdict.solution_class, cc::SolutionClass::Uncoordinated) << c;
    EXPECT_NEAR(cls.verdict.full.min_eigenvalue, -0.8, 1e-12) << c;
    EXPECT_EQ(cls.improving_order, "second") << c;
    // The eigenvector (1, -1) / sqrt(2) up to sign: unit infinity norm, the first of the largest
    // entries positive (whichever sign the eigensolver returned).
    ASSERT_EQ(cls.improving_direction.size(), 2) << c;
    EXPECT_NEAR(cls.improving_direction(0), 1.0, 1e-12) << c;
    EXPECT_NEAR(cls.improving_direction(1), -1.0, 1e-12) << c;
  }
}

// Every problem of data/ with user constraints: multiplying each constraint by 10^k (k in
// [-9, 9]) scales its multiplier by 10^-k and must leave every verdict as it is: the class and
// the maximal coordinated sets of each solution.
class ScaledConstraints : public ::testing::TestWithParam<const char*> {};

TEST_P(ScaledConstraints, VerdictsAreUnchanged) {
  const cp::Game game = cp::load_game(coordkit::test::data_path(GetParam()));
  const auto g = cp::compile(game);
  ci::AnalysisSettings s;
  s.multistart.starts = 20;
  s.multistart.threads = 1;
  const ci::RunSettings file = ci::file_settings(game);
  s.multistart.seed = file.analysis.multistart.seed;
  s.multistart.distribution.multiplier_scale =
      file.analysis.multistart.distribution.multiplier_scale;
  s.multistart.distribution.scale = file.analysis.multistart.distribution.scale;
  const auto a = ci::run_analysis(g, s);
  ASSERT_FALSE(a.classified.empty());
  const auto n = static_cast<Eigen::Index>(g.num_variables());
  for (int k = -9; k <= 9; ++k) {
    const double f = std::pow(10.0, k);
    cp::Game scaled = game;
    for (auto& c : scaled.constraints) {
      c.comparison.lhs = cp::apply(cp::Op::Mul, {cp::number(f), c.comparison.lhs});
      c.comparison.rhs = cp::apply(cp::Op::Mul, {cp::number(f), c.comparison.rhs});
    }
    const auto gs = cp::compile(scaled);
    ASSERT_EQ(gs.num_constraints(), g.num_constraints());
    for (size_t id = 0; id < a.classified.size(); ++id) {
      Eigen::VectorXd z = a.multistart.solutions[id].z;
      for (size_t j = 0; j < g.num_constraints(); ++j)
        if (g.constraints()[j].origin == cp::ConstraintOrigin::User)
          z(n + static_cast<Eigen::Index>(j)) /= f;
      const auto c = ci::classify_solution(gs, z, s);
      EXPECT_EQ(c.verdict.solution_class, a.classified[id].verdict.solution_class)
          << GetParam() << " solution " << id << " k = " << k;
      EXPECT_EQ(c.maximal_sets, a.classified[id].maximal_sets)
          << GetParam() << " solution " << id << " k = " << k;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Data, ScaledConstraints,
                         ::testing::Values("gnep/harker.yaml", "gnep/river_basin.yaml",
                                           "mcp/hs071.yaml", "robots/swap_2d.yaml",
                                           "robots/intersection.yaml", "robots/three_robots.yaml",
                                           "robots/merge_general_sum.yaml"));

// f_a = a^2 + a b, f_b = b^2 + a b: both cross derivatives are 1 (potential a^2 + b^2 + a b).
// The general-sum pair above: d2 f_a / da db = 0 but d2 f_b / da db = 1.
TEST(Verdicts, PotentialGamesAreRecognised) {
  const auto pot = cc::potential_game_test(game_of(R"(
agents:
  - {name: a, controls: [x]}
  - {name: b, controls: [x]}
objectives:
  a: [{expr: "a.x^2 + a.x * b.x"}]
  b: [{expr: "b.x^2 + a.x * b.x"}]
)"));
  EXPECT_TRUE(pot.general_sum);
  EXPECT_TRUE(pot.potential);
  EXPECT_LT(pot.asymmetry, 1e-12);
  const auto not_pot = cc::potential_game_test(game_of(kGeneralSum));
  EXPECT_FALSE(not_pot.potential);
  EXPECT_NEAR(not_pot.asymmetry, 1.0, 1e-12);
  EXPECT_NE(not_pot.witness.find("= 1"), std::string::npos) << not_pot.witness;
  EXPECT_FALSE(
      cc::potential_game_test(coordkit::test::compile_data("paper/static.yaml")).general_sum);
}
