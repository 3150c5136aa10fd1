#include "coordkit/interval/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "coordkit/classify/definiteness.hpp"
#include "coordkit/solvers/kkt_residuals.hpp"

namespace coordkit::interval {

const char* to_string(Search s) {
  return s == Search::Multistart ? "multistart" : s == Search::Deflation ? "deflation" : "both";
}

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
  if (auto e = deflation.validate(); !e.empty()) return e;
  if (auto e = second_order.validate(); !e.empty()) return e;
  if (auto e = cone.validate(); !e.empty()) return e;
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

namespace {

// The team Hessian at (x, y) as a sparse matrix with both triangles.
classify::SparseMatrix sparse_hessian(const problems::CompiledGame& g, std::span<const double> h) {
  const auto& p = g.hessian_pattern();
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(2 * p.nnz());
  for (int r = 0; r < p.rows; ++r)
    for (int e = p.row_start[static_cast<size_t>(r)]; e < p.row_start[static_cast<size_t>(r) + 1];
         ++e) {
      const int c = p.col[static_cast<size_t>(e)];
      t.emplace_back(r, c, h[static_cast<size_t>(e)]);
      if (c != r) t.emplace_back(c, r, h[static_cast<size_t>(e)]);
    }
  classify::SparseMatrix H(p.rows, p.cols);
  H.setFromTriplets(t.begin(), t.end());
  return H;
}

// The variables that move when only the controls of `stages` (sorted) do: those controls and
// every state variable (the states follow the linearised dynamics, which are constraints).
std::vector<int> moving_with(const problems::CompiledGame& g, const std::vector<int>& stages) {
  std::vector<int> keep;
  for (size_t v = 0; v < g.num_variables(); ++v) {
    const auto& info = g.variables()[v];
    if (info.kind != problems::VariableInfo::Kind::Control ||
        std::binary_search(stages.begin(), stages.end(), info.stage))
      keep.push_back(static_cast<int>(v));
  }
  return keep;
}

// Second-order tests on the critical cone at (x, y) (classify/cone.hpp): the joint problem on all
// of it, each agent on the directions of its own variables (its own Lagrangian and constraints),
// a set of stages S on the directions that move the controls of S alone.
class ConeClassifier {
 public:
  ConeClassifier(const problems::CompiledGame& g, const std::vector<double>& x,
                 const std::vector<double>& y, const AnalysisSettings& settings,
                 ClassifiedSolution& c)
      : g_(g), x_(x), y_(y), settings_(settings), c_(c) {
    c.on_subspace = true;
    c.active = classify::active_set(g, x, y, solvers::lagrangian_gradient(g, x, y));
    auto ws = g.make_workspace();
    std::vector<double> h(g.hessian_pattern().nnz());
    g.weighted_hessian(x, std::vector<double>(g.num_objectives(), 1.0), y, h, ws);
    const auto rows = classify::active_rows(g, x, c.active);
    team_ = {sparse_hessian(g, h), rows.A, rows.B};
    const double scale =
        std::max(1.0, classify::spectral_radius(team_.H, settings.cone.dense_limit));
    c.verdict.threshold = settings.second_order.relative_tolerance * scale;
  }

  void classify() {
    auto& v = c_.verdict;
    const auto joint = decide(team_);
    v.full = evidence(joint);
    v.agents.clear();
    auto ws = g_.make_workspace();
    std::vector<double> h(g_.hessian_pattern().nnz());
    bool agents_pd = true;
    for (int i = 0; i < static_cast<int>(g_.num_agents()); ++i) {
      std::vector<int> own_constraints;
      for (int j = 0; j < static_cast<int>(g_.num_constraints()); ++j)
        if (g_.in_lagrangian(i, j)) own_constraints.push_back(j);
      g_.lagrangian_hessian(i, x_, y_, h, ws);
      const auto rows = classify::active_rows(g_, x_, c_.active, own_constraints);
      std::vector<int> own = g_.agent_variables(i);
      std::sort(own.begin(), own.end());
      const auto b =
          evidence(decide(classify::restrict_to({sparse_hessian(g_, h), rows.A, rows.B}, own)));
      agents_pd = agents_pd && b.positive_definite;
      v.agents.push_back(b);
    }
    v.solution_class = !agents_pd                 ? classify::SolutionClass::Rejected
                       : v.full.positive_definite ? classify::SolutionClass::Coordinated
                                                  : classify::SolutionClass::Uncoordinated;
  }

  // The test for the stages S (sorted).
  classify::ConeDecision on_stages(const std::vector<int>& stages) {
    return decide(classify::restrict_to(team_, moving_with(g_, stages)));
  }

 private:
  classify::ConeDecision decide(const classify::Cone& cone) {
    auto d = classify::decide_on_cone(cone, c_.verdict.threshold, settings_.cone);
    c_.route = d.route;
    ++c_.cone_tests;
    if (d.answer == classify::ConeAnswer::Inconclusive) {
      c_.exact = false;
      if (c_.inconclusive_reason.empty()) c_.inconclusive_reason = d.reason;
    }
    return d;
  }
  static classify::BlockEvidence evidence(const classify::ConeDecision& d) {
    return {d.sufficient.min_eigenvalue, d.positive_definite()};
  }

  const problems::CompiledGame& g_;
  const std::vector<double>& x_;
  const std::vector<double>& y_;
  const AnalysisSettings& settings_;
  ClassifiedSolution& c_;
  classify::Cone team_;
};

// Membership of the family's sets for a classifier with `pd(stages)`: contiguous intervals by a
// two-pointer sweep (positive definiteness on [s, e] implies it on [s + 1, e]), all subsets with
// pruning (a set is tested only when every one-smaller subset passed).
template <class Test>
void sweep_family(int T, Family family, bool whole_horizon_pd, ClassifiedSolution& c, Test pd) {
  if (family == Family::Contiguous) {
    c.contiguous_end.assign(static_cast<size_t>(T) + 1, 0);
    // Coordinated on the whole horizon (the joint test, known): on every interval too.
    if (whole_horizon_pd) {
      for (int s = 1; s <= T; ++s) c.contiguous_end[static_cast<size_t>(s)] = T;
      return;
    }
    int e = 0;
    for (int s = 1; s <= T; ++s) {
      e = std::max(e, s - 1);  // [s, e] is a sub-interval of [s - 1, e]: known to pass
      std::vector<int> st;
      for (int t = s; t <= e; ++t) st.push_back(t);
      while (e < T) {
        st.push_back(e + 1);
        if (!pd(st)) break;
        ++e;
      }
      c.contiguous_end[static_cast<size_t>(s)] = e;
    }
    return;
  }
  c.subsets.assign(std::size_t{1} << T, false);
  c.subsets[0] = true;
  for (std::uint32_t mask = 1; mask < c.subsets.size(); ++mask) {
    bool candidate = true;
    for (int t = 0; t < T && candidate; ++t)
      if ((mask >> t) & 1u) candidate = c.subsets[mask & ~(1u << t)];
    if (!candidate) continue;
    std::vector<int> st;
    for (int t = 0; t < T; ++t)
      if ((mask >> t) & 1u) st.push_back(t + 1);
    c.subsets[mask] = pd(st);
  }
}

void maximal_sets(const problems::CompiledGame& game, const AnalysisSettings& settings,
                  ClassifiedSolution& c) {
  const int T = game.horizon();
  const bool agents_ok =
      std::all_of(c.verdict.agents.begin(), c.verdict.agents.end(),
                  [](const classify::BlockEvidence& b) { return b.positive_definite; });
  if (!agents_ok) return;
  if (settings.coordination.family == Family::Contiguous) {
    for (int s = 1; s <= T; ++s) {
      const int e = c.contiguous_end[static_cast<size_t>(s)];
      if (e < s || (s > 1 && c.contiguous_end[static_cast<size_t>(s) - 1] >= e)) continue;
      std::vector<int> set;
      for (int t = s; t <= e; ++t) set.push_back(t);
      c.maximal_sets.push_back(set);
    }
  } else {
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

}  // namespace

ClassifiedSolution classify_solution(const problems::CompiledGame& game, const Eigen::VectorXd& z,
                                     const AnalysisSettings& settings) {
  const int n = static_cast<int>(game.num_variables());
  std::vector<double> x(z.data(), z.data() + n), y(z.data() + n, z.data() + z.size());
  ClassifiedSolution c;
  bool any_bound_active = false;
  for (int v = 0; v < n; ++v) {
    const auto& b = game.variables()[static_cast<size_t>(v)].bounds;
    any_bound_active |=
        x[static_cast<size_t>(v)] - b.lower <= 1e-8 || b.upper - x[static_cast<size_t>(v)] <= 1e-8;
  }
  if (game.num_constraints() > 0 || any_bound_active) {
    ConeClassifier cone(game, x, y, settings, c);
    cone.classify();
    if (std::any_of(c.verdict.agents.begin(), c.verdict.agents.end(),
                    [](const classify::BlockEvidence& b) { return !b.positive_definite; })) {
      // Rejected: no set of stages is coordinated.
      if (settings.coordination.family == Family::Contiguous)
        c.contiguous_end.assign(static_cast<size_t>(game.horizon()) + 1, 0);
      else
        c.subsets.assign(std::size_t{1} << game.horizon(), false);
      return c;
    }
    // Moving the controls of every stage moves everything: the joint test is the whole horizon's.
    sweep_family(
        game.horizon(), settings.coordination.family,
        settings.whole_horizon_first && c.verdict.full.positive_definite, c,
        [&](const std::vector<int>& st) { return cone.on_stages(st).positive_definite(); });
    maximal_sets(game, settings, c);
    for (const auto& set : c.maximal_sets)  // the whole horizon's test is the joint one
      c.maximal_min_eigenvalues.push_back(static_cast<int>(set.size()) == game.horizon()
                                              ? c.verdict.full.min_eigenvalue
                                              : cone.on_stages(set).sufficient.min_eigenvalue);
    return c;
  }
  auto ws = game.make_workspace();
  std::vector<double> h(game.hessian_pattern().nnz());
  game.weighted_hessian(x, std::vector<double>(game.num_objectives(), 1.0), y, h, ws);
  const Eigen::MatrixXd H = problems::to_dense(game.hessian_pattern(), h, true);
  const auto stages = stage_variables(game);
  // Unconstrained: the tests are principal sub-blocks of H (the paper's eqs. set_Hessian and
  // ind_hessian), swept with one sliding Cholesky factorisation.
  std::vector<std::vector<int>> agents;
  for (size_t i = 0; i < game.num_agents(); ++i)
    agents.push_back(game.agent_variables(static_cast<int>(i)));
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
  if (settings.coordination.family == Family::Contiguous) {
    c.contiguous_end = classify::contiguous_coordination(H, stages, c.verdict.threshold);
  } else {
    c.subsets = classify::subset_coordination(H, stages, c.verdict.threshold);
  }
  maximal_sets(game, settings, c);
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
  if (settings.search != Search::Deflation) {
    a.multistart = solvers::run_multistart(game, settings.multistart, progress);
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
  const int T = game.horizon();
  int inexact = 0, degenerate = 0;
  std::string reason;
  for (const auto& sol : a.multistart.solutions) {
    a.classified.push_back(classify_solution(game, sol.z, settings));
    const auto& c = a.classified.back();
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
