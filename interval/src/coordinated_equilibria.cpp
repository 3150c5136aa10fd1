#include "coordkit/interval/coordinated_equilibria.hpp"

#include <chrono>
#include <cmath>
#include <numeric>

#include "coordkit/interval/analysis.hpp"
#include "coordkit/solvers/parallel_for.hpp"
#include "coordkit/solvers/partial_game_mcp.hpp"

namespace coordkit::interval {

namespace {

// One set's search: the game's solutions as warm starts, then the random starts; duplicates (in
// the decision variables) merged; every distinct equilibrium classified by its own tests.
CoordinatedSet search_set(const problems::CompiledGame& game, const AnalysisSettings& settings,
                          const Analysis& analysis, std::vector<int> coalition,
                          std::vector<int> stages) {
  CoordinatedSet set;
  set.coalition = coalition;
  set.stages = stages;
  const solvers::PartialGameMcp mcp(game, std::move(coalition), std::move(stages));
  const auto& ms = settings.multistart;
  solvers::RestartingSolver warm(mcp, ms.newton);
  solvers::RestartingSolver random(mcp, solvers::random_start_settings(ms.newton));
  const auto n = static_cast<Eigen::Index>(game.num_variables());
  auto ws = game.make_workspace();
  std::vector<double> f(game.num_objectives()), c(game.num_constraints());

  auto add = [&](solvers::SemismoothNewtonResult&& r, int from_solution, int random_start) {
    set.solves += r.attempts;
    if (r.status != solvers::SolveStatus::Solved) {
      ++set.failed;
      return;
    }
    const Eigen::VectorXd x = r.z.head(n);
    for (auto& e : set.equilibria)
      if ((e.z.head(n) - x).lpNorm<Eigen::Infinity>() <=
          ms.duplicate_tolerance * std::max(1.0, e.z.head(n).lpNorm<Eigen::Infinity>())) {
        ++e.hits;
        ++set.converged;
        if (e.first_random_start < 0) e.first_random_start = random_start;
        return;
      }
    game.evaluate(std::span<const double>(x.data(), static_cast<size_t>(n)), f, c, ws);
    CoordinatedEquilibrium e;
    e.team_cost = game.team_cost(f);
    for (size_t i = 0; i < game.num_agents(); ++i)
      e.agent_costs.push_back(f[static_cast<size_t>(game.objective_of(static_cast<int>(i)))]);
    if (!std::isfinite(e.team_cost)) {
      ++set.failed;
      return;
    }
    ++set.converged;
    e.z = std::move(r.z);
    e.hits = 1;
    e.from_solution = from_solution;
    e.first_random_start = random_start;
    e.residual = r.natural_residual;
    e.iterations = r.total_iterations;
    set.equilibria.push_back(std::move(e));
  };
  const auto& solutions = analysis.multistart.solutions;
  for (size_t k = 0; k < solutions.size(); ++k)
    add(warm.solve(mcp.from_game_point(solutions[k].z)), static_cast<int>(k), -1);
  for (int k = 0; k < settings.equilibria.starts; ++k) {
    if (ms.cancelled()) throw solvers::Cancelled();
    add(random.solve(mcp.from_game_point(solvers::start_point(game, ms, k))), -1, k);
  }
  const auto cls = settings.classification();
  for (size_t k = 0; k < set.equilibria.size(); ++k) {
    auto& e = set.equilibria[k];
    e.verdict = classify::classify_partial_equilibrium(mcp, e.z, cls);
    if (e.verdict.passes()) set.members.push_back(static_cast<int>(k));
  }
  return set;
}

}  // namespace

CoordinatedEquilibria coordinated_equilibria(const problems::CompiledGame& game,
                                             const AnalysisSettings& settings,
                                             const Analysis& analysis) {
  const auto began = std::chrono::steady_clock::now();
  CoordinatedEquilibria out;
  out.random_starts = settings.equilibria.starts;
  out.warm_starts = static_cast<int>(analysis.multistart.solutions.size());
  const auto& cs = settings.coordination;
  const auto family = family_sets(cs.family, game.horizon());
  std::vector<int> everyone(game.num_agents());
  std::iota(everyone.begin(), everyone.end(), 0);
  out.sets.resize(family.size());
  const int threads = solvers::usable_threads(settings.multistart.threads);
  solvers::parallel_for(
      family.size(), threads, [] { return 0; },
      [&](int, size_t k) {
        if (!settings.multistart.cancelled())
          out.sets[k] = search_set(game, settings, analysis, everyone, family[k]);
      });
  if (settings.multistart.cancelled()) throw solvers::Cancelled();

  std::vector<double> cc, qq, ff;
  std::vector<size_t> included;
  for (size_t k = 0; k < out.sets.size(); ++k) {
    auto& s = out.sets[k];
    s.c = coordination_cost(cs, s.stages.size());
    s.q = cs.q ? (*cs.q)[k] : 1.0 / static_cast<double>(family.size());
    double sum = 0, weight = 0;
    for (int m : s.members) {
      const auto& e = s.equilibria[static_cast<size_t>(m)];
      const double w = cs.weight_by_hits ? e.hits : 1.0;
      sum += w * e.team_cost;
      weight += w;
    }
    s.excluded = s.members.empty();
    if (s.excluded) continue;
    s.fbar = sum / weight;
    included.push_back(k);
    cc.push_back(s.c);
    qq.push_back(s.q);
    ff.push_back(s.fbar);
  }
  if (!included.empty()) {
    const CoordinationSolution sol = solve_coordination(cc, qq, ff);
    for (size_t j = 0; j < included.size(); ++j) out.sets[included[j]].p = sol.p[j];
    out.objective = sol.objective;
    out.multiplier = sol.multiplier;
    out.kkt_residual = sol.kkt_residual;
    out.solved = true;
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  return out;
}

}  // namespace coordkit::interval
