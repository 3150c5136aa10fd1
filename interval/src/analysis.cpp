#include "coordkit/interval/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "coordkit/classify/definiteness.hpp"

namespace coordkit::interval {

const char* to_string(Family f) { return f == Family::Contiguous ? "contiguous" : "all-subsets"; }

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
  if (q) {
    if (q->size() != family_size(family, horizon))
      return "q has " + std::to_string(q->size()) + " entries, the family has " +
             std::to_string(family_size(family, horizon));
    for (double v : *q)
      if (!(v >= 0)) return "q must be nonnegative";
  }
  return {};
}

std::string AnalysisSettings::validate(int horizon) const {
  if (auto e = multistart.validate(); !e.empty()) return e;
  if (auto e = second_order.validate(); !e.empty()) return e;
  return coordination.validate(horizon);
}

classify::StageVariables stage_variables(const problems::CompiledGame& game) {
  classify::StageVariables s(static_cast<size_t>(game.horizon()) + 1);
  for (size_t v = 0; v < game.num_variables(); ++v) {
    const auto& info = game.variables()[v];
    if (info.kind == problems::VariableInfo::Kind::Control)
      s[static_cast<size_t>(info.stage)].push_back(static_cast<int>(v));
  }
  return s;
}

ClassifiedSolution classify_solution(const problems::CompiledGame& game, const Eigen::VectorXd& z,
                                     const AnalysisSettings& settings) {
  const int n = static_cast<int>(game.num_variables()), T = game.horizon();
  auto ws = game.make_workspace();
  std::vector<double> x(z.data(), z.data() + n), y(z.data() + n, z.data() + z.size());
  std::vector<double> h(game.hessian_pattern().nnz());
  game.weighted_hessian(x, std::vector<double>(game.num_objectives(), 1.0), y, h, ws);
  const Eigen::MatrixXd H = problems::to_dense(game.hessian_pattern(), h, true);
  std::vector<std::vector<int>> agents;
  for (size_t i = 0; i < game.num_agents(); ++i)
    agents.push_back(game.agent_variables(static_cast<int>(i)));
  ClassifiedSolution c;
  c.verdict = classify::classify_joint(H, agents, settings.second_order);
  // In a general-sum game each agent's block comes from its own objective.
  if (!game.is_team_game()) {
    for (size_t i = 0; i < game.num_agents(); ++i) {
      game.lagrangian_hessian(static_cast<int>(i), x, y, h, ws);
      const Eigen::MatrixXd Hi = problems::to_dense(game.hessian_pattern(), h, true);
      c.verdict.agents[i].min_eigenvalue = classify::definiteness_on(Hi, agents[i]).min_eigenvalue;
      c.verdict.agents[i].positive_definite =
          c.verdict.agents[i].min_eigenvalue > c.verdict.threshold;
    }
  }
  const bool agents_ok =
      std::all_of(c.verdict.agents.begin(), c.verdict.agents.end(),
                  [](const classify::BlockEvidence& b) { return b.positive_definite; });
  const auto stages = stage_variables(game);
  if (settings.coordination.family == Family::Contiguous) {
    c.contiguous_end = classify::contiguous_coordination(H, stages, c.verdict.threshold);
    if (agents_ok) {
      for (int s = 1; s <= T; ++s) {
        const int e = c.contiguous_end[static_cast<size_t>(s)];
        if (e < s || (s > 1 && c.contiguous_end[static_cast<size_t>(s) - 1] >= e)) continue;
        std::vector<int> set;
        for (int t = s; t <= e; ++t) set.push_back(t);
        c.maximal_sets.push_back(set);
      }
    }
  } else {
    c.subsets = classify::subset_coordination(H, stages, c.verdict.threshold);
    if (agents_ok) {
      for (std::uint32_t mask = 1; mask < c.subsets.size(); ++mask) {
        if (!c.subsets[mask]) continue;
        bool maximal = true;
        for (int t = 0; t < T && maximal; ++t)
          if (!((mask >> t) & 1u) && c.subsets[mask | (1u << t)]) maximal = false;
        if (!maximal) continue;
        std::vector<int> set;
        for (int t = 0; t < T; ++t)
          if ((mask >> t) & 1u) set.push_back(t + 1);
        c.maximal_sets.push_back(set);
      }
    }
  }
  for (const auto& set : c.maximal_sets)
    c.maximal_min_eigenvalues.push_back(classify::min_eigenvalue_on_stages(H, stages, set));
  return c;
}

Analysis run_analysis(const problems::CompiledGame& game, const AnalysisSettings& settings,
                      const std::function<void(int, int)>& progress) {
  if (const std::string e = settings.validate(game.horizon()); !e.empty())
    throw std::invalid_argument("analysis settings: " + e);
  Analysis a;
  a.settings = settings;
  a.multistart = solvers::run_multistart(game, settings.multistart, progress);
  const int T = game.horizon();
  a.classified_second_order = game.num_constraints() == 0;
  if (!a.classified_second_order)
    a.classification_note =
        "the game has constraints: classification on the critical cone is not available yet, so "
        "the Hessian of the Lagrangian is tested on all directions (a sufficient test only)";
  for (const auto& sol : a.multistart.solutions)
    a.classified.push_back(classify_solution(game, sol.z, settings));

  // The family, its members and the coordination problem over the intervals with members.
  const auto& cs = settings.coordination;
  std::vector<std::vector<int>> family;
  if (cs.family == Family::Contiguous) {
    for (const Interval& I : contiguous_intervals(T)) {
      std::vector<int> st;
      for (int t = I.start; t <= I.end; ++t) st.push_back(t);
      family.push_back(st);
    }
  } else {
    for (std::uint32_t mask = 1; mask < (1u << T); ++mask) {
      std::vector<int> st;
      for (int t = 0; t < T; ++t)
        if ((mask >> t) & 1u) st.push_back(t + 1);
      family.push_back(st);
    }
  }
  const double q_uniform = 1.0 / static_cast<double>(family.size());
  std::vector<double> cc, qq, ff;
  std::vector<size_t> included;
  for (size_t k = 0; k < family.size(); ++k) {
    IntervalResult r;
    r.stages = family[k];
    if (cs.family == Family::Contiguous) {
      r.start = r.stages.front();
      r.end = r.stages.back();
    }
    const double size = static_cast<double>(r.stages.size());
    r.c = cs.cost_scale * (cs.cost == CoordinationCost::Length     ? size
                           : cs.cost == CoordinationCost::Constant ? 1.0
                                                                   : size * size);
    r.q = cs.q ? (*cs.q)[k] : q_uniform;
    double sum = 0, weight = 0;
    for (size_t id = 0; id < a.classified.size(); ++id) {
      const ClassifiedSolution& c = a.classified[id];
      const bool agents_ok =
          std::all_of(c.verdict.agents.begin(), c.verdict.agents.end(),
                      [](const classify::BlockEvidence& b) { return b.positive_definite; });
      if (!agents_ok) continue;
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
      const double w = cs.weight_by_hits ? a.multistart.solutions[id].hits : 1.0;
      sum += w * a.multistart.solutions[id].team_cost;
      weight += w;
    }
    r.excluded = r.members.empty();
    if (!r.excluded) {
      r.fbar = sum / weight;
      included.push_back(k);
      cc.push_back(r.c);
      qq.push_back(r.q);
      ff.push_back(r.fbar);
    }
    a.intervals.push_back(std::move(r));
  }
  if (!included.empty()) {
    const CoordinationSolution sol = solve_coordination(cc, qq, ff);
    for (size_t j = 0; j < included.size(); ++j) a.intervals[included[j]].p = sol.p[j];
    a.coordination_objective = sol.objective;
    a.coordination_kkt_residual = sol.kkt_residual;
    a.coordination_multiplier = sol.multiplier;
    a.coordination_solved = true;
  }
  return a;
}

}  // namespace coordkit::interval
