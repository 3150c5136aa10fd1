#include "coordkit/classify/classification.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>

#include "coordkit/classify/definiteness.hpp"
#include "coordkit/classify/lagrangian_cones.hpp"
#include "coordkit/classify/spectral_radius.hpp"
#include "coordkit/classify/staged_intervals.hpp"
#include "coordkit/classify/symmetric_matrices.hpp"
#include "coordkit/solvers/kkt_residuals.hpp"

namespace coordkit::classify {

const char* to_string(Family f) { return f == Family::Contiguous ? "contiguous" : "all-subsets"; }

std::string ClassificationSettings::validate() const {
  for (const std::string& e :
       {second_order.validate(), activity.validate(), team_kkt.validate(), cone.validate()})
    if (!e.empty()) return e;
  return {};
}

bool ClassifiedSolution::agents_pass() const {
  return std::all_of(verdict.agents.begin(), verdict.agents.end(),
                     [](const BlockEvidence& b) { return b.positive_definite; });
}

StageVariables stage_variables(const problems::CompiledGame& game) {
  StageVariables s(static_cast<size_t>(game.horizon()) + 1);
  for (size_t v = 0; v < game.num_variables(); ++v) {
    const auto& info = game.variables()[v];
    if (info.kind == problems::VariableInfo::Kind::Control)
      s[static_cast<size_t>(info.stage)].push_back(static_cast<int>(v));
  }
  return s;
}

namespace {

// The team Lagrangian's Hessian, sum_k w_k f_k - lambda'c, at x.
SparseMatrix team_hessian(const problems::CompiledGame& g, std::span<const double> x,
                          std::span<const double> lambda) {
  auto ws = g.make_workspace();
  std::vector<double> h(g.hessian_pattern().nnz());
  g.weighted_hessian(x, g.team_weights(), lambda, h, ws);
  return sparse_hessian(g, h);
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

// Membership of the family's sets for a test `pd(stages)`: contiguous intervals by a two-pointer
// sweep (coordination on [s, e] implies it on [s + 1, e]), all subsets with pruning (a set is
// tested only when every one-smaller subset passed).
template <class Test>
void sweep_family(int T, Family family, bool whole_horizon, ClassifiedSolution& c, Test pd) {
  if (family == Family::Contiguous) {
    c.contiguous_end.assign(static_cast<size_t>(T) + 1, 0);
    // Coordinated on the whole horizon (the joint test, known): on every interval too.
    if (whole_horizon) {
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

void find_maximal_sets(int T, Family family, ClassifiedSolution& c) {
  if (!c.agents_pass()) return;
  if (family == Family::Contiguous) {
    for (int s = 1; s <= T; ++s) {
      const int e = c.contiguous_end[static_cast<size_t>(s)];
      if (e < s || (s > 1 && c.contiguous_end[static_cast<size_t>(s) - 1] >= e)) continue;
      std::vector<int> set;
      for (int t = s; t <= e; ++t) set.push_back(t);
      c.maximal_sets.push_back(set);
    }
    return;
  }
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

void set_class(ClassifiedSolution& c) {
  auto& v = c.verdict;
  v.solution_class = !c.agents_pass()                               ? SolutionClass::Rejected
                     : c.team.satisfied && v.full.positive_definite ? SolutionClass::Coordinated
                                                                    : SolutionClass::Uncoordinated;
  if (v.solution_class != SolutionClass::Uncoordinated) return;
  if (!c.team.satisfied) {
    c.improving_direction = c.team.improving_direction;
    c.improving_order = "first";
  }
}

// An eigenvector of negative curvature is one only up to its sign: scaled to unit infinity norm
// with its largest entry positive (the first entry within 1e-9 of the largest magnitude), so that
// the reported direction does not depend on the basis the eigensolver was given.
Eigen::VectorXd curvature_direction(const Eigen::VectorXd& v) {
  const double top = v.lpNorm<Eigen::Infinity>();
  Eigen::Index lead = 0;
  while (std::abs(v(lead)) < (1 - 1e-9) * top) ++lead;
  return (v(lead) < 0 ? -1.0 / top : 1.0 / top) * v;
}

void reject_all_sets(int T, Family family, ClassifiedSolution& c) {
  if (family == Family::Contiguous)
    c.contiguous_end.assign(static_cast<size_t>(T) + 1, 0);
  else
    c.subsets.assign(std::size_t{1} << T, false);
}

// Tests on the critical cone at (x, y) (cone.hpp): the team problem on all of it, each agent on
// the directions of its own variables (its own Lagrangian and constraints), a set of stages S on
// the directions that move the controls of S alone.
class ConeClassifier {
  // A decision on a set of stages; `decided`: it came from decide() (not from a failed first-order
  // test), which sets the route.
  struct KnownDecision {
    ConeDecision decision;
    bool decided;
  };

 public:
  ConeClassifier(const problems::CompiledGame& g, std::span<const double> x,
                 std::span<const double> y, const ClassificationSettings& settings,
                 ClassifiedSolution& c)
      : g_(g), x_(x), y_(y), settings_(settings), c_(c) {
    c.on_subspace = true;
    team_ = team_cone(c.team);
    const double scale = std::max(1.0, spectral_radius(team_.H));
    c.verdict.threshold = settings.second_order.relative_tolerance * scale;
  }

  void classify() {
    auto& v = c_.verdict;
    const ConeDecision joint = decide(team_, true);
    v.full = evidence(joint);
    v.agents.clear();
    auto ws = g_.make_workspace();
    for (int i = 0; i < static_cast<int>(g_.num_agents()); ++i)
      v.agents.push_back(evidence(decide(agent_cone(g_, i, x_, y_, c_.active, ws))));
    set_class(c_);
    if (v.solution_class == SolutionClass::Uncoordinated && c_.team.satisfied &&
        !joint.necessary.positive_definite && joint.necessary.direction.size() > 0) {
      c_.improving_direction = curvature_direction(joint.necessary.direction);
      c_.improving_order = "second";
    }
  }

  // First and second order in the directions of the stages S (sorted). Kept per S: a maximal
  // set's smallest eigenvalue is that of a test the sweep made (a third of the three robots'
  // dense routes were such repeats). The contiguous sweep makes at most 2T tests, so the keys
  // hold O(T^2) stage numbers; the decisions keep no eigenvectors.
  const ConeDecision& on_stages(const std::vector<int>& stages) {
    if (const auto known = on_stages_.find(stages); known != on_stages_.end()) {
      if (known->second.decided) c_.route = known->second.decision.route;  // as decide() sets it
      return known->second.decision;
    }
    return on_stages_.emplace(stages, decide_on_stages(stages)).first->second.decision;
  }

  // The sweep's test on the stages `st`: by the stage recursion where it applies (a contiguous
  // set, the team's KKT point on the whole horizon, a problem banded by stages, a test beyond
  // the dense route), else as on_stages. A sufficient-side failure with the necessary side
  // passing (weakly active constraints) goes to on_stages, which decides it exactly.
  bool interval_positive_definite(const std::vector<int>& st) {
    if (const auto staged = staged_decision(st)) return *staged;
    return on_stages(st).positive_definite();
  }

  // The evidence of a coordinated set: the smallest eigenvalue on the dense route, NaN where the
  // route would be sparse (which has no eigenvalues), without the test.
  double min_eigenvalue_on(const std::vector<int>& stages) {
    if (static_cast<int>(stages.size()) == g_.horizon() && c_.team.satisfied)
      return c_.verdict.full.min_eigenvalue;  // the whole horizon's test is the joint one
    const auto& cs = settings_.cone;
    if (cs.route == ConeRoute::Sparse ||
        (cs.route != ConeRoute::Dense && moving_count(stages) > cs.dense_limit))
      return std::numeric_limits<double>::quiet_NaN();
    return on_stages(stages).sufficient.min_eigenvalue;
  }

  bool whole_horizon_coordinated() const {
    return c_.team.satisfied && c_.verdict.full.positive_definite;
  }

 private:
  KnownDecision decide_on_stages(const std::vector<int>& stages) {
    const std::vector<int> moving = moving_with(g_, stages);
    if (c_.team.satisfied) return {decide(restrict_to(team_, moving)), true};
    // Not a team KKT point on the whole horizon: the team's multipliers on S are its own.
    const TeamKkt t = team_kkt(g_, x_, y_, c_.active, moving, settings_.team_kkt);
    if (!t.satisfied) {
      ConeDecision d;
      d.answer = ConeAnswer::NotPositiveDefinite;
      return {std::move(d), false};
    }
    return {decide(restrict_to(team_cone(t), moving)), true};
  }

  // The number of variables that move with the controls of `stages` (sorted, unique).
  int moving_count(const std::vector<int>& stages) {
    if (controls_at_.empty()) {
      controls_at_.assign(static_cast<size_t>(g_.horizon()) + 2, 0);
      for (const auto& info : g_.variables()) {
        if (info.kind == problems::VariableInfo::Kind::Control)
          ++controls_at_[static_cast<size_t>(info.stage)];
        else
          ++states_;
      }
    }
    int n = states_;
    for (int t : stages) n += controls_at_[static_cast<size_t>(t)];
    return n;
  }

  std::optional<bool> staged_decision(const std::vector<int>& st) {
    const auto& cs = settings_.cone;
    if (!c_.team.satisfied || st.empty() || cs.route == ConeRoute::Dense ||
        cs.route == ConeRoute::Sparse || st.back() - st.front() + 1 != static_cast<int>(st.size()))
      return std::nullopt;
    if (cs.route == ConeRoute::Auto && moving_count(st) <= cs.dense_limit) return std::nullopt;
    if (!staged_tried_) build_staged();
    if (!necessary_) return std::nullopt;
    if (!necessary_->positive_definite(st.front(), st.back())) return count_staged(false);
    if (!sufficient_ || sufficient_->positive_definite(st.front(), st.back()))
      return count_staged(true);
    return std::nullopt;
  }
  bool count_staged(bool answer) {
    c_.route = ConeRoute::Staged;
    ++c_.cone_tests;
    ++c_.staged_tests;
    return answer;
  }
  void build_staged() {
    staged_tried_ = true;
    StageLayout layout;
    layout.stages = g_.horizon() + 1;  // states reach stage T + 1
    for (const auto& info : g_.variables()) {
      layout.stage.push_back(info.stage);
      layout.control.push_back(info.kind == problems::VariableInfo::Kind::Control);
    }
    // As the sparse route, from the whole cone's H (a test's H is a principal part of it).
    const double tau = c_.verdict.threshold;
    const double delta = penalty_delta(team_.H, settings_.cone);
    necessary_ = StagedIntervalTest::build(team_.H, {&team_.A, &team_.B}, tau, delta, layout);
    if (necessary_ && team_.B.rows() > 0)
      sufficient_ = StagedIntervalTest::build(team_.H, {&team_.A}, tau, delta, layout);
  }

  Cone team_cone(const TeamKkt& t) {
    const ActiveSet active = active_set(g_, x_, t.multipliers, t.dL, settings_.activity);
    if (&t == &c_.team) c_.team_active = active;
    const auto rows = active_rows(g_, x_, active);
    return {team_hessian(g_, x_, t.multipliers), rows.A, rows.B, control_flags(g_)};
  }
  // `direction`: the dense route's eigenvector too (the team's joint test only).
  ConeDecision decide(const Cone& cone, bool direction = false) {
    auto d = decide_on_cone(cone, c_.verdict.threshold, settings_.cone, direction);
    c_.route = d.route;
    ++c_.cone_tests;
    if (d.answer == ConeAnswer::Inconclusive) {
      c_.exact = false;
      if (c_.inconclusive_reason.empty()) c_.inconclusive_reason = d.reason;
    }
    return d;
  }
  static BlockEvidence evidence(const ConeDecision& d) {
    return {d.sufficient.min_eigenvalue, d.positive_definite()};
  }

  const problems::CompiledGame& g_;
  std::span<const double> x_, y_;
  const ClassificationSettings& settings_;
  ClassifiedSolution& c_;
  Cone team_;
  std::vector<int> controls_at_;  // per stage
  int states_ = 0;
  bool staged_tried_ = false;
  std::optional<StagedIntervalTest> necessary_, sufficient_;  // on null([A; B]) and null(A)
  std::map<std::vector<int>, KnownDecision> on_stages_;       // by the stages S
};

void classify_on_cone(const problems::CompiledGame& game, std::span<const double> x,
                      std::span<const double> y, const ClassificationSettings& settings,
                      ClassifiedSolution& c) {
  const int T = game.horizon();
  ConeClassifier cone(game, x, y, settings, c);
  cone.classify();
  if (!c.agents_pass()) return reject_all_sets(T, settings.family, c);
  // Moving the controls of every stage moves everything: the joint test is the whole horizon's.
  sweep_family(T, settings.family, settings.whole_horizon_first && cone.whole_horizon_coordinated(),
               c, [&](const std::vector<int>& st) { return cone.interval_positive_definite(st); });
  find_maximal_sets(T, settings.family, c);
  for (const auto& set : c.maximal_sets)
    c.maximal_min_eigenvalues.push_back(cone.min_eigenvalue_on(set));
}

// Unconstrained: the tests are principal sub-blocks of the team Hessian H (the paper's eqs.
// set_Hessian and ind_hessian), swept with one sliding Cholesky factorisation; first order on S
// is grad F = 0 on the variables of S.
void classify_unconstrained(const problems::CompiledGame& game, std::span<const double> x,
                            std::span<const double> y, const ClassificationSettings& settings,
                            ClassifiedSolution& c) {
  const int T = game.horizon();
  auto ws = game.make_workspace();
  std::vector<double> h(game.hessian_pattern().nnz());
  game.weighted_hessian(x, game.team_weights(), y, h, ws);
  const Eigen::MatrixXd H = problems::to_dense(game.hessian_pattern(), h, true);
  const auto stages = stage_variables(game);
  std::vector<std::vector<int>> agents;
  for (size_t i = 0; i < game.num_agents(); ++i)
    agents.push_back(game.agent_variables(static_cast<int>(i)));
  c.verdict = classify_joint(H, agents, settings.second_order);
  // In a general-sum game each agent's block comes from its own objective.
  if (!game.is_team_game()) {
    for (size_t i = 0; i < game.num_agents(); ++i) {
      game.lagrangian_hessian(static_cast<int>(i), x, y, h, ws);
      const Eigen::MatrixXd Hi = problems::to_dense(game.hessian_pattern(), h, true);
      auto& b = c.verdict.agents[i];
      b.min_eigenvalue = definiteness_on(Hi, agents[i]).min_eigenvalue;
      b.positive_definite = agents[i].empty() || b.min_eigenvalue > c.verdict.threshold;
    }
  }
  set_class(c);
  if (c.verdict.solution_class == SolutionClass::Uncoordinated && c.team.satisfied &&
      H.rows() <= settings.cone.dense_limit) {
    c.improving_direction =
        curvature_direction(symmetric_eigen(0.5 * (H + H.transpose())).vectors.col(0));
    c.improving_order = "second";
  }
  if (!c.agents_pass()) return reject_all_sets(T, settings.family, c);

  // First order per stage: the team gradient on the stage's controls (all zero when the team's
  // test passed on the whole horizon).
  std::vector<char> stage_first_order(static_cast<size_t>(T) + 1, 1);
  if (!c.team.satisfied) {
    const double tol = settings.team_kkt.tolerance * c.team.scale;
    for (int t = 1; t <= T; ++t)
      for (int v : stages[static_cast<size_t>(t)])
        if (std::abs(c.team.improving_direction(v)) * c.team.residual > tol)
          stage_first_order[static_cast<size_t>(t)] = 0;
  }
  if (settings.family == Family::Contiguous) {
    c.contiguous_end = contiguous_coordination(H, stages, c.verdict.threshold);
    int last_ok = T;  // the last e such that stages s..e all pass first order, from the right
    for (int s = T; s >= 1; --s) {
      if (!stage_first_order[static_cast<size_t>(s)]) last_ok = s - 1;
      auto& e = c.contiguous_end[static_cast<size_t>(s)];
      e = std::min(e, last_ok);
      if (e < s) e = s - 1;
    }
  } else {
    c.subsets = subset_coordination(H, stages, c.verdict.threshold);
    for (std::uint32_t mask = 1; mask < c.subsets.size(); ++mask)
      for (int t = 0; t < T; ++t)
        if (((mask >> t) & 1u) && !stage_first_order[static_cast<size_t>(t) + 1])
          c.subsets[mask] = false;
  }
  find_maximal_sets(T, settings.family, c);
  for (const auto& set : c.maximal_sets)
    c.maximal_min_eigenvalues.push_back(min_eigenvalue_on_stages(H, stages, set));
}

}  // namespace

ClassifiedSolution classify_solution(const problems::CompiledGame& game, const Eigen::VectorXd& z,
                                     const ClassificationSettings& settings) {
  const auto n = static_cast<Eigen::Index>(game.num_variables());
  const std::vector<double> x(z.data(), z.data() + n), y(z.data() + n, z.data() + z.size());
  ClassifiedSolution c;
  c.active = active_set(game, x, y, solvers::lagrangian_gradient(game, x, y), settings.activity);
  c.team = team_kkt(game, x, y, c.active, {}, settings.team_kkt);
  const bool any_bound_active = !c.active.bounds_strong.empty() || !c.active.bounds_weak.empty();
  if (game.num_constraints() > 0 || any_bound_active)
    classify_on_cone(game, x, y, settings, c);
  else
    classify_unconstrained(game, x, y, settings, c);
  return c;
}

}  // namespace coordkit::classify
