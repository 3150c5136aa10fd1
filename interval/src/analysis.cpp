#include "coordkit/interval/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

#include "coordkit/interval/family_coordination.hpp"
#include "coordkit/interval/nominal.hpp"
#include "coordkit/solvers/game_mcp.hpp"
#include "coordkit/solvers/parallel_for.hpp"

namespace coordkit::interval {

const char* to_string(Search s) {
  return s == Search::Multistart ? "multistart" : s == Search::Deflation ? "deflation" : "both";
}

const char* to_string(Coalitions c) {
  return c == Coalitions::Team ? "team" : c == Coalitions::Pairs ? "pairs" : "all";
}

const char* to_string(CoordinationCost c) {
  switch (c) {
    case CoordinationCost::Length:
      return "length";
    case CoordinationCost::Constant:
      return "constant";
    case CoordinationCost::SquaredLength:
      return "squared-length";
  }
  return "?";
}

namespace {
size_t family_size(Family f, int T) {
  return f == Family::Contiguous ? static_cast<size_t>(T) * static_cast<size_t>(T + 1) / 2
                                 : (size_t{1} << T) - 1;
}
}  // namespace

std::string CoordinationSettings::validate(int horizon) const {
  if (family == Family::AllSubsets && horizon > 16)
    return "family all-subsets needs T <= 16, the horizon is " + std::to_string(horizon);
  if (!(cost_scale > 0)) return "cost_scale = " + std::to_string(cost_scale) + " must be > 0";
  if (!(pays_threshold > 0 && pays_threshold < 1))
    return "pays_threshold = " + std::to_string(pays_threshold) + " must be in (0, 1)";
  if (q && !nominal_q.empty()) return "give q or nominal_q, not both";
  if (q) {
    if (q->size() != family_size(family, horizon))
      return "q has " + std::to_string(q->size()) + " entries, the family has " +
             std::to_string(family_size(family, horizon));
    for (double v : *q)
      if (!(v >= 0)) return "q must be nonnegative";
  }
  return {};
}

std::vector<std::vector<int>> family_sets(Family family, int T) {
  std::vector<std::vector<int>> sets;
  if (family == Family::Contiguous) {
    for (const Interval& I : contiguous_intervals(T)) {
      std::vector<int> st;
      for (int t = I.start; t <= I.end; ++t) st.push_back(t);
      sets.push_back(st);
    }
  } else {
    for (std::uint32_t mask = 1; mask < (1u << T); ++mask) {
      std::vector<int> st;
      for (int t = 0; t < T; ++t)
        if ((mask >> t) & 1u) st.push_back(t + 1);
      sets.push_back(st);
    }
  }
  return sets;
}

double coordination_cost(const CoordinationSettings& s, size_t size) {
  const double n = static_cast<double>(size);
  return s.cost_scale * (s.cost == CoordinationCost::Length     ? n
                         : s.cost == CoordinationCost::Constant ? 1.0
                                                                : n * n);
}

std::string EquilibriaSettings::validate() const {
  if (starts < 0) return "coordinated_starts = " + std::to_string(starts) + " must be >= 0";
  return {};
}

std::string AnalysisSettings::validate(int horizon) const {
  if (auto e = multistart.validate(); !e.empty()) return e;
  if (auto e = equilibria.validate(); !e.empty()) return e;
  if (auto e = deflation.validate(); !e.empty()) return e;
  if (auto e = classification().validate(); !e.empty()) return e;
  return coordination.validate(horizon);
}

classify::ClassificationSettings AnalysisSettings::classification() const {
  classify::ClassificationSettings c;
  c.second_order = second_order;
  c.activity = activity;
  c.team_kkt = team_kkt;
  c.cone = cone;
  c.family = coordination.family;
  c.whole_horizon_first = whole_horizon_first;
  return c;
}

ClassifiedSolution classify_solution(const problems::CompiledGame& game, const Eigen::VectorXd& z,
                                     const AnalysisSettings& settings) {
  return classify::classify_solution(game, z, settings.classification());
}

namespace {

// Every solution classified, on `threads` threads (independent; results by solution index).
std::vector<ClassifiedSolution> classify_all(const problems::CompiledGame& game,
                                             const std::vector<solvers::DistinctSolution>& sols,
                                             const classify::ClassificationSettings& cls,
                                             int threads, const solvers::MultistartSettings& ms) {
  std::vector<ClassifiedSolution> out(sols.size());
  solvers::parallel_for(
      sols.size(), threads, [] { return 0; },
      [&](int, size_t i) {
        if (!ms.cancelled()) out[i] = classify::classify_solution(game, sols[i].z, cls);
      });
  if (ms.cancelled()) throw solvers::Cancelled();
  return out;
}

// The given starts after the random ones (the numbering of the random starts' solutions stays);
// mirror images of what they add, as for the others.
void solve_given_starts(const problems::CompiledGame& game, const AnalysisSettings& settings,
                        Analysis& a) {
  if (settings.given_starts.empty()) return;
  const solvers::GameMcp mcp(game);
  solvers::RestartingSolver solver(mcp, settings.multistart.newton);
  const size_t before = a.multistart.solutions.size();
  for (const Eigen::VectorXd& z0 : settings.given_starts) {
    const auto [r, id] =
        solvers::add_given_start(game, settings.multistart, solver, z0, a.multistart);
    const bool non_finite = r.status == solvers::SolveStatus::Solved && id < 0;
    a.given.push_back({non_finite ? solvers::kNonFiniteCost : solvers::to_string(r.status),
                       r.message, r.total_iterations, r.iterations, r.smoothing_steps, r.attempts,
                       r.seconds, id});
  }
  if (a.multistart.solutions.size() == before) return;
  if (settings.multistart.symmetry_completion)
    a.multistart.mirror_solutions_added +=
        solvers::complete_symmetry(game, settings.multistart, a.multistart);
  solvers::link_mirrors(game, settings.multistart, a.multistart);
}

}  // namespace

std::vector<double> hit_weights(const solvers::MultistartResult& m) {
  std::vector<double> w(m.solutions.size());
  for (size_t id = 0; id < w.size(); ++id) {
    const auto& s = m.solutions[id];
    int hits = s.hits;
    for (int k : s.mirrors) hits = std::max(hits, m.solutions[static_cast<size_t>(k)].hits);
    w[id] = std::max(1, hits);
  }
  return w;
}

std::vector<double> nominal_distribution(const problems::CompiledGame& game,
                                         const std::string& text, const Analysis& a,
                                         const std::vector<std::vector<int>>& coalitions,
                                         const std::vector<std::vector<int>>& sets) {
  const int ref = reference_solution(a);
  const Eigen::VectorXd x =
      ref < 0 ? Eigen::VectorXd()
              : Eigen::VectorXd(a.multistart.solutions[static_cast<size_t>(ref)].z.head(
                    static_cast<Eigen::Index>(game.num_variables())));
  std::vector<double> q = nominal_values(game, text, coalitions, sets, x);
  double sum = 0;
  for (double v : q) sum += v;
  for (double& v : q) v /= sum;
  return q;
}

int reference_solution(const Analysis& a) {
  int best = -1;
  for (size_t id = 0; id < a.classified.size(); ++id) {
    if (!a.classified[id].agents_pass()) continue;
    if (best < 0 || a.multistart.solutions[id].team_cost <
                        a.multistart.solutions[static_cast<size_t>(best)].team_cost)
      best = static_cast<int>(id);
  }
  return best;
}

Analysis run_analysis(const problems::CompiledGame& game, const AnalysisSettings& settings,
                      const std::function<void(int, int)>& progress) {
  if (const std::string e = settings.validate(game.horizon()); !e.empty())
    throw std::invalid_argument("analysis settings: " + e);
  // nominal_q's names and, with distance 0, its values on every set: refused before the search.
  if (const auto& nq = settings.coordination.nominal_q; !nq.empty()) {
    std::vector<int> everyone(game.num_agents());
    for (size_t i = 0; i < everyone.size(); ++i) everyone[i] = static_cast<int>(i);
    nominal_values(game, nq, {everyone}, family_sets(settings.coordination.family, game.horizon()),
                   Eigen::VectorXd());
  }
  Analysis a;
  a.settings = settings;
  if (settings.search != Search::Deflation) {
    solvers::MultistartSettings ms = settings.multistart;
    if (ms.distribution.around_given) ms.distribution.centres = settings.given_starts;
    a.multistart = solvers::run_multistart(game, ms, progress);
  } else {
    a.multistart.good_turing = std::numeric_limits<double>::quiet_NaN();  // no random hits to count
  }
  if (settings.search != Search::Multistart) {
    a.deflation =
        solvers::run_deflation(game, settings.multistart, settings.deflation, a.multistart);
    if (settings.multistart.symmetry_completion)
      a.multistart.mirror_solutions_added +=
          solvers::complete_symmetry(game, settings.multistart, a.multistart);
    solvers::link_mirrors(game, settings.multistart, a.multistart);
  }
  a.multistart.ranks = solvers::process_count(settings.multistart.processes);
  if (settings.multistart.cancelled()) throw solvers::Cancelled();
  solve_given_starts(game, settings, a);
  const int threads = solvers::usable_threads(settings.multistart.threads);
  {
    std::vector<Eigen::VectorXd> points;
    for (const auto& sol : a.multistart.solutions) points.push_back(sol.z);
    // Each point's local dimension (a sparse factorisation each) on the threads, one MCP each.
    std::vector<int> dimensions(points.size());
    solvers::parallel_for(
        points.size(), threads, [&] { return solvers::GameMcp(game); },
        [&](const solvers::GameMcp& mcp, size_t k) {
          dimensions[k] = solvers::local_dimension(mcp, points[k]);
        });
    a.solution_sets =
        solvers::solution_sets(solvers::GameMcp(game), points,
                               10 * settings.multistart.newton.tolerance, std::move(dimensions));
  }
  const int T = game.horizon();
  int inexact = 0, degenerate = 0;
  std::string reason;
  const classify::ClassificationSettings cls = settings.classification();
  a.classified = classify_all(game, a.multistart.solutions, cls, threads, settings.multistart);
  for (const auto& c : a.classified) {
    degenerate += c.active.degenerate() ? 1 : 0;
    if (!c.exact) {
      ++inexact;
      if (reason.empty()) reason = c.inconclusive_reason;
    }
  }
  a.classified_second_order = inexact == 0;
  if (inexact)
    a.classification_note =
        std::to_string(inexact) +
        " solutions have a test on the critical cone that could not be decided exactly (" + reason +
        "); an undecided test counts as not positive definite";
  else if (degenerate)
    a.classification_note = std::to_string(degenerate) +
                            " solutions have weakly active constraints or bounds; their critical "
                            "cones were decided exactly";

  // The family, its members and the coordination problem over the intervals with members.
  const auto& cs = settings.coordination;
  const std::vector<std::vector<int>> family = family_sets(cs.family, T);
  const double q_uniform = 1.0 / static_cast<double>(family.size());
  std::vector<double> nominal;
  if (!cs.nominal_q.empty()) {
    std::vector<int> everyone(game.num_agents());
    for (size_t i = 0; i < everyone.size(); ++i) everyone[i] = static_cast<int>(i);
    nominal = nominal_distribution(game, cs.nominal_q, a, {everyone}, family);
  }
  const std::vector<double> hit_weight = hit_weights(a.multistart);
  for (size_t k = 0; k < family.size(); ++k) {
    IntervalResult r;
    r.stages = family[k];
    if (cs.family == Family::Contiguous) {
      r.start = r.stages.front();
      r.end = r.stages.back();
    }
    r.c = coordination_cost(cs, r.stages.size());
    r.q = !nominal.empty() ? nominal[k] : cs.q ? (*cs.q)[k] : q_uniform;
    double sum = 0, weight = 0;
    for (size_t id = 0; id < a.classified.size(); ++id) {
      const ClassifiedSolution& c = a.classified[id];
      if (!c.agents_pass()) continue;
      bool member;
      if (cs.family == Family::Contiguous) {
        member = r.end <= c.contiguous_end[static_cast<size_t>(r.start)];
      } else {
        std::uint32_t mask = 0;
        for (int t : r.stages) mask |= 1u << (t - 1);
        member = c.subsets[mask];
      }
      if (!member) continue;
      r.members.push_back(static_cast<int>(id));
      const double w = cs.weight_by_hits ? hit_weight[id] : 1.0;
      sum += w * a.multistart.solutions[id].team_cost;
      weight += w;
    }
    r.excluded = r.members.empty();
    if (!r.excluded) r.fbar = sum / weight;
    a.intervals.push_back(std::move(r));
  }
  if (auto sol = solve_family(a.intervals, cs.pays_threshold)) {
    for (size_t k = 0; k < a.intervals.size(); ++k) a.intervals[k].p = sol->p[k];
    a.coordination_objective = sol->objective;
    a.coordination_kkt_residual = sol->kkt_residual;
    a.coordination_multiplier = sol->multiplier;
    a.coordination_solved = true;
    a.price = std::move(sol->price);
  }
  if (settings.miscoordination_profiles > 0 && game.num_agents() > 1) {
    Miscoordination m =
        miscoordination(game, a, settings.miscoordination_profiles, settings.multistart.seed);
    if (!m.solutions.empty()) a.miscoordination = std::move(m);
  }
  if (settings.equilibria.active()) a.equilibria = coordinated_equilibria(game, settings, a);
  return a;
}

}  // namespace coordkit::interval
