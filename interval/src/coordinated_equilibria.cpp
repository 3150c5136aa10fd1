#include "coordkit/interval/coordinated_equilibria.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <numeric>
#include <stdexcept>

#include "coordkit/interval/analysis.hpp"
#include "coordkit/interval/family_coordination.hpp"
#include "coordkit/interval/nominal.hpp"
#include "coordkit/solvers/exchange.hpp"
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
  // Warm starts are many (every game solution, in every set) and cheap to drop: the random
  // starts' settings, without proximal stages or smoothing (with them a failing warm start of
  // the four drones could take its whole max_seconds).
  solvers::RestartingSolver warm(mcp, solvers::random_start_settings(ms.newton));
  solvers::RestartingSolver random(mcp, solvers::random_start_settings(ms.newton));
  const auto n = static_cast<Eigen::Index>(game.num_variables());
  auto ws = game.make_workspace();
  std::vector<double> f(game.num_objectives()), c(game.num_constraints());

  // A start's solve (counted = true: a hit) or a deflated root's polish (no hit); true when it
  // is a new equilibrium.
  auto add = [&](solvers::SemismoothNewtonResult&& r, int from_solution, int random_start,
                 bool counted = true) {
    set.solves += r.attempts;
    if (r.status != solvers::SolveStatus::Solved) {
      if (counted) ++set.failed;
      return false;
    }
    const Eigen::VectorXd x = r.z.head(n);
    for (auto& e : set.equilibria)
      if ((e.z.head(n) - x).lpNorm<Eigen::Infinity>() <=
          ms.duplicate_tolerance * std::max(1.0, e.z.head(n).lpNorm<Eigen::Infinity>())) {
        if (!counted) return false;
        ++e.hits;
        ++set.converged;
        if (e.first_random_start < 0) e.first_random_start = random_start;
        return false;
      }
    game.evaluate(std::span<const double>(x.data(), static_cast<size_t>(n)), f, c, ws);
    CoordinatedEquilibrium e;
    e.team_cost = game.team_cost(f);
    for (size_t i = 0; i < game.num_agents(); ++i)
      e.agent_costs.push_back(f[static_cast<size_t>(game.objective_of(static_cast<int>(i)))]);
    if (!std::isfinite(e.team_cost)) {
      if (counted) ++set.failed;
      return false;
    }
    if (counted) ++set.converged;
    e.z = std::move(r.z);
    e.hits = counted ? 1 : 0;
    e.from_solution = from_solution;
    e.first_random_start = random_start;
    e.residual = r.natural_residual;
    e.iterations = r.total_iterations;
    set.equilibria.push_back(std::move(e));
    return true;
  };
  const auto& solutions = analysis.multistart.solutions;
  for (size_t k = 0; k < solutions.size(); ++k)
    add(warm.solve(mcp.from_game_point(solutions[k].z)), static_cast<int>(k), -1);
  for (int k = 0; k < settings.equilibria.starts; ++k) {
    if (ms.cancelled()) throw solvers::Cancelled();
    add(random.solve(mcp.from_game_point(solvers::start_point(game, ms, k))), -1, k);
  }
  // search: deflation or both: deflated searches from the first deflation starts, as for the
  // game (solvers/multistart.hpp): each root, polished by the undeflated solver, is deflated and
  // the search goes on from the same start until it finds nothing new.
  if (settings.search != Search::Multistart) {
    const auto& d = settings.deflation;
    for (int k = 0; k < d.starts; ++k) {
      if (ms.cancelled()) throw solvers::Cancelled();
      const Eigen::VectorXd z0 = mcp.from_game_point(solvers::start_point(game, ms, k));
      for (int found = 0; found < d.max_deflations; ++found) {
        solvers::Deflation deflation;
        deflation.power = d.power;
        deflation.shift = d.shift;
        deflation.dimensions = d.all_variables ? -1 : static_cast<int>(n);
        for (const auto& e : set.equilibria) deflation.roots.push_back(e.z);
        auto r = solvers::solve_semismooth_newton(mcp, z0, ms.newton, &deflation);
        set.solves += r.attempts;
        if (r.status != solvers::SolveStatus::Solved || !add(warm.solve(r.z), -1, -1, false)) break;
      }
    }
  }
  const auto cls = settings.classification();
  for (size_t k = 0; k < set.equilibria.size(); ++k) {
    auto& e = set.equilibria[k];
    for (size_t id = 0; id < solutions.size() && e.solution < 0; ++id)
      if ((solutions[id].z.head(n) - e.z.head(n)).lpNorm<Eigen::Infinity>() <=
          ms.duplicate_tolerance * std::max(1.0, e.z.head(n).lpNorm<Eigen::Infinity>()))
        e.solution = static_cast<int>(id);
    e.verdict = classify::classify_partial_equilibrium(mcp, e.z, cls);
    if (e.verdict.passes()) set.members.push_back(static_cast<int>(k));
  }
  return set;
}

// A set's outcome as bytes and back (its coalition and stages are known everywhere).
void put(solvers::ByteWriter& w, const CoordinatedSet& s) {
  w.put(s.converged);
  w.put(s.failed);
  w.put(s.solves);
  w.put(s.members.size());
  for (int m : s.members) w.put(m);
  w.put(s.equilibria.size());
  for (const auto& e : s.equilibria) {
    w.put(e.z);
    w.put(e.hits);
    w.put(e.from_solution);
    w.put(e.first_random_start);
    w.put(e.solution);
    w.put(e.team_cost);
    w.put(Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(
        e.agent_costs.data(), static_cast<Eigen::Index>(e.agent_costs.size()))));
    w.put(e.residual);
    w.put(e.iterations);
    const auto& v = e.verdict;
    w.put(v.threshold);
    w.put(v.coalition);
    w.put(v.agents.size());
    for (const auto& b : v.agents) w.put(b);
    w.put(v.exact);
    w.put(v.inconclusive_reason);
  }
}

CoordinatedSet get(solvers::ByteReader& r) {
  CoordinatedSet s;
  s.converged = r.get<int>();
  s.failed = r.get<int>();
  s.solves = r.get<int>();
  s.members.resize(r.get<size_t>());
  for (int& m : s.members) m = r.get<int>();
  s.equilibria.resize(r.get<size_t>());
  for (auto& e : s.equilibria) {
    e.z = r.get_vector();
    e.hits = r.get<int>();
    e.from_solution = r.get<int>();
    e.first_random_start = r.get<int>();
    e.solution = r.get<int>();
    e.team_cost = r.get<double>();
    const Eigen::VectorXd costs = r.get_vector();
    e.agent_costs.assign(costs.data(), costs.data() + costs.size());
    e.residual = r.get<double>();
    e.iterations = r.get<int>();
    auto& v = e.verdict;
    v.threshold = r.get<double>();
    v.coalition = r.get<classify::BlockEvidence>();
    v.agents.resize(r.get<size_t>());
    for (auto& b : v.agents) b = r.get<classify::BlockEvidence>();
    v.exact = r.get<bool>();
    v.inconclusive_reason = r.get_string();
  }
  return s;
}

// The coalitions of the setting, each sorted: the team; every pair, then the team; or every
// subset of two or more agents by size, then in lexicographic order.
std::vector<std::vector<int>> coalitions_of(Coalitions which, int agents) {
  if (which == Coalitions::All && agents > kMaxCoalitionAgents)
    throw std::invalid_argument("coalitions: all over " + std::to_string(agents) +
                                " agents makes " + std::to_string((1LL << agents) - agents - 1) +
                                " coalitions: at most " + std::to_string(kMaxCoalitionAgents) +
                                " agents (coalitions: pairs works for any number)");
  std::vector<int> team(static_cast<size_t>(agents));
  std::iota(team.begin(), team.end(), 0);
  if (which == Coalitions::Team || agents < 2) return {team};
  std::vector<std::vector<int>> out;
  if (which == Coalitions::Pairs) {
    for (int a = 0; a < agents; ++a)
      for (int b = a + 1; b < agents; ++b) out.push_back({a, b});
    if (agents > 2) out.push_back(team);
    return out;
  }
  for (int size = 2; size <= agents; ++size)
    for (std::uint32_t mask = 1; mask < (1u << agents); ++mask) {
      if (std::popcount(mask) != size) continue;
      std::vector<int> c;
      for (int i = 0; i < agents; ++i)
        if ((mask >> i) & 1u) c.push_back(i);
      out.push_back(c);
    }
  std::stable_sort(out.begin(), out.end(), [](const auto& x, const auto& y) {
    return x.size() != y.size() ? x.size() < y.size() : x < y;
  });
  return out;
}

// The factor of c_S for coalition C: 1 for the team alone (the paper's c_S); with coalitions the
// sum of the link costs of C's pairs (1 for a pair not listed), or |C| without links.
double coalition_factor(const problems::CompiledGame& game, const CoordinationSettings& cs,
                        Coalitions which, const std::vector<int>& c) {
  if (which == Coalitions::Team) return 1.0;
  if (cs.links.empty()) return static_cast<double>(c.size());
  auto index = [&](const std::string& name) {
    const auto& a = game.agents();
    const auto it = std::find(a.begin(), a.end(), name);
    if (it == a.end()) throw std::invalid_argument("links: unknown agent '" + name + "'");
    return static_cast<int>(it - a.begin());
  };
  double sum = 0;
  for (size_t x = 0; x < c.size(); ++x)
    for (size_t y = x + 1; y < c.size(); ++y) {
      double cost = 1.0;
      for (const auto& l : cs.links) {
        const int a = index(l.a), b = index(l.b);
        if ((a == c[x] && b == c[y]) || (a == c[y] && b == c[x])) cost = l.cost;
      }
      sum += cost;
    }
  return sum;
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
  const Coalitions which = settings.equilibria.coalitions;
  out.coalitions = coalitions_of(which, static_cast<int>(game.num_agents()));
  // Every (C, S): coalition by coalition, each over the family in its order.
  const size_t count = out.coalitions.size() * family.size();
  out.sets.resize(count);
  const int threads = solvers::usable_threads(settings.multistart.threads);
  // Under mpirun each process searches its share of the (C, S) on its threads, then every
  // process receives every set's outcome (exact bytes), so all hold the same.
  const solvers::ProcessGroup* processes = settings.multistart.processes;
  std::mutex progress_mutex;
  int done = 0;
  const int mine = static_cast<int>(solvers::my_share(processes, 0, count).size());
  solvers::parallel_for(
      count, threads, [] { return 0; },
      [&](int, size_t k) {
        if (settings.multistart.cancelled() || !solvers::is_mine(processes, k)) return;
        out.sets[k] = search_set(game, settings, analysis, out.coalitions[k / family.size()],
                                 family[k % family.size()]);
        if (!settings.equilibria.progress) return;
        const std::lock_guard<std::mutex> lock(progress_mutex);
        settings.equilibria.progress(++done, mine);
      });
  if (settings.multistart.cancelled()) throw solvers::Cancelled();
  solvers::exchange(
      processes, 0, count, [&](solvers::ByteWriter& w, size_t k) { put(w, out.sets[k]); },
      [&](solvers::ByteReader& r, size_t k) {
        out.sets[k] = get(r);
        out.sets[k].coalition = out.coalitions[k / family.size()];
        out.sets[k].stages = family[k % family.size()];
      });
  std::vector<double> factor;
  for (const auto& c : out.coalitions) factor.push_back(coalition_factor(game, cs, which, c));
  std::vector<double> nominal;  // q over every (C, S) from the expression, normalised
  if (!cs.nominal_q.empty()) {
    nominal = nominal_distribution(game, cs.nominal_q, analysis, out.coalitions, family);
  }

  for (size_t k = 0; k < out.sets.size(); ++k) {
    auto& s = out.sets[k];
    s.c = coordination_cost(cs, s.stages.size()) * factor[k / family.size()];
    // q over the (C, S): the family's q (uniform by default) shared equally by the coalitions.
    s.q = !nominal.empty()
              ? nominal[k]
              : (cs.q ? (*cs.q)[k % family.size()] : 1.0 / static_cast<double>(family.size())) /
                    static_cast<double>(out.coalitions.size());
    double sum = 0, weight = 0;
    for (int m : s.members) {
      const auto& e = s.equilibria[static_cast<size_t>(m)];
      const double w = cs.weight_by_hits ? std::max(1, e.hits) : 1.0;
      sum += w * e.team_cost;
      weight += w;
    }
    s.excluded = s.members.empty();
    if (!s.excluded) s.fbar = sum / weight;
  }
  if (auto sol = solve_family(out.sets, cs.pays_threshold)) {
    for (size_t k = 0; k < out.sets.size(); ++k) out.sets[k].p = sol->p[k];
    out.objective = sol->objective;
    out.multiplier = sol->multiplier;
    out.kkt_residual = sol->kkt_residual;
    out.solved = true;
    out.price = std::move(sol->price);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  return out;
}

}  // namespace coordkit::interval
