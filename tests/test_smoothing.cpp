// The smoothing phase of the semismooth Newton solver (SmoothingPhase): it reaches the unique
// solution of a strictly monotone LCP that plain FB reaches, the published solutions of
// Kojima-Shindo from every MCPLIB start, and the constrained swap from a path guess in a number of
// iterations that does not grow with T, at the team optimum Ipopt finds from the same guess.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "coordkit/interval/settings.hpp"
#include "coordkit/problems/loader.hpp"
#include "coordkit/solvers/cross_checks.hpp"
#include "coordkit/solvers/game_mcp.hpp"
#include "coordkit/solvers/multistart.hpp"
#include "coordkit/solvers/problem_file.hpp"
#include "coordkit/solvers/semismooth_newton.hpp"
#include "test_support.hpp"

namespace cs = coordkit::solvers;
namespace cp = coordkit::problems;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// F(z) = M z + q, z >= 0, with M sparse and strictly diagonally dominant with a positive
// diagonal: a P-matrix, so the LCP has exactly one solution.
class SparseLcp final : public cs::Mcp {
 public:
  SparseLcp(int n, unsigned seed)
      : l_(Eigen::VectorXd::Zero(n)), u_(Eigen::VectorXd::Constant(n, kInf)) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> off(-1.0, 1.0);
    std::normal_distribution<double> q(0.0, 1.0);
    std::vector<Eigen::Triplet<double>> t;
    for (int i = 0; i < n; ++i) {
      double row = 0;
      for (int j : {i - 3, i - 1, i + 1, i + 3})
        if (j >= 0 && j < n) {
          const double v = off(rng);
          t.emplace_back(i, j, v);
          row += std::abs(v);
        }
      t.emplace_back(i, i, row + 0.5);
    }
    M_.resize(n, n);
    M_.setFromTriplets(t.begin(), t.end());
    M_.makeCompressed();
    q_.resize(n);
    for (auto& v : q_) v = q(rng);
  }
  int dimension() const override { return static_cast<int>(q_.size()); }
  const Eigen::VectorXd& lower() const override { return l_; }
  const Eigen::VectorXd& upper() const override { return u_; }
  void evaluate(const Eigen::VectorXd& z, Eigen::VectorXd& F) const override { F = M_ * z + q_; }
  void jacobian(const Eigen::VectorXd&, Eigen::SparseMatrix<double>& J) const override { J = M_; }
  Eigen::SparseMatrix<double> jacobian_pattern() const override { return M_; }

 private:
  Eigen::SparseMatrix<double> M_;
  Eigen::VectorXd q_, l_, u_;
};

double residual_of(const cs::Mcp& p, const Eigen::VectorXd& z) {
  Eigen::VectorXd F, r;
  p.evaluate(z, F);
  cs::natural_residual(z, F, p.lower(), p.upper(), r);
  return r.lpNorm<Eigen::Infinity>();
}

// The constrained swap of data/robots at horizon T with the total time fixed (dt = 5 / T).
cp::CompiledGame swap_at(int T) {
  cp::Game game = cp::load_game(coordkit::test::data_path("robots/swap_2d.yaml"));
  game.horizon = T;
  cp::CompileOptions o;
  o.formulation = cp::Formulation::Constrained;
  o.parameters.emplace_back("dt", 5.0 / T);
  return cp::compile(game, o);
}

// A planner's guess: a on an arc through y > 0, b through y < 0, velocities along the arcs,
// controls and multipliers 0 (the dynamics do not hold there).
Eigen::VectorXd arc_guess(const cp::CompiledGame& g, int unknowns) {
  Eigen::VectorXd z = Eigen::VectorXd::Zero(unknowns);
  const double pi = std::acos(-1.0), T = g.horizon(), duration = 5.0;
  for (size_t v = 0; v < g.num_variables(); ++v) {
    const auto& info = g.variables()[v];
    if (info.kind != cp::VariableInfo::Kind::State) continue;
    const double sign = info.agent == 0 ? 1.0 : -1.0, s = (info.stage - 1) / T;
    double value = 0;
    if (info.name == "px") value = sign * (4 * s - 2);
    if (info.name == "py") value = sign * (0.1 + 0.8 * std::sin(pi * s));
    if (info.name == "vx") value = sign * 4 / duration;
    if (info.name == "vy") value = sign * 0.8 * pi / duration * std::cos(pi * s);
    z(static_cast<long>(v)) = value;
  }
  return z;
}

}  // namespace

TEST(Smoothing, ReachesTheUniqueSolutionOfAMonotoneLcp) {
  const SparseLcp lcp(400, 11);
  const Eigen::VectorXd z0 = Eigen::VectorXd::Zero(lcp.dimension());
  cs::SemismoothNewtonSettings plain;
  plain.smoothing = cs::SmoothingPhase::Off;
  const auto reference = cs::solve_semismooth_newton(lcp, z0, plain);
  ASSERT_EQ(reference.status, cs::SolveStatus::Solved) << reference.message;
  EXPECT_EQ(reference.smoothing_steps, 0);
  // Auto: 400 bounded components >= smoothing_min_pairs, so the phase runs.
  cs::SemismoothNewtonSettings s;
  ASSERT_GE(cs::bounded_components(lcp), s.smoothing_min_pairs);
  const auto smoothed = cs::solve_semismooth_newton(lcp, z0, s);
  ASSERT_EQ(smoothed.status, cs::SolveStatus::Solved) << smoothed.message;
  EXPECT_GT(smoothed.smoothing_steps, 0);
  EXPECT_LE(residual_of(lcp, smoothed.z), 1e-10);
  EXPECT_LE((smoothed.z - reference.z).lpNorm<Eigen::Infinity>(), 1e-8);
  // Below the threshold Auto is plain FB, step for step.
  s.smoothing_min_pairs = 401;
  const auto below = cs::solve_semismooth_newton(lcp, z0, s);
  EXPECT_EQ(below.smoothing_steps, 0);
  EXPECT_EQ(below.iterations, reference.iterations);
  EXPECT_EQ(below.z, reference.z);
}

TEST(Smoothing, KojimaShindoFromEveryMcplibStart) {
  // MCPLIB's kojshin: solutions (1, 0, 3, 0) and (sqrt(6)/2, 0, 0, 1/2), the second degenerate.
  const auto p = cs::load_problem_file(coordkit::test::data_path("mcp/kojima_shindo.yaml"));
  cs::SemismoothNewtonSettings s;
  s.smoothing = cs::SmoothingPhase::On;
  s.proximal_stages = 0;
  Eigen::Vector4d first(1, 0, 3, 0), second(std::sqrt(6.0) / 2, 0, 0, 0.5);
  ASSERT_EQ(p.starts.size(), 8u);
  for (const auto& start : p.starts) {
    const Eigen::VectorXd z0 = cs::point_over(start, p, 0.0);
    const auto r = cs::solve_semismooth_newton(*p.mcp, z0, s);
    ASSERT_EQ(r.status, cs::SolveStatus::Solved) << start.name << ": " << r.message;
    EXPECT_GT(r.smoothing_steps, 0) << start.name;
    EXPECT_LE(residual_of(*p.mcp, r.z), 1e-10) << start.name;
    const double distance =
        std::min((r.z - first).lpNorm<Eigen::Infinity>(), (r.z - second).lpNorm<Eigen::Infinity>());
    EXPECT_LE(distance, 1e-6) << start.name;
  }
}

TEST(Smoothing, SwapFromAPathGuessInBoundedIterations) {
  for (const int T : {100, 300, 1000}) {
    const cp::CompiledGame g = swap_at(T);
    const cs::GameMcp mcp(g);
    const Eigen::VectorXd z0 = arc_guess(g, mcp.dimension());
    const auto r = cs::solve_with_restarts(mcp, z0, {});
    ASSERT_EQ(r.status, cs::SolveStatus::Solved) << "T = " << T << ": " << r.message;
    EXPECT_EQ(r.attempts, 1) << "T = " << T;
    EXPECT_GT(r.smoothing_steps, 0) << "T = " << T;
    EXPECT_LE(r.total_iterations, 50) << "T = " << T;
    EXPECT_LE(residual_of(mcp, r.z), 1e-10) << "T = " << T;
    if (T != 300) continue;
    // A second solver from the same guess: Ipopt on the team problem reaches the same optimum.
    const long n = static_cast<long>(g.num_variables());
    cs::JointSolveSettings js;
    js.tolerance = 1e-9;
    const auto ip = cs::solve_joint_ipopt(g, z0.head(n), js);
    ASSERT_TRUE(ip.converged) << ip.status;
    auto ws = g.make_workspace();
    std::vector<double> x(r.z.data(), r.z.data() + n), f(g.num_objectives()),
        c(g.num_constraints());
    g.evaluate(x, f, c, ws);
    EXPECT_NEAR(g.team_cost(f), ip.cost, 1e-7 * ip.cost);
    EXPECT_LE((r.z.head(n) - ip.x).lpNorm<Eigen::Infinity>(), 1e-4);
  }
}

TEST(Smoothing, NearMissesOfRandomStartsAreSolvedBySmoothingFromWhereTheyStalled) {
  // The swap at T = 100 as `analyze --horizon 100` runs it (the file's dt and starts), random
  // starts 20..35. FB Newton and both restarts stall on some of them next to a solution (natural
  // residual about 1e-3, where a contact must move between stages); without the near-miss
  // restart they fail, with it they are solved to a root of F whose team cost one of starts 0..35
  // reached without it (no new solution made up by the restart).
  cp::LoadOptions lo;
  lo.horizon = 100;
  const cp::Game game = cp::load_game(coordkit::test::data_path("robots/swap_2d.yaml"), lo);
  const cp::CompiledGame g = cp::compile(game);
  const cs::MultistartSettings ms = coordkit::interval::file_settings(game).analysis.multistart;
  const cs::GameMcp mcp(g);
  cs::SemismoothNewtonSettings off = cs::random_start_settings({});
  off.near_miss_residual = 0;
  cs::RestartingSolver with_restart(mcp, cs::random_start_settings({})), without(mcp, off);
  const long n = static_cast<long>(g.num_variables());
  auto team_cost = [&](const Eigen::VectorXd& z) {
    auto ws = g.make_workspace();
    std::vector<double> x(z.data(), z.data() + n), f(g.num_objectives()), c(g.num_constraints());
    g.evaluate(x, f, c, ws);
    return g.team_cost(f);
  };
  std::vector<double> known_costs, rescued_costs;
  int near_misses = 0;
  for (int i = 0; i <= 35; ++i) {
    const Eigen::VectorXd z0 = cs::start_point(g, ms, i);
    const auto a = without.solve(z0);
    if (a.status == cs::SolveStatus::Solved) {
      known_costs.push_back(team_cost(a.z));
      if (i >= 20) {
        EXPECT_EQ(with_restart.solve(z0).z, a.z) << "start " << i << ": the near-miss restart "
                                                 << "only runs after every other failed";
      }
      continue;
    }
    if (i < 20) continue;
    const auto b = with_restart.solve(z0);
    ++near_misses;
    ASSERT_EQ(b.status, cs::SolveStatus::Solved) << "start " << i << ": " << b.message;
    EXPECT_NE(b.message.find("smoothing restart from a near miss"), std::string::npos) << b.message;
    EXPECT_EQ(b.attempts, 4);  // first solve, penalised and monotone restarts, this one
    EXPECT_LE(residual_of(mcp, b.z), 1e-10);
    rescued_costs.push_back(team_cost(b.z));
  }
  EXPECT_GE(near_misses, 3);
  for (const double c : rescued_costs) {
    const bool known = std::any_of(known_costs.begin(), known_costs.end(),
                                   [&](double k) { return std::abs(k - c) <= 1e-9; });
    EXPECT_TRUE(known) << "team cost " << c << " was not reached without the restart";
  }
}
