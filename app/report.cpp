#include "report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>

#include "coordkit/classify/potential.hpp"
#include "coordkit/solvers/kkt_residuals.hpp"
#include "coordkit/solvers/parallel_for.hpp"
#include "equilibria_report.hpp"
#include "miscoordination_report.hpp"
#include "price_report.hpp"
#include "robot_report.hpp"
#include "settings_options.hpp"

namespace coordkit::app {

namespace {

using json = nlohmann::ordered_json;

// Solutions of games with at most this many decision variables carry their dense Hessian.
constexpr int kMaxReportedHessian = 64;

// The team cost on a grid around the solutions of a two-variable game (the paper's Fig. 1), so
// that the plots never evaluate the model.
json landscape(const problems::CompiledGame& game, const interval::Analysis& a) {
  double half = 2.0;
  for (const auto& s : a.multistart.solutions)
    half = std::max(half, 1.5 * s.z.head(2).lpNorm<Eigen::Infinity>());
  const int points = 121;
  auto ws = game.make_workspace();
  std::vector<double> x(2), f(game.num_objectives()), c(game.num_constraints());
  json values = json::array();
  for (int j = 0; j < points; ++j) {
    json row = json::array();
    for (int i = 0; i < points; ++i) {
      x[0] = -half + 2 * half * i / (points - 1);
      x[1] = -half + 2 * half * j / (points - 1);
      game.evaluate(x, f, c, ws);
      row.push_back(game.team_cost(f));
    }
    values.push_back(std::move(row));
  }
  const auto& v = game.variables();
  return {{"x", game.agents()[static_cast<size_t>(v[0].agent)] + "." + v[0].name},
          {"y", game.agents()[static_cast<size_t>(v[1].agent)] + "." + v[1].name},
          {"x_range", {-half, half}},
          {"y_range", {-half, half}},
          {"points", points},
          {"team_cost", std::move(values)}};
}

json set_json(const std::vector<int>& stages, interval::Family f) {
  if (f == interval::Family::Contiguous) return json::array({stages.front(), stages.back()});
  return json(stages);
}

json potential_json(const problems::CompiledGame& game) {
  const auto t = classify::potential_game_test(game);
  if (!t.general_sum) return nullptr;
  return {{"potential", t.potential}, {"asymmetry", t.asymmetry}, {"witness", t.witness}};
}

// One solution's entry: its trajectory, multipliers, KKT residuals recomputed from the game,
// solve, evidence of its class, maximal sets and (small games) the team Lagrangian's Hessian.
json solution_json(const problems::CompiledGame& game, const interval::Analysis& a,
                   const interval::CrossChecks* checks, size_t id,
                   problems::CompiledGame::Workspace& ws) {
  const int n = static_cast<int>(game.num_variables());
  const auto& s = a.multistart.solutions[id];
  const auto& c = a.classified[id];
  std::vector<double> x(s.z.data(), s.z.data() + n), z(game.states().size());
  game.state_trajectory(x, z, ws);
  json variables = json::object(), states = json::object(), multipliers = json::object();
  json direction = nullptr;
  if (c.improving_direction.size() == n) direction = json::object();
  for (size_t i = 0; i < game.num_agents(); ++i) {
    json per = json::object(), dir = json::object();
    for (int v : game.agent_variables(static_cast<int>(i))) {
      const auto& info = game.variables()[static_cast<size_t>(v)];
      per[info.name].push_back(x[static_cast<size_t>(v)]);  // ascending stages
      if (!direction.is_null()) dir[info.name].push_back(c.improving_direction(v));
    }
    variables[game.agents()[i]] = std::move(per);
    if (!direction.is_null()) direction[game.agents()[i]] = std::move(dir);
    json st = json::object();
    for (size_t k = 0; k < game.states().size(); ++k)
      if (game.states()[k].agent == static_cast<int>(i)) st[game.states()[k].name].push_back(z[k]);
    states[game.agents()[i]] = std::move(st);
  }
  for (size_t j = 0; j < game.num_constraints(); ++j)
    multipliers[game.constraints()[j].label] = s.z(n + static_cast<long>(j));
  json collisions = json::array();
  for (const auto& e : problems::continuous_collisions(game.geometry(), game.states(), z))
    collisions.push_back({{"kind", e.pair ? "pair" : "obstacle"},
                          {"name", e.name},
                          {"stage", e.stage},
                          {"fraction", e.fraction},
                          {"depth", e.depth}});
  json residuals = json::object();
  for (size_t k = 0; k < s.solve.condition_names.size(); ++k)
    residuals[s.solve.condition_names[k]] = s.solve.residual_per_condition[k];
  json agent_costs = json::object(), agent_eigs = json::object();
  for (size_t i = 0; i < game.num_agents(); ++i) {
    agent_costs[game.agents()[i]] = s.agent_costs[i];
    agent_eigs[game.agents()[i]] = c.verdict.agents[i].min_eigenvalue;
  }
  json maximal = json::array();
  for (size_t k = 0; k < c.maximal_sets.size(); ++k)
    maximal.push_back({{"set", set_json(c.maximal_sets[k], a.settings.coordination.family)},
                       {"min_eigenvalue", c.maximal_min_eigenvalues[k]}});
  // KKT residuals per condition, recomputed from the game (not from the solver).
  const std::vector<double> yv(s.z.data() + n, s.z.data() + s.z.size());
  const auto kkt = solvers::kkt_residuals(game, x, yv);
  json stationarity = json::object();
  for (size_t i = 0; i < game.num_agents(); ++i)
    stationarity[game.agents()[i]] = kkt.stationarity[i];
  const json kkt_json = {{"max", kkt.max()},
                         {"stationarity", stationarity},
                         {"bound_violation", kkt.bound_violation},
                         {"inequality_violation", kkt.inequality_violation},
                         {"equality_violation", kkt.equality_violation},
                         {"complementarity", kkt.complementarity},
                         {"multiplier_sign", kkt.multiplier_sign}};
  json hessian = nullptr;
  if (n <= kMaxReportedHessian) {  // the team Lagrangian's, at the team's multipliers
    std::vector<double> h(game.hessian_pattern().nnz());
    game.weighted_hessian(x, game.team_weights(), c.team.multipliers, h, ws);
    const Eigen::MatrixXd H = problems::to_dense(game.hessian_pattern(), h, true);
    hessian = json::array();
    for (int i = 0; i < n; ++i) {
      json row = json::array();
      for (int j = 0; j < n; ++j) row.push_back(H(i, j));
      hessian.push_back(std::move(row));
    }
  }
  const auto& dims = a.solution_sets.local_dimension;
  const int local_dimension = static_cast<size_t>(id) < dims.size() ? dims[id] : -1;
  json out = {{"id", id},
              {"class", classify::to_string(c.verdict.solution_class)},
              {"team_cost", s.team_cost},
              {"agent_costs", std::move(agent_costs)},
              {"hits", s.hits},
              {"local_dimension", local_dimension >= 0 ? json(local_dimension) : json(nullptr)},
              {"origin", s.origin},
              {"first_start", s.first_start},
              {"mirrors", s.mirrors},
              {"variables", std::move(variables)},
              {"states", std::move(states)},
              {"multipliers", std::move(multipliers)},
              {"kkt", kkt_json},
              {"solve",
               {{"status", to_string(s.solve.status)},
                {"natural_residual", s.solve.natural_residual},
                {"residuals", std::move(residuals)},
                {"iterations", s.solve.iterations},
                {"newton_steps", s.solve.newton_steps},
                {"gradient_steps", s.solve.gradient_steps},
                {"smoothing_steps", s.solve.smoothing_steps},
                {"linear_solver", to_string(s.solve.linear_solver)}}},
              {"evidence",
               {{"threshold", c.verdict.threshold},
                {"full_min_eigenvalue", c.verdict.full.min_eigenvalue},
                {"agent_min_eigenvalues", std::move(agent_eigs)},
                {"team_kkt",
                 {{"satisfied", c.team.satisfied},
                  {"residual", c.team.residual},
                  {"scale", c.team.scale},
                  {"equilibrium_multipliers", c.team.equilibrium_multipliers}}},
                {"improving_direction",
                 {{"order", c.improving_order.empty() ? json(nullptr) : json(c.improving_order)},
                  {"variables", std::move(direction)}}},
                {"tested_on", c.on_subspace ? "critical cone" : "all directions"},
                {"route", c.on_subspace ? classify::to_string(c.route) : "dense"},
                {"exact", c.exact},
                {"inconclusive_reason", c.inconclusive_reason},
                {"active_set",
                 {{"equalities", c.active.equalities.size()},
                  {"strongly_active", c.active.strongly_active.size()},
                  {"weakly_active", c.active.weakly_active.size()},
                  {"bounds_strongly_active", c.active.bounds_strong.size()},
                  {"bounds_weakly_active", c.active.bounds_weak.size()},
                  {"degenerate", c.active.degenerate()}}}}},
              {"maximal_coordinated_sets", std::move(maximal)},
              {"hessian", std::move(hessian)}};
  if (checks) {
    const auto& c = checks->solutions[id];
    json br = json::object();
    for (size_t i = 0; i < game.num_agents(); ++i)
      br[game.agents()[i]] = {{"largest_relative_improvement", c.best_response_improvement[i]},
                              {"status", c.best_response_status[i]}};
    out["checks"] = {
        {"ipopt_from_perturbations",
         {{"verdict", c.ipopt_verdict},
          {"runs", c.ipopt_runs},
          {"recovered", c.ipopt_recovered},
          {"lower_cost", c.ipopt_lower_cost},
          {"elsewhere", c.ipopt_elsewhere},
          {"failed", c.ipopt_failed},
          {"best_cost", c.ipopt_best_cost}}},
        {"nash_best_responses", {{"verdict", c.nash_verdict}, {"agents", std::move(br)}}}};
  }
  if (!game.geometry().empty()) out["continuous_collisions"] = std::move(collisions);
  if (const auto w = winding(game, z); !w.empty()) {
    json turns = json::object();
    for (const auto& [pair, n] : w) turns[pair] = n;
    out["behaviour"] = {{"kind", behaviour_key(w)}, {"winding", std::move(turns)}};
  }
  return out;
}

}  // namespace

json make_report(const problems::CompiledGame& game, const std::string& problem_file,
                 const interval::Analysis& a, const interval::CrossChecks* checks) {
  const int n = static_cast<int>(game.num_variables());
  json r;
  r["schema"] = "coordkit.report";
  r["schema_version"] = kReportSchemaVersion;
  json params = json::object();
  for (const auto& [k, v] : game.parameters()) params[k] = v;
  json vars = json::array();
  for (const auto& v : game.variables())
    vars.push_back(
        {{"agent", game.agents()[static_cast<size_t>(v.agent)]},
         {"name", v.name},
         {"stage", v.stage},
         {"kind", v.kind == problems::VariableInfo::Kind::Control ? "control" : "state"}});
  json cons = json::array();
  for (const auto& c : game.constraints())
    cons.push_back(
        {{"name", c.label},
         {"kind", to_string(c.kind)},
         {"owner", c.shared() ? "shared" : game.agents()[static_cast<size_t>(c.owner)]}});
  r["problem"] = {{"file", problem_file},
                  {"name", game.name()},
                  {"horizon", game.horizon()},
                  {"formulation", to_string(game.formulation())},
                  {"team_game", game.is_team_game()},
                  {"team_weights", game.team_weights()},
                  {"potential_game", potential_json(game)},
                  {"agents", game.agents()},
                  {"parameters", std::move(params)},
                  {"variables", std::move(vars)},
                  {"constraints", std::move(cons)}};
  if (const json geometry = geometry_json(game); !geometry.is_null())
    r["problem"]["geometry"] = geometry;
  interval::RunSettings settings;
  settings.analysis = a.settings;
  r["settings"] = settings_json(settings);
  json pairs = json::array();
  for (const auto& [i, j] : a.multistart.interchangeable_agents)
    pairs.push_back({game.agents()[static_cast<size_t>(i)], game.agents()[static_cast<size_t>(j)]});
  json failures = json::object();
  for (const auto& [k, v] : a.multistart.failures_by_status) failures[k] = v;
  r["starts"] = {{"total", a.settings.multistart.starts},
                 {"converged", a.multistart.converged},
                 {"rescued_by_restart", a.multistart.rescued_by_restart},
                 {"failed_by_status", std::move(failures)},
                 {"threads", a.multistart.threads_used},
                 {"ranks", a.multistart.ranks},
                 {"seconds", a.multistart.seconds},
                 {"interchangeable_agents", std::move(pairs)}};
  if (a.multistart.first_infeasible_start >= 0) {
    const auto& t = a.multistart.first_infeasible;
    r["starts"]["infeasibility"] = {{"start", a.multistart.first_infeasible_start},
                                    {"max_violation", t.max_violation},
                                    {"constraint", t.worst},
                                    {"stationarity", t.stationarity}};
  }
  // Only when there were given starts: reports of random starts alone keep their form.
  if (!a.given.empty()) {
    json given = json::array();
    for (const auto& g : a.given)
      given.push_back({{"status", g.status},
                       {"message", g.message},
                       {"iterations", g.iterations},
                       {"final_attempt_iterations", g.final_attempt_iterations},
                       {"smoothing_steps", g.smoothing_steps},
                       {"attempts", g.attempts},
                       {"seconds", g.seconds},
                       {"solution", g.solution >= 0 ? json(g.solution) : json(nullptr)}});
    r["starts"]["given"] = std::move(given);
  }
  json curve = json::array();
  for (const auto& [starts, distinct] : a.multistart.discovery) curve.push_back({starts, distinct});
  const double gt = a.multistart.good_turing;
  r["completeness"] = {{"good_turing", std::isfinite(gt) ? json(gt) : json(nullptr)},
                       {"warning", std::isfinite(gt) && gt > solvers::kGoodTuringWarning},
                       {"warning_threshold", solvers::kGoodTuringWarning},
                       {"discovery_curve", std::move(curve)},
                       {"extra_rounds", a.multistart.rounds},
                       {"mirror_solutions_added", a.multistart.mirror_solutions_added},
                       {"newton_solves", static_cast<int>(a.multistart.solution_of_start.size()) +
                                             a.deflation.solves + a.multistart.symmetry_solves},
                       {"deflation",
                        {{"starts", a.deflation.starts},
                         {"newton_solves", a.deflation.solves},
                         {"found", a.deflation.found},
                         {"polish_failed", a.deflation.polish_failed}}}};
  r["classification"] = {{"exact_on_critical_cone", a.classified_second_order},
                         {"note", a.classification_note}};

  // The entries in parallel (each thread its own workspace), in id order whatever the count.
  std::vector<json> entries(a.multistart.solutions.size());
  solvers::parallel_for(
      entries.size(), solvers::usable_threads(a.multistart.threads_used),
      [&] { return game.make_workspace(); },
      [&](problems::CompiledGame::Workspace& ws, size_t id) {
        entries[id] = solution_json(game, a, checks, id, ws);
      });
  json sols = json::array();
  for (auto& e : entries) sols.push_back(std::move(e));
  r["solutions"] = std::move(sols);
  json sets = json::array();
  for (const auto& set : a.solution_sets.sets)
    sets.push_back({{"dimension", set.dimension}, {"solutions", set.members}});
  r["non_isolated_sets"] = std::move(sets);
  if (n == 2) r["landscape"] = landscape(game, a);
  json intervals = json::array();
  for (const auto& I : a.intervals) {
    json e;
    if (a.settings.coordination.family == interval::Family::Contiguous) {
      e["start"] = I.start;
      e["end"] = I.end;
    } else {
      e["stages"] = I.stages;
    }
    e["size"] = I.stages.size();
    e["members"] = I.members;
    e["excluded"] = I.excluded;
    e["fbar"] = I.excluded ? json(nullptr) : json(I.fbar);
    e["q"] = I.q;
    e["c"] = I.c;
    e["p"] = I.p;
    intervals.push_back(std::move(e));
  }
  r["intervals"] = std::move(intervals);
  if (checks) {
    const auto& st = checks->starts;
    json missed = json::array();
    for (const auto& m : st.missed)
      missed.push_back({{"start", m.start},
                        {"cost", m.cost},
                        {"x", std::vector<double>(m.x.data(), m.x.data() + m.x.size())}});
    r["checks"] = {{"all_passed", checks->all_passed},
                   {"settings",
                    {{"perturbations", checks->settings.perturbations},
                     {"perturbation", checks->settings.perturbation},
                     {"ipopt_starts", checks->settings.ipopt_starts},
                     {"point_tolerance", checks->settings.point_tolerance},
                     {"cost_tolerance", checks->settings.cost_tolerance}}},
                   {"ipopt_from_starts",
                    {{"verdict", st.verdict},
                     {"starts", st.starts},
                     {"converged", st.converged},
                     {"local_minima", st.local_minima},
                     {"matched_coordinated", st.matched},
                     {"matched_not_coordinated", st.matched_not_coordinated},
                     {"not_equilibria", st.not_equilibria},
                     {"missed_by_multistart", std::move(missed)}}}};
  }
  r["coordination"] = {{"solved", a.coordination_solved},
                       {"objective", a.coordination_objective},
                       {"kkt_residual", a.coordination_kkt_residual},
                       {"multiplier", a.coordination_multiplier}};
  if (a.miscoordination) r["miscoordination"] = miscoordination_json(game, *a.miscoordination);
  if (a.price)
    r["price_of_communication"] = price_json(*a.price, [&](int k) {
      const auto& I = a.intervals[static_cast<size_t>(k)];
      return a.settings.coordination.family == interval::Family::Contiguous
                 ? json{{"start", I.start}, {"end", I.end}}
                 : json{{"stages", I.stages}};
    });
  if (a.equilibria) r["coordinated_equilibria"] = equilibria_json(game, a);
  if (a.equilibria && a.equilibria->coalitions.size() > 1)
    r["coalitions"] = coalitions_json(game, a);
  return r;
}

std::string no_solution_message(const solvers::MultistartResult& m) {
  std::string why;
  for (const auto& [status, count] : m.failures_by_status)
    why += (why.empty() ? "" : ", ") + std::to_string(count) + " " + status;
  std::string message = "no solution: none of the " + std::to_string(m.solution_of_start.size()) +
                        " starts converged (" + (why.empty() ? "no starts" : why) + ")";
  if (m.first_infeasible_start >= 0) {
    char v[32];
    std::snprintf(v, sizeof v, "%.3g", m.first_infeasible.max_violation);
    message += "; the constraints look infeasible: start " +
               std::to_string(m.first_infeasible_start) +
               " ended where their violation has a positive local minimum (largest violation " + v +
               ", at '" + m.first_infeasible.worst + "')";
  }
  return message;
}

std::string general_sum_note(const problems::CompiledGame& game) {
  const auto t = classify::potential_game_test(game);
  if (!t.general_sum) return {};
  if (t.potential)
    return "general-sum game with a potential (the weighted own gradients have a symmetric "
           "Jacobian): its equilibria are stationary points of that potential, which need not be "
           "the team objective sum_i w_i f_i\n";
  return "general-sum game, NOT a potential game (" + t.witness +
         "): its equilibria are in general no first-order points of the team objective "
         "sum_i w_i f_i, and `coordinated` requires both (team_kkt in the report)\n";
}

std::string summary_table(const problems::CompiledGame& game, const interval::Analysis& a) {
  std::ostringstream os;
  os << general_sum_note(game);
  char line[256];
  const auto& ms = a.multistart;
  if (a.settings.search == interval::Search::Deflation) {
    os << game.name() << ": deflated search only (no random multistart)";
  } else {
    os << game.name() << ": " << ms.converged << " of " << ms.solution_of_start.size()
       << " starts converged";
  }
  for (const auto& [k, v] : ms.failures_by_status) os << ", " << v << ' ' << k;
  std::snprintf(line, sizeof line, " (%.2f s, %d threads)\n", ms.seconds, ms.threads_used);
  os << line << ms.solutions.size() << " distinct solutions";
  if (ms.mirror_solutions_added)
    os << " (" << ms.mirror_solutions_added << " added as mirror images)";
  if (std::isfinite(ms.good_turing)) {
    std::snprintf(line, sizeof line, "; Good-Turing estimate of a new solution per start: %.4f%s",
                  ms.good_turing,
                  ms.good_turing > solvers::kGoodTuringWarning
                      ? "  WARNING: the search is probably incomplete"
                      : "");
    os << line;
  }
  os << '\n';
  for (const auto& set : a.solution_sets.sets) {
    os << "not isolated: solutions";
    for (int m : set.members) os << ' ' << m;
    os << " lie on one set of dimension " << set.dimension
       << " (a continuum of equilibria: its points count as distinct solutions below)\n";
  }
  if (a.deflation.starts > 0)
    os << "deflation: " << a.deflation.found << " new solutions from " << a.deflation.starts
       << " starts in " << a.deflation.solves << " Newton solves (" << a.deflation.polish_failed
       << " roots not confirmed by the polish)\n";
  os << "  id   team cost   hits  class           mirrors  maximal coordinated sets\n";
  std::vector<size_t> order(ms.solutions.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) {
    return ms.solutions[x].team_cost < ms.solutions[y].team_cost;
  });
  for (size_t id : order) {
    const auto& s = ms.solutions[id];
    std::ostringstream mirrors, sets;
    for (size_t k = 0; k < s.mirrors.size(); ++k) mirrors << (k ? "," : "") << s.mirrors[k];
    for (const auto& set : a.classified[id].maximal_sets) {
      if (a.settings.coordination.family == interval::Family::Contiguous) {
        sets << '[' << set.front() << ',' << set.back() << "] ";
      } else {
        sets << '{';
        for (size_t k = 0; k < set.size(); ++k) sets << (k ? "," : "") << set[k];
        sets << "} ";
      }
    }
    std::snprintf(line, sizeof line, "  %-4zu %10.6f  %5d  %-14s  %-7s  %s\n", id, s.team_cost,
                  s.hits, classify::to_string(a.classified[id].verdict.solution_class),
                  mirrors.str().c_str(), sets.str().c_str());
    os << line;
  }
  os << robot_summary(game, a);
  os << miscoordination_summary(a);
  os << equilibria_summary(game, a);
  if (!a.coordination_solved) {
    os << "coordination problem: no solution is coordinated on any interval\n";
    return os.str();
  }
  std::snprintf(line, sizeof line, "coordination problem: objective %.6f, KKT residual %.1e\n",
                a.coordination_objective, a.coordination_kkt_residual);
  os << line;
  if (a.price) os << price_summary(*a.price, a.settings.coordination.cost_scale);
  // When every interval's SOL_S has the same expected cost, coordinating anywhere changes
  // nothing: p* follows the nominal q and the costs c alone, and listing it says nothing.
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& I : a.intervals)
    if (!I.excluded) lo = std::min(lo, I.fbar), hi = std::max(hi, I.fbar);
  if (hi - lo <= 1e-12 * (1 + std::abs(hi))) {
    std::snprintf(line, sizeof line,
                  "  coordination does not pay: every interval's solutions have the same expected "
                  "team cost fbar = %.6f (no solution it rules out is costlier), so p* follows q "
                  "and the costs c only\n",
                  hi);
    os << line;
    return os.str();
  }
  os << "  intervals with the most mass p*:\n";
  std::vector<size_t> top(a.intervals.size());
  for (size_t i = 0; i < top.size(); ++i) top[i] = i;
  std::stable_sort(top.begin(), top.end(),
                   [&](size_t x, size_t y) { return a.intervals[x].p > a.intervals[y].p; });
  const bool contiguous = a.settings.coordination.family == interval::Family::Contiguous;
  for (size_t k = 0; k < std::min<size_t>(8, top.size()) && a.intervals[top[k]].p > 0; ++k) {
    const auto& I = a.intervals[top[k]];
    std::ostringstream name;
    if (contiguous) {
      name << '[' << I.stages.front() << ", " << I.stages.back() << ']';
    } else {
      name << '{';
      for (size_t t = 0; t < I.stages.size(); ++t) name << (t ? "," : "") << I.stages[t];
      name << '}';
    }
    std::snprintf(line, sizeof line, "    p = %.4f  ", I.p);
    os << line << name.str();
    std::snprintf(line, sizeof line, "  |SOL_S| = %zu  fbar = %.6f  q = %.4f\n", I.members.size(),
                  I.fbar, I.q);
    os << line;
  }
  return os.str();
}

}  // namespace coordkit::app
