#include "verify_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "cli.hpp"
#include "coordkit/classify/partial_equilibrium.hpp"
#include "coordkit/interval/analysis.hpp"
#include "coordkit/problems/loader.hpp"
#include "coordkit/solvers/kkt_residuals.hpp"
#include "coordkit/solvers/partial_game_mcp.hpp"
#include "report_reader.hpp"
#include "settings_options.hpp"

namespace coordkit::app {

namespace {

using nlohmann::json;

// The problem as the report used it: same parameters and formulation, and the same variables and
// constraints in the same order; anything else is an error naming what differs.
problems::CompiledGame matching_problem(const ReportReader& r, const std::string& file) {
  const json& p = r.at(r.document(), "problem", "report");
  problems::LoadOptions load;
  if (p.contains("horizon_overridden") &&
      r.get<bool>(p, "horizon_overridden", "problem"))  // analyze --horizon
    load.horizon = r.get<int>(p, "horizon", "problem");
  // Every parameter at the report's value, so that everything derived from them follows.
  const problems::Game as_written = problems::load_game(file);
  for (const auto& [name, value] :
       r.get<std::map<std::string, double>>(p, "parameters", "problem")) {
    if (!as_written.parameter(name))
      r.fail("problem.parameters", "'" + name + "' is not a parameter of " + file);
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", value);
    load.parameters.emplace_back(name, text);
  }
  const problems::Game game = problems::load_game(file, load);
  problems::CompileOptions o;
  const auto f = problems::formulation_from_string(r.get<std::string>(p, "formulation", "problem"));
  if (!f) r.fail("problem.formulation", "unknown formulation");
  o.formulation = *f;
  problems::CompiledGame g = problems::compile(game, o);
  auto mismatch = [&](const std::string& what) {
    throw problems::InputError(r.path(), 0, 0, "",
                               "the report does not match the problem " + file + ": " + what);
  };
  if (r.get<int>(p, "horizon", "problem") != g.horizon()) mismatch("the horizon differs");
  if (r.get<std::vector<std::string>>(p, "agents", "problem") != g.agents())
    mismatch("the agents differ");
  const json& vars = r.at(p, "variables", "problem");
  if (vars.size() != g.num_variables())
    mismatch(std::to_string(vars.size()) + " variables in the report, " +
             std::to_string(g.num_variables()) + " in the problem");
  for (size_t v = 0; v < vars.size(); ++v) {
    const auto& info = g.variables()[v];
    if (r.get<std::string>(vars[v], "agent", "problem.variables") !=
            g.agents()[static_cast<size_t>(info.agent)] ||
        r.get<std::string>(vars[v], "name", "problem.variables") != info.name ||
        r.get<int>(vars[v], "stage", "problem.variables") != info.stage)
      mismatch("variable " + std::to_string(v) + " is " + info.label + " in the problem");
  }
  const json& cons = r.at(p, "constraints", "problem");
  if (cons.size() != g.num_constraints()) mismatch("the constraints differ");
  for (size_t c = 0; c < cons.size(); ++c)
    if (r.get<std::string>(cons[c], "name", "problem.constraints") != g.constraints()[c].label)
      mismatch("constraint " + std::to_string(c) + " is " + g.constraints()[c].label +
               " in the problem");
  return g;
}

// The stored sets as stage lists; every stage within 1..horizon (a set [1, 2^31 - 1] would
// otherwise be expanded stage by stage).
std::vector<std::vector<int>> stored_sets(const ReportReader& r, const json& s, bool contiguous,
                                          int horizon, const std::string& w) {
  std::vector<std::vector<int>> out;
  for (const json& m : r.at(s, "maximal_coordinated_sets", w)) {
    const auto set = r.get<std::vector<int>>(m, "set", w + ".maximal_coordinated_sets");
    for (const int t : set)
      if (t < 1 || t > horizon)
        r.fail(w + ".maximal_coordinated_sets",
               "stage " + std::to_string(t) + " is outside 1.." + std::to_string(horizon));
    if (!contiguous) {
      out.push_back(set);
      continue;
    }
    if (set.size() != 2 || set[0] > set[1])
      r.fail(w + ".maximal_coordinated_sets", "a contiguous set is [start, end], start <= end");
    std::vector<int> full;
    for (int t = set[0]; t <= set[1]; ++t) full.push_back(t);
    out.push_back(full);
  }
  return out;
}

// Every stored equilibrium of the partially coordinated games, recomputed in its own game.
void verify_equilibria(const ReportReader& r, const problems::CompiledGame& g,
                       const interval::AnalysisSettings& settings, Verification& out) {
  const json& doc = r.document();
  if (!doc.contains("coordinated_equilibria")) return;
  const json& sets =
      r.at(r.at(doc, "coordinated_equilibria", "report"), "sets", "coordinated_equilibria");
  const json& sols = r.at(doc, "solutions", "report");
  const auto n = static_cast<Eigen::Index>(g.num_variables());
  const auto cls = settings.classification();
  auto ws = g.make_workspace();
  std::vector<double> f(g.num_objectives()), c(g.num_constraints());
  for (size_t k = 0; k < sets.size(); ++k) {
    const std::string w = "coordinated_equilibria.sets[" + std::to_string(k) + "]";
    std::vector<int> coalition, stages;
    for (const auto& name : r.get<std::vector<std::string>>(sets[k], "coalition", w)) {
      const auto it = std::find(g.agents().begin(), g.agents().end(), name);
      if (it == g.agents().end()) r.fail(w + ".coalition", "unknown agent '" + name + "'");
      coalition.push_back(static_cast<int>(it - g.agents().begin()));
    }
    if (sets[k].contains("stages")) {
      stages = r.get<std::vector<int>>(sets[k], "stages", w);
    } else {
      for (int t = r.get<int>(sets[k], "start", w); t <= r.get<int>(sets[k], "end", w); ++t)
        stages.push_back(t);
    }
    std::sort(coalition.begin(), coalition.end());
    for (int t : stages)
      if (t < 1 || t > g.horizon()) r.fail(w, "stage " + std::to_string(t) + " is outside 1..T");
    const solvers::PartialGameMcp mcp(g, coalition, stages);
    const auto members = r.get<std::vector<int>>(sets[k], "members", w);
    const json& eqs = r.at(sets[k], "equilibria", w);
    for (size_t j = 0; j < eqs.size(); ++j) {
      const std::string we = w + ".equilibria[" + std::to_string(j) + "]";
      const int id = r.get<int>(eqs[j], "solution", we);
      Eigen::VectorXd z;
      if (id >= 0) {
        if (static_cast<size_t>(id) >= sols.size())
          r.fail(we + ".solution", "solution " + std::to_string(id) + " does not exist");
        const std::vector<double> x = r.variables(static_cast<size_t>(id)),
                                  y = r.multipliers(static_cast<size_t>(id));
        Eigen::VectorXd xy(n + static_cast<Eigen::Index>(y.size()));
        for (Eigen::Index i = 0; i < n; ++i) xy(i) = x[static_cast<size_t>(i)];
        for (size_t i = 0; i < y.size(); ++i) xy(n + static_cast<Eigen::Index>(i)) = y[i];
        z = mcp.from_game_point(xy);
      } else {
        const auto x = r.get<std::vector<double>>(eqs[j], "x", we);
        const auto m = r.get<std::vector<double>>(eqs[j], "multipliers", we);
        if (static_cast<int>(x.size() + m.size()) != mcp.dimension())
          r.fail(we, "x and multipliers have " + std::to_string(x.size() + m.size()) +
                         " values, the partially coordinated game " +
                         std::to_string(mcp.dimension()));
        z.resize(mcp.dimension());
        for (size_t i = 0; i < x.size(); ++i) z(static_cast<Eigen::Index>(i)) = x[i];
        for (size_t i = 0; i < m.size(); ++i) z(n + static_cast<Eigen::Index>(i)) = m[i];
      }
      VerifiedEquilibrium v;
      v.set = static_cast<int>(k);
      v.index = static_cast<int>(j);
      Eigen::VectorXd F, res;
      mcp.evaluate(z, F);
      solvers::natural_residual(z, F, mcp.lower(), mcp.upper(), res);
      v.residual = res.lpNorm<Eigen::Infinity>();
      g.evaluate(std::span<const double>(z.data(), static_cast<size_t>(n)), f, c, ws);
      const double stored = r.get<double>(eqs[j], "team_cost", we);
      v.cost_difference = std::abs(g.team_cost(f) - stored);
      v.stored_passes = r.get<bool>(eqs[j], "passes", we);
      v.recomputed_passes = classify::classify_partial_equilibrium(mcp, z, cls).passes();
      const bool member =
          std::find(members.begin(), members.end(), static_cast<int>(j)) != members.end();
      if (v.residual > out.tolerance) v.failures.push_back("residual");
      if (v.cost_difference > out.cost_tolerance * std::max(1.0, std::abs(stored)))
        v.failures.push_back("cost");
      if (v.stored_passes != v.recomputed_passes) v.failures.push_back("passes");
      if (member != v.stored_passes) v.failures.push_back("members");
      out.failures += v.failures.empty() ? 0 : 1;
      out.equilibria.push_back(std::move(v));
    }
  }
}

}  // namespace

Verification verify_report(const std::string& report_path, const std::string& problem_file,
                           double tolerance, double cost_tolerance) {
  const ReportReader r(report_path);
  const json& doc = r.document();
  const std::string file =
      !problem_file.empty() ? problem_file
                            : r.get<std::string>(r.at(doc, "problem", "report"), "file", "problem");
  const problems::CompiledGame g = matching_problem(r, file);
  // The report's echo of every setting, through the same table that wrote it. Reports before
  // the cone settings existed were classified densely.
  const json& st = r.at(doc, "settings", "report");
  interval::RunSettings run;
  run.analysis.cone.route = classify::ConeRoute::Dense;
  settings_from_json(st, report_path, run);
  const interval::AnalysisSettings& settings = run.analysis;
  const bool contiguous = settings.coordination.family == interval::Family::Contiguous;
  const double tol = tolerance, cost_tol = cost_tolerance;
  // A NaN tolerance would pass every comparison: tolerances are finite and >= 0.
  for (const auto& [name, v] : {std::pair{"--tol", tol}, std::pair{"--cost-tol", cost_tol}})
    if (!(v >= 0) || !std::isfinite(v))
      throw UsageError(std::string(name) + " must be a finite number >= 0, got " +
                       std::to_string(v));
  const json& sols = r.at(doc, "solutions", "report");
  const int n = static_cast<int>(g.num_variables());
  Verification out;
  out.tolerance = tol;
  out.cost_tolerance = cost_tol;
  for (size_t k = 0; k < sols.size(); ++k) {
    const std::string w = "solutions[" + std::to_string(k) + "]";
    const std::vector<double> x = r.variables(k), y = r.multipliers(k);
    const auto kkt = solvers::kkt_residuals(g, x, y);
    double stationarity = 0;
    for (double s : kkt.stationarity) stationarity = std::max(stationarity, s);
    const double feasibility =
        std::max({kkt.bound_violation, kkt.inequality_violation, kkt.equality_violation});
    const double compl_sign = std::max(kkt.complementarity, kkt.multiplier_sign);
    auto ws = g.make_workspace();
    std::vector<double> f(g.num_objectives()), c(g.num_constraints());
    g.evaluate(x, f, c, ws);
    const double cost = g.team_cost(f);
    const double stored_cost = r.get<double>(sols[k], "team_cost", w);
    const double cost_diff = std::abs(cost - stored_cost);
    Eigen::VectorXd z(n + static_cast<int>(y.size()));
    for (int i = 0; i < n; ++i) z(i) = x[static_cast<size_t>(i)];
    for (size_t j = 0; j < y.size(); ++j) z(n + static_cast<long>(j)) = y[j];
    const auto cls = interval::classify_solution(g, z, settings);
    const std::string stored_class = r.get<std::string>(sols[k], "class", w);
    const std::string recomputed = classify::to_string(cls.verdict.solution_class);
    std::vector<std::string> why;
    if (kkt.max() > tol) why.push_back("residual");
    if (cost_diff > cost_tol * std::max(1.0, std::abs(stored_cost))) why.push_back("cost");
    if (stored_class != recomputed) why.push_back("class");
    if (stored_sets(r, sols[k], contiguous, g.horizon(), w) != cls.maximal_sets)
      why.push_back("coordinated sets");
    out.failures += why.empty() ? 0 : 1;
    out.solutions.push_back({stored_cost, cost_diff, stationarity, feasibility, compl_sign,
                             stored_class, recomputed, std::move(why)});
  }
  verify_equilibria(r, g, settings, out);
  return out;
}

std::string verification_table(const Verification& v) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-4s %14s %10s %10s %10s %10s  %-14s %-14s %s\n", "id",
                "team cost", "|cost d|", "station.", "feasib.", "compl.", "class stored",
                "recomputed", "verdict");
  out += line;
  for (size_t k = 0; k < v.solutions.size(); ++k) {
    const VerifiedSolution& s = v.solutions[k];
    std::string verdict = s.failures.empty() ? "ok" : "FAIL:";
    for (const auto& reason : s.failures) verdict += " " + reason;
    std::snprintf(line, sizeof line, "%-4zu %14.9f %10.2e %10.2e %10.2e %10.2e  %-14s %-14s ", k,
                  s.stored_cost, s.cost_difference, s.stationarity, s.feasibility,
                  s.complementarity, s.stored_class.c_str(), s.recomputed_class.c_str());
    out += line + verdict + "\n";
  }
  if (!v.equilibria.empty()) {
    int failed = 0;
    double residual = 0;
    for (const auto& e : v.equilibria) {
      failed += e.failures.empty() ? 0 : 1;
      residual = std::max(residual, e.residual);
      if (e.failures.empty()) continue;
      std::string why;
      for (const auto& reason : e.failures) why += " " + reason;
      std::snprintf(line, sizeof line,
                    "coordinated_equilibria.sets[%d].equilibria[%d]: residual %.2e, |cost d| "
                    "%.2e, passes stored %s recomputed %s: FAIL:%s\n",
                    e.set, e.index, e.residual, e.cost_difference, e.stored_passes ? "yes" : "no",
                    e.recomputed_passes ? "yes" : "no", why.c_str());
      out += line;
    }
    std::snprintf(line, sizeof line,
                  "%zu equilibria of the partially coordinated games, %d failed (largest residual "
                  "%.1e)\n",
                  v.equilibria.size(), failed, residual);
    out += line;
  }
  std::snprintf(line, sizeof line,
                "%zu solutions, %d failed (tolerances: residual %.1e, relative cost %.1e)\n",
                v.solutions.size(),
                v.failures - static_cast<int>(std::count_if(
                                 v.equilibria.begin(), v.equilibria.end(),
                                 [](const VerifiedEquilibrium& e) { return !e.failures.empty(); })),
                v.tolerance, v.cost_tolerance);
  return out + line;
}

}  // namespace coordkit::app
