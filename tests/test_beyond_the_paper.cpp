// Beyond the paper: general-sum coordination (interval/coordinated_equilibria.hpp), coalitions,
// nominal distributions from expressions and the price of communication. SOL_S from the equilibria
// of the partially coordinated games. Checked against the paper's pipeline on its team games, a
// two-stage general-sum game solved by hand, finite differences of the partial game's Jacobian,
// and the substituted formulation of a constrained game.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

#include "coordkit/interval/analysis.hpp"
#include "coordkit/interval/miscoordination.hpp"
#include "coordkit/interval/nominal.hpp"
#include "coordkit/interval/price_of_communication.hpp"
#include "coordkit/interval/settings.hpp"
#include "coordkit/problems/loader.hpp"
#include "coordkit/solvers/game_mcp.hpp"
#include "coordkit/solvers/partial_game_mcp.hpp"
#include "coordkit/solvers/semismooth_newton.hpp"
#include "test_support.hpp"

namespace cp = coordkit::problems;
namespace ci = coordkit::interval;
namespace cs = coordkit::solvers;

namespace {

ci::Analysis analyse_file(const std::string& relative, int starts = -1, bool equilibria = true) {
  const cp::Game game = cp::load_game(coordkit::test::data_path(relative));
  const cp::CompiledGame g = cp::compile(game);
  ci::RunSettings s = ci::file_settings(game);
  if (starts > 0) s.analysis.multistart.starts = starts;
  s.analysis.multistart.threads = 2;
  s.analysis.equilibria.enabled = equilibria;
  return ci::run_analysis(g, s.analysis);
}

// On a team game the partially coordinated game on S is the game itself and its tests are the
// paper's: the same SOL_S (as sets of costs), the same fbar and the same p*.
void expect_reduces_to_the_paper(const ci::Analysis& a) {
  ASSERT_TRUE(a.equilibria);
  const auto& e = *a.equilibria;
  ASSERT_EQ(e.sets.size(), a.intervals.size());
  int with_members = 0;
  for (size_t k = 0; k < e.sets.size(); ++k) {
    const auto& I = a.intervals[k];
    const auto& S = e.sets[k];
    ASSERT_EQ(S.stages, I.stages);
    std::vector<double> paper, ours;
    for (int m : I.members)
      paper.push_back(a.multistart.solutions[static_cast<size_t>(m)].team_cost);
    for (int m : S.members) ours.push_back(S.equilibria[static_cast<size_t>(m)].team_cost);
    std::sort(paper.begin(), paper.end());
    std::sort(ours.begin(), ours.end());
    ASSERT_EQ(ours.size(), paper.size()) << "interval " << k;
    for (size_t j = 0; j < ours.size(); ++j) EXPECT_NEAR(ours[j], paper[j], 1e-12);
    EXPECT_EQ(S.excluded, I.excluded);
    if (I.excluded) continue;
    ++with_members;
    EXPECT_NEAR(S.fbar, I.fbar, 1e-12);
    EXPECT_NEAR(S.p, I.p, 1e-12);
  }
  EXPECT_GT(with_members, 0);
  EXPECT_NEAR(e.objective, a.coordination_objective, 1e-12);
}

TEST(CoordinatedEquilibria, ReduceToThePaperOnTheT6Game) {
  expect_reduces_to_the_paper(analyse_file("paper/dynamic_T6.yaml"));
}

TEST(CoordinatedEquilibria, ReduceToThePaperOnTheT10Game) {
  const ci::Analysis a = analyse_file("paper/dynamic_T10.yaml");
  EXPECT_EQ(a.multistart.solutions.size(), 43u);
  expect_reduces_to_the_paper(a);
}

// Two agents, two stages, scalar controls u_t (a) and v_t (b), positions p = u1 + u2 and
// q = v1 + v2 (U and V below):
//   f_a = (u1 - 1)^2 + (u2 - 1)^2 + g U V,   f_b = (v1 - 1)^2 + 2 (v2 - 1)^2,   g = 1/2.
// a's gradient in u_t is the team's: 2 (u_t - 1) + g V, so u_t = 1 - g V / 2 whoever chooses it.
// b alone: v_t = 1; the team at t in S: 2 beta_t (v_t - 1) + g U = 0, v_t = 1 - g U / (2 beta_t)
// (beta = 1, 2). With sigma = sum_{t in S} 1 / beta_t:
//   U = (2 - 2g) / (1 - g^2 sigma / 2),  V = 2 - g U sigma / 2,
//   f_a = g^2 V^2 / 2 + g U V,  f_b = g^2 U^2 sigma / 4.
// Each partially coordinated game is linear with a unique equilibrium; its Hessians (coalition:
// [2I, g 11'; g 11', diag(2 beta)] on S, agents 2I and diag(2 beta)) are positive definite.
// data/beyond/two_stage_general_sum.yaml.

struct HandSolution {
  double fa, fb;
};
HandSolution two_stage(double sigma) {
  const double g = 0.5;
  const double U = (2 - 2 * g) / (1 - g * g * sigma / 2);
  const double V = 2 - g * U * sigma / 2;
  return {g * g * V * V / 2 + g * U * V, g * g * U * U * sigma / 4};
}

// p* of min sum c (p - q)^2 + p fbar on the simplex by bisection on the multiplier of sum p = 1
// (p_S = max(0, q_S + (nu - fbar_S) / (2 c_S))): independent of interval/coordination.cpp.
std::vector<double> bisected_p(const std::vector<double>& c, const std::vector<double>& q,
                               const std::vector<double>& f) {
  auto p_of = [&](double nu) {
    std::vector<double> p(c.size());
    for (size_t k = 0; k < c.size(); ++k) p[k] = std::max(0.0, q[k] + (nu - f[k]) / (2 * c[k]));
    return p;
  };
  double lo = -1e3, hi = 1e3;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    const auto p = p_of(mid);
    double sum = 0;
    for (double v : p) sum += v;
    (sum > 1 ? hi : lo) = mid;
  }
  return p_of(0.5 * (lo + hi));
}

void expect_two_stage_closed_form(const std::string& formulation) {
  const cp::Game game =
      cp::load_game(coordkit::test::data_path("beyond/two_stage_general_sum.yaml"));
  cp::CompileOptions options;
  options.formulation = cp::formulation_from_string(formulation);
  const cp::CompiledGame g = cp::compile(game, options);
  ci::AnalysisSettings s;
  s.multistart.starts = 10;
  s.multistart.threads = 1;
  s.equilibria.enabled = true;
  s.equilibria.starts = 10;
  const ci::Analysis a = ci::run_analysis(g, s);
  // The game's one Nash point U = 1, V = 2 is no first-order point of the team (dF/dv_t = g U):
  // the verdicts' route leaves every SOL_S empty.
  ASSERT_EQ(a.multistart.solutions.size(), 1u);
  EXPECT_NEAR(a.multistart.solutions[0].team_cost, 1.5, 1e-10);
  EXPECT_FALSE(a.coordination_solved);
  ASSERT_TRUE(a.equilibria);
  const auto& e = *a.equilibria;
  ASSERT_EQ(e.sets.size(), 3u);  // [1, 1], [1, 2], [2, 2]
  const double sigma[] = {1.0, 1.5, 0.5};
  std::vector<double> c, q, f;
  for (size_t k = 0; k < 3; ++k) {
    const auto& S = e.sets[k];
    ASSERT_EQ(S.equilibria.size(), 1u) << "set " << k;
    ASSERT_EQ(S.members, std::vector<int>{0});
    const HandSolution h = two_stage(sigma[k]);
    const auto& eq = S.equilibria[0];
    EXPECT_NEAR(eq.agent_costs[0], h.fa, 1e-10);
    EXPECT_NEAR(eq.agent_costs[1], h.fb, 1e-10);
    EXPECT_NEAR(S.fbar, h.fa + h.fb, 1e-10);
    EXPECT_LT(eq.residual, 1e-9);
    EXPECT_TRUE(eq.verdict.passes());
    EXPECT_EQ(eq.hits, 10 + 1);  // every random start and the warm start reach it
    c.push_back(static_cast<double>(S.stages.size()));
    q.push_back(1.0 / 3);
    f.push_back(h.fa + h.fb);
  }
  // Coordinating on both stages is cheapest, then on stage 1 (b's cheap stage to move).
  EXPECT_LT(f[1], f[0]);
  EXPECT_LT(f[0], f[2]);
  const auto p = bisected_p(c, q, f);
  for (size_t k = 0; k < 3; ++k) EXPECT_NEAR(e.sets[k].p, p[k], 1e-12);
  EXPECT_TRUE(e.solved);
}

TEST(CoordinatedEquilibria, TwoStageGeneralSumGameInClosedFormSubstituted) {
  expect_two_stage_closed_form("substituted");
}

// The constrained formulation: the coalition steers the states through its own adjoints.
TEST(CoordinatedEquilibria, TwoStageGeneralSumGameInClosedFormConstrained) {
  expect_two_stage_closed_form("constrained");
}

// The partial game's Jacobian (coalition rows from L_C's Hessian, adjoint rows and columns)
// against central differences, on the constrained merge (shared and private constraints).
TEST(PartialGameMcp, JacobianMatchesFiniteDifferences) {
  const cp::CompiledGame g = coordkit::test::compile_data("robots/merge_general_sum.yaml");
  for (const std::vector<int>& stages : {std::vector<int>{3, 4, 5}, std::vector<int>{1, 12}}) {
    const cs::PartialGameMcp mcp(g, {0, 1}, stages);
    ASSERT_GT(mcp.num_adjoints(), 0);
    const auto zv = coordkit::test::random_point(static_cast<size_t>(mcp.dimension()), 5);
    const Eigen::VectorXd z = Eigen::Map<const Eigen::VectorXd>(zv.data(), mcp.dimension());
    coordkit::test::expect_jacobian_matches_differences(mcp, z);
  }
}

// With the coalition's stages empty the partial game is the game's own MCP.
TEST(PartialGameMcp, NoStagesIsTheGameMcp) {
  const cp::CompiledGame g = coordkit::test::compile_data("robots/merge_general_sum.yaml");
  const cs::PartialGameMcp partial(g, {0, 1}, {});
  const cs::GameMcp game(g);
  ASSERT_EQ(partial.dimension(), game.dimension());
  const auto zv = coordkit::test::random_point(static_cast<size_t>(game.dimension()), 2);
  const Eigen::VectorXd z = Eigen::Map<const Eigen::VectorXd>(zv.data(), game.dimension());
  Eigen::VectorXd a, b;
  partial.evaluate(z, a);
  game.evaluate(z, b);
  EXPECT_EQ((a - b).lpNorm<Eigen::Infinity>(), 0.0);
}

// Every equilibrium the constrained merge finds is one of its substituted form: its controls and
// the merge gap's multipliers, polished by Newton in the substituted partial game, stay put and
// keep their team cost.
TEST(CoordinatedEquilibria, ConstrainedAndSubstitutedFormsAgree) {
  const cp::Game game = cp::load_game(coordkit::test::data_path("robots/merge_general_sum.yaml"));
  const cp::CompiledGame constrained = cp::compile(game);
  cp::CompileOptions o;
  o.formulation = cp::Formulation::Substituted;
  const cp::CompiledGame substituted = cp::compile(game, o);
  ci::RunSettings s = ci::file_settings(game);
  s.analysis.multistart.starts = 6;
  s.analysis.multistart.threads = 2;
  s.analysis.equilibria.enabled = true;
  s.analysis.equilibria.starts = 2;
  s.analysis.coordination.family = ci::Family::Contiguous;
  const ci::Analysis a = ci::run_analysis(constrained, s.analysis);
  ASSERT_TRUE(a.equilibria);
  auto ws = substituted.make_workspace();
  std::vector<double> f(substituted.num_objectives()), c(substituted.num_constraints());
  int checked = 0;
  for (size_t k = 0; k < a.equilibria->sets.size(); k += 7) {
    const auto& S = a.equilibria->sets[k];
    const cs::PartialGameMcp mcp(substituted, S.coalition, S.stages);
    for (const auto& eq : S.equilibria) {
      Eigen::VectorXd z0 = Eigen::VectorXd::Zero(mcp.dimension());
      for (size_t v = 0; v < substituted.num_variables(); ++v) {
        const auto& label = substituted.variables()[v].label;
        for (size_t w = 0; w < constrained.num_variables(); ++w)
          if (constrained.variables()[w].label == label)
            z0(static_cast<long>(v)) = eq.z(static_cast<long>(w));
      }
      // The multipliers of the constraints both forms have (the merge gap), by label.
      const size_t ns = substituted.num_variables(), nc = constrained.num_variables();
      for (size_t j = 0; j < substituted.num_constraints(); ++j)
        for (size_t i = 0; i < constrained.num_constraints(); ++i)
          if (constrained.constraints()[i].label == substituted.constraints()[j].label)
            z0(static_cast<long>(ns + j)) = eq.z(static_cast<long>(nc + i));
      const auto r = cs::solve_with_restarts(mcp, z0, s.analysis.multistart.newton);
      ASSERT_EQ(r.status, cs::SolveStatus::Solved);
      EXPECT_LT((r.z.head(static_cast<long>(substituted.num_variables())) -
                 z0.head(static_cast<long>(substituted.num_variables())))
                    .lpNorm<Eigen::Infinity>(),
                1e-6);
      substituted.evaluate(std::span<const double>(r.z.data(), substituted.num_variables()), f, c,
                           ws);
      EXPECT_NEAR(substituted.team_cost(f), eq.team_cost, 1e-8);
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}

}  // namespace

namespace {

// The paper's static game between a and b, and a bystander c whose cost is its own:
//   f = tau (x^2 + y^2) + gamma exp(-((x - y) / rho)^2) + tau z^2.
// Solutions: the uncoordinated Nash point (0, 0, 0) with f = 1 and the two coordinated points
// y = -x, x^2 = -(rho^2 / 4) ln(tau rho^2 / (2 gamma)), z = 0, with f* = 2 tau x^2 + tau rho^2 / 2.
// a and b's block rules out the Nash point; a block with c does not (c is uncoupled), so
//   fbar(a+b) = fbar(a+b+c) = f*,  fbar(a+c) = fbar(b+c) = (1 + 2 f*) / 3.
// data/beyond/bystander.yaml.
std::string bystander() {
  std::ifstream in(coordkit::test::data_path("beyond/bystander.yaml"));
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

ci::Analysis analyse_text(const std::string& yaml) {
  const cp::Game game = cp::load_game_from_string(yaml);
  ci::RunSettings s = ci::file_settings(game);
  s.analysis.multistart.threads = 2;
  return ci::run_analysis(cp::compile(game), s.analysis);
}

TEST(Coalitions, ExactlyOnePairMustCoordinate) {
  const double tau = 0.5, gamma = 1.0, rho = 1.5;
  const double x2 = -(rho * rho / 4) * std::log(tau * rho * rho / (2 * gamma));
  const double fstar = 2 * tau * x2 + tau * rho * rho / 2;
  const ci::Analysis a = analyse_text(bystander());
  ASSERT_TRUE(a.equilibria);
  const auto& e = *a.equilibria;
  ASSERT_EQ(e.coalitions, (std::vector<std::vector<int>>{{0, 1}, {0, 2}, {1, 2}, {0, 1, 2}}));
  ASSERT_EQ(e.sets.size(), 4u);  // one stage: one set per coalition
  const double expected[] = {fstar, (1 + 2 * fstar) / 3, (1 + 2 * fstar) / 3, fstar};
  const size_t members[] = {2, 3, 3, 2};
  std::vector<double> c, q, f;
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(e.sets[k].members.size(), members[k]) << "coalition " << k;
    EXPECT_NEAR(e.sets[k].fbar, expected[k], 1e-9) << "coalition " << k;
    EXPECT_DOUBLE_EQ(e.sets[k].c, static_cast<double>(e.coalitions[k].size()));
    EXPECT_DOUBLE_EQ(e.sets[k].q, 0.25);
    c.push_back(e.sets[k].c);
    q.push_back(0.25);
    f.push_back(expected[k]);
  }
  const auto p = bisected_p(c, q, f);
  for (size_t k = 0; k < 4; ++k) EXPECT_NEAR(e.sets[k].p, p[k], 1e-9);
  // Of the pairs only a and b gain from talking: their p* is above q, the others' below.
  EXPECT_GT(e.sets[0].p, 0.25 + 1e-3);
  EXPECT_LT(e.sets[1].p, 0.25 - 1e-3);
  EXPECT_LT(e.sets[2].p, 0.25 - 1e-3);
}

// Link costs: c_(C,S) = c_S times the sum over C's pairs (1 for a pair not listed).
TEST(Coalitions, LinkCostsPriceEveryPairOfTheCoalition) {
  const std::string yaml =
      bystander() + "links:\n  - {agents: [b, a], cost: 5}\n  - {agents: [a, c], cost: 2 * tau}\n";
  const ci::Analysis a = analyse_text(yaml);
  ASSERT_TRUE(a.equilibria);
  const auto& e = *a.equilibria;
  EXPECT_DOUBLE_EQ(e.sets[0].c, 5.0);              // a+b
  EXPECT_DOUBLE_EQ(e.sets[1].c, 1.0);              // a+c: 2 tau
  EXPECT_DOUBLE_EQ(e.sets[2].c, 1.0);              // b+c: not listed
  EXPECT_DOUBLE_EQ(e.sets[3].c, 5.0 + 1.0 + 1.0);  // a+b+c: its three pairs
  // A costlier a-b link leaves that pair less mass in p*.
  EXPECT_LT(e.sets[0].p, analyse_text(bystander()).equilibria->sets[0].p);
}

TEST(Coalitions, BadLinksAreErrorsAtTheirPlace) {
  const struct {
    const char* links;
    const char* message;
  } cases[] = {
      {"links:\n  - {agents: [a, d], cost: 1}\n", "unknown agent 'd'"},
      {"links:\n  - {agents: [a, a], cost: 1}\n", "a link of one agent with itself"},
      {"links:\n  - {agents: [a, b], cost: 0}\n", "expected a link cost > 0"},
      {"links:\n  - {agents: [a, b], cost: 1}\n  - {agents: [b, a], cost: 2}\n",
       "a second link between"},
      {"links:\n  - {agents: [a], cost: 1}\n", "a pair of agents"},
  };
  for (const auto& c : cases) {
    try {
      cp::load_game_from_string(bystander() + c.links, "links.yaml");
      ADD_FAILURE() << "no error for " << c.links;
    } catch (const cp::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
      // At the appended links, past the file's own lines.
      const std::string file = bystander();
      EXPECT_GT(e.line(), std::count(file.begin(), file.end(), '\n')) << e.what();
    }
  }
}

}  // namespace

namespace {

// nominal_q: q_S from an expression of the set, normalised over the family.
TEST(NominalQ, AnExpressionOfTheIntervalNormalised) {
  const cp::Game game = cp::load_game(coordkit::test::data_path("paper/dynamic_T6.yaml"));
  ci::RunSettings s = ci::file_settings(game);
  s.analysis.multistart.threads = 2;
  s.analysis.coordination.nominal_q = "exp(-(start - 1) / 2) * length";
  const ci::Analysis a = ci::run_analysis(cp::compile(game), s.analysis);
  double sum = 0;
  for (const auto& I : a.intervals) sum += std::exp(-(I.start - 1) / 2.0) * (I.end - I.start + 1);
  std::vector<double> c, q, f;
  for (const auto& I : a.intervals) {
    EXPECT_NEAR(I.q, std::exp(-(I.start - 1) / 2.0) * (I.end - I.start + 1) / sum, 1e-15);
    if (I.excluded) continue;
    c.push_back(I.c);
    q.push_back(I.q);
    f.push_back(I.fbar);
  }
  const auto p = bisected_p(c, q, f);
  size_t j = 0;
  for (const auto& I : a.intervals) {
    if (I.excluded) continue;
    EXPECT_NEAR(I.p, p[j++], 1e-12);
  }
}

// distance: the mean distance between the agents over S in the reference solution (the least
// cost one not rejected), recomputed here from its state trajectory.
TEST(NominalQ, DistanceBetweenTheAgentsInTheReferenceSolution) {
  const cp::Game game = cp::load_game(coordkit::test::data_path("robots/swap_2d.yaml"));
  const cp::CompiledGame g = cp::compile(game);
  ci::RunSettings s = ci::file_settings(game);
  s.analysis.multistart.threads = 2;
  s.analysis.multistart.starts = 20;
  s.analysis.coordination.nominal_q = "exp(-distance)";
  const ci::Analysis a = ci::run_analysis(g, s.analysis);
  const int ref = ci::reference_solution(a);
  ASSERT_GE(ref, 0);
  for (size_t id = 0; id < a.classified.size(); ++id) {
    if (!a.classified[id].agents_pass()) continue;
    EXPECT_LE(a.multistart.solutions[static_cast<size_t>(ref)].team_cost,
              a.multistart.solutions[id].team_cost);
  }
  auto ws = g.make_workspace();
  std::vector<double> states(g.states().size());
  const auto& z = a.multistart.solutions[static_cast<size_t>(ref)].z;
  g.state_trajectory(std::span<const double>(z.data(), g.num_variables()), states, ws);
  auto state = [&](const std::string& agent, const std::string& name, int stage) {
    for (size_t k = 0; k < states.size(); ++k) {
      const auto& info = g.states()[k];
      if (g.agents()[static_cast<size_t>(info.agent)] == agent && info.name == name &&
          info.stage == stage)
        return states[k];
    }
    ADD_FAILURE() << "no state " << agent << "." << name << "[" << stage << "]";
    return 0.0;
  };
  std::vector<double> w;
  double sum = 0;
  for (const auto& I : a.intervals) {
    double d = 0;
    for (int t = I.start; t <= I.end; ++t)
      d += std::hypot(state("a", "px", t) - state("b", "px", t),
                      state("a", "py", t) - state("b", "py", t));
    w.push_back(std::exp(-d / (I.end - I.start + 1)));
    sum += w.back();
  }
  for (size_t k = 0; k < a.intervals.size(); ++k) EXPECT_NEAR(a.intervals[k].q, w[k] / sum, 1e-12);
  // The agents start far apart and pass close by: q is not uniform.
  EXPECT_GT(*std::max_element(w.begin(), w.end()) / *std::min_element(w.begin(), w.end()), 2.0);
}

TEST(NominalQ, BadExpressionsAreRefusedBeforeAnySearch) {
  const cp::CompiledGame g = coordkit::test::compile_data("paper/dynamic_T6.yaml");
  ci::AnalysisSettings s;
  s.multistart.starts = 1000000;  // refused before the search, not after
  for (const char* bad : {"exp(-distance)", "start - 3", "foo + 1"}) {
    s.coordination.nominal_q = bad;
    EXPECT_THROW(ci::run_analysis(g, s), std::invalid_argument) << bad;
  }
  int offset = -1;
  EXPECT_NE(ci::check_nominal(g, "1 + foo", &offset), "");
  EXPECT_EQ(offset, 4);
}

}  // namespace

namespace {

// Two sets, c = (1, 1), q = (1/2, 1/2), fbar = (0, 1): p1 = 1/2 + 1/(4 lambda) (all mass on set 1
// for lambda <= 1/2), so the saving is G = 1/2 - p2 = 1/(4 lambda), the attainable saving 1/2,
// the share min(1, 1/(2 lambda)), and it falls to 1 % at lambda = 50.
TEST(PriceOfCommunication, TwoSetsInClosedForm) {
  const auto price = ci::price_of_communication({1, 1}, {0.5, 0.5}, {0, 1});
  EXPECT_NEAR(price.nominal_cost, 0.5, 1e-15);
  EXPECT_NEAR(price.attainable_saving, 0.5, 1e-15);
  EXPECT_NEAR(price.stops_paying_at, 50.0, 50.0 * 1e-8);
  ASSERT_EQ(price.scales.size(), 31u);
  for (size_t s = 0; s < price.scales.size(); ++s) {
    const double l = price.scales[s];
    EXPECT_NEAR(price.share[s], std::min(1.0, 1 / (2 * l)), 1e-12) << "lambda " << l;
    EXPECT_NEAR(price.p[s][0], std::min(1.0, 0.5 + 1 / (4 * l)), 1e-12);
  }
}

TEST(PriceOfCommunication, EqualCostsNeverPay) {
  const auto price = ci::price_of_communication({1, 2, 3}, {0.2, 0.3, 0.5}, {4, 4, 4});
  EXPECT_EQ(price.attainable_saving, 0.0);
  EXPECT_EQ(price.stops_paying_at, 0.0);
}

// On the paper's T = 10 game: the saving falls monotonically with the scale, from the attainable
// saving (all mass on the best interval) towards 0; at the file's scale (1) it is the saving of
// the analysis' own p*.
TEST(PriceOfCommunication, ThePaperT10CurveFallsMonotonically) {
  const ci::Analysis a = analyse_file("paper/dynamic_T10.yaml");
  ASSERT_TRUE(a.price);
  const auto& price = *a.price;
  for (size_t s = 1; s < price.saving.size(); ++s)
    EXPECT_LE(price.saving[s], price.saving[s - 1] + 1e-9);  // rounding on the plateau
  EXPECT_NEAR(price.share.front(), 1.0, 1e-2);
  EXPECT_LT(price.share.back(), price.threshold);
  // lambda = 1 is on the grid (1e-3 .. 1e3, 31 points): there p* is the analysis' own.
  const size_t one = 15;
  EXPECT_NEAR(price.scales[one], 1.0, 1e-12);
  for (size_t k = 0; k < price.sets.size(); ++k)
    EXPECT_NEAR(price.p[one][k], a.intervals[static_cast<size_t>(price.sets[k])].p, 1e-12);
  EXPECT_GT(price.stops_paying_at, 1.0);
}

}  // namespace

namespace {

// The paper's static game: a executes x of solution i, b executes y of solution j. The mixed
// profile's cost is l(x_i, y_j) = tau (x^2 + y^2) + gamma exp(-((x - y) / rho)^2), evaluated
// here from the formula; picks are independent with probabilities proportional to hits.
TEST(Miscoordination, StaticGameExpectedCostByHand) {
  const ci::Analysis a = analyse_file("paper/static.yaml", -1, false);
  ASSERT_TRUE(a.miscoordination);
  const auto& m = *a.miscoordination;
  ASSERT_EQ(m.solutions.size(), 3u);  // the Nash point and the two coordinated points
  auto l = [](double x, double y) {
    return 0.5 * (x * x + y * y) + std::exp(-((x - y) / 1.5) * ((x - y) / 1.5));
  };
  // A solution's weight: its hits, or its mirror image's when that has more (the analysis'
  // rule, so that which twin a start happened to reach does not matter).
  auto weight = [&](int id) {
    const auto& s = a.multistart.solutions[static_cast<size_t>(id)];
    int h = s.hits;
    for (int k : s.mirrors) h = std::max(h, a.multistart.solutions[static_cast<size_t>(k)].hits);
    return static_cast<double>(std::max(1, h));
  };
  double total = 0;
  for (int id : m.solutions) total += weight(id);
  double expected = 0, agreed = 0;
  for (int i : m.solutions)
    for (int j : m.solutions) {
      const auto& si = a.multistart.solutions[static_cast<size_t>(i)];
      const auto& sj = a.multistart.solutions[static_cast<size_t>(j)];
      expected += weight(i) * weight(j) / (total * total) * l(si.z(0), sj.z(1));
      if (i == j) agreed += weight(i) / total * l(si.z(0), si.z(1));
    }
  EXPECT_FALSE(m.sampled);
  EXPECT_EQ(m.profiles, 9);
  EXPECT_NEAR(m.expected_cost, expected, 1e-12);
  EXPECT_NEAR(m.agreed_cost, agreed, 1e-12);
  // Miscoordinating costs more than agreeing: the two coordinated points picked half each put
  // both agents on the same side.
  EXPECT_GT(m.expected_cost, m.agreed_cost + 0.05);
  EXPECT_EQ(m.pairs.size(), 2u * 3u * 2u);
}

// The constrained merge: each car's states follow its own controls (private dynamics), so the
// mixed profile's trajectory of each car is its trajectory in the solution it executes; the
// merge gap (a.x - b.x)^2 >= gap^2 at stages 9..13 is checked here from those states.
TEST(Miscoordination, ConstrainedMergeViolationsFromTheTrajectories) {
  const cp::CompiledGame g = coordkit::test::compile_data("robots/merge_general_sum.yaml");
  const ci::Analysis a = analyse_file("robots/merge_general_sum.yaml", -1, false);
  ASSERT_TRUE(a.miscoordination);
  const auto& m = *a.miscoordination;
  auto x_at = [&](int id, const std::string& label) {
    const auto& vars = g.variables();
    for (size_t v = 0; v < vars.size(); ++v)
      if (vars[v].label == label)
        return a.multistart.solutions[static_cast<size_t>(id)].z(static_cast<Eigen::Index>(v));
    ADD_FAILURE() << "no variable " << label;
    return 0.0;
  };
  const double gap = 0.6;
  int violated = 0;
  for (const auto& p : m.pairs) {
    const int ia = p.agent == 0 ? p.executes : p.others, ib = p.agent == 0 ? p.others : p.executes;
    double worst = 0;
    for (int t = 9; t <= 13; ++t) {
      const double d =
          x_at(ia, "a.x[" + std::to_string(t) + "]") - x_at(ib, "b.x[" + std::to_string(t) + "]");
      worst = std::max(worst, gap * gap - d * d);
    }
    EXPECT_NEAR(p.max_violation, worst, 1e-9) << "profile " << p.executes << "/" << p.others;
    violated += worst > 1e-6;
  }
  EXPECT_GT(violated, 0);  // some mixes crash into the merge gap
  EXPECT_GT(m.violation_probability, 0.0);
  // The profiles are evaluated on the analysis' threads and summed in one order: the same numbers,
  // bit for bit, on one thread and on all the machine has, exact (K^N profiles) and sampled.
  for (const long long profiles : {20000LL, 50LL}) {
    ci::Analysis one = a, three = a;
    one.multistart.threads_used = 1;
    three.multistart.threads_used = 3;
    const auto p1 = ci::miscoordination(g, one, profiles, 11);
    const auto p3 = ci::miscoordination(g, three, profiles, 11);
    EXPECT_EQ(p1.sampled, profiles == 50);
    EXPECT_EQ(p1.expected_cost, p3.expected_cost);
    EXPECT_EQ(p1.violation_probability, p3.violation_probability);
    ASSERT_EQ(p1.pairs.size(), p3.pairs.size());
    for (size_t k = 0; k < p1.pairs.size(); ++k) {
      EXPECT_EQ(p1.pairs[k].team_cost, p3.pairs[k].team_cost);
      EXPECT_EQ(p1.pairs[k].worst, p3.pairs[k].worst);
    }
  }
}

}  // namespace

namespace {

// search: both also runs deflated searches per set: on the merge without random starts per set
// they find equilibria no warm start reached (hits 0), each a solution of its partial game.
TEST(CoordinatedEquilibria, DeflationPerSetFindsMoreEquilibria) {
#ifdef COORDKIT_SANITIZED
  GTEST_SKIP() << "97 s under ASan; the simulated processes' test runs deflation per set there";
#endif
  const cp::CompiledGame g = coordkit::test::compile_data("robots/merge_general_sum.yaml");
  ci::AnalysisSettings s;
  s.multistart.starts = 3;
  s.multistart.threads = 2;
  s.multistart.distribution.multiplier_scale = 1;
  s.equilibria.enabled = true;
  s.equilibria.starts = 0;
  s.search = ci::Search::Both;
  s.deflation.starts = 1;
  s.deflation.max_deflations = 2;
  const ci::Analysis a = ci::run_analysis(g, s);
  size_t from_deflation = 0;
  for (const auto& set : a.equilibria->sets) {
    const cs::PartialGameMcp mcp(g, set.coalition, set.stages);
    for (const auto& e : set.equilibria) {
      if (e.hits > 0) continue;  // a warm start reached it
      ++from_deflation;
      Eigen::VectorXd F, r;
      mcp.evaluate(e.z, F);
      cs::natural_residual(e.z, F, mcp.lower(), mcp.upper(), r);
      EXPECT_LT(r.lpNorm<Eigen::Infinity>(), 1e-8);
    }
  }
  EXPECT_GT(from_deflation, 10u);
}

}  // namespace
