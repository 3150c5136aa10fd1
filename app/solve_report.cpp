#include "solve_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>

#include "cli.hpp"
#include "coordkit/solvers/game_mcp.hpp"
#include "coordkit/solvers/multistart.hpp"
#include "coordkit/solvers/solution_set.hpp"

namespace coordkit::app {

namespace {

using json = nlohmann::ordered_json;

[[gnu::format(printf, 2, 3)]] void appendf(std::string& out, const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(buffer, sizeof buffer, format, args);
  va_end(args);
  if (n >= static_cast<int>(sizeof buffer)) {  // a long label: format again into the string
    std::string longer(static_cast<size_t>(n) + 1, '\0');
    va_start(args, format);
    std::vsnprintf(longer.data(), longer.size(), format, args);
    va_end(args);
    longer.pop_back();
    out += longer;
  } else if (n > 0) {
    out += buffer;
  }
}

// A game: the analysis' own search (solvers/multistart.hpp) -- starts whose states follow the
// dynamics, multipliers from the file's multiplier_scale, a solver set up once per thread, the
// threads, the mirror images, then deflation -- so that solve finds and numbers the solutions as
// analyze does; the given starts come last (their solutions are matched to those found). A
// game's MCP solved from plain normal starts converged on 0 of 20 doorway starts that analyze
// solves.
solvers::McpSearch search_game(const problems::CompiledGame& g, const solvers::Mcp& mcp,
                               const interval::RunSettings& rs,
                               const std::vector<Eigen::VectorXd>& given_starts) {
  const solvers::MultistartSettings& ms = rs.analysis.multistart;
  solvers::MultistartResult out;
  if (ms.starts > 0) out = solvers::run_multistart(g, ms);
  solvers::McpSearch r;
  if (rs.analysis.deflation.starts > 0)
    r.solves += solvers::run_deflation(g, ms, rs.analysis.deflation, out).solves;
  if (ms.cancelled()) throw solvers::Cancelled();
  solvers::RestartingSolver solver(mcp, ms.newton);
  for (const Eigen::VectorXd& z0 : given_starts) {
    auto [one, id] = solvers::add_given_start(g, ms, solver, z0, out);
    r.solves += one.attempts;
    if (id >= 0)
      ++r.converged;
    else
      ++r.failures_by_status[one.status == solvers::SolveStatus::Solved
                                 ? solvers::kNonFiniteCost
                                 : solvers::to_string(one.status)];
    r.given.push_back({std::move(one), id});
  }
  r.converged += out.converged;
  r.solves += static_cast<int>(out.solution_of_start.size()) + out.symmetry_solves;
  for (const auto& [status, count] : out.failures_by_status) r.failures_by_status[status] += count;
  for (auto& sol : out.solutions)
    r.solutions.push_back({sol.z, sol.hits, sol.origin, std::move(sol.solve)});
  return r;
}

}  // namespace

// Where solve's defaults differ from an analysis': fewer starts, no deflation; then the file's
// analysis section.
interval::RunSettings solve_settings(const solvers::ProblemFile& p) {
  interval::RunSettings s;
  const solvers::McpSearchSettings search;
  s.analysis.multistart.starts = search.starts;
  s.analysis.deflation.starts = search.deflation_starts;
  interval::apply_file_settings(p.analysis, s);
  return s;
}

SolveRun solve_problem(const solvers::ProblemFile& p, const interval::RunSettings& settings,
                       const std::string& start_mode, bool explicit_mode) {
  const solvers::Mcp& mcp = *p.mcp;
  const std::string& file = p.file;
  solvers::McpSearchSettings s;
  const auto& m = settings.analysis.multistart;
  s.starts = m.starts;
  s.seed = m.seed;
  s.scale = m.distribution.scale;
  s.deflation_starts = settings.analysis.deflation.starts;
  s.duplicate_tolerance = m.duplicate_tolerance;
  s.newton = m.newton;
  s.cancel = m.cancel;
  s.processes = m.processes;
  if (const std::string e = s.newton.validate(); !e.empty()) throw UsageError(e);
  SolveRun run;
  run.random_starts = s.starts;
  run.starts = given_starts(start_mode, explicit_mode, p.starts, p.labels, mcp, file,
                            p.game ? p.game->horizon() : 1);
  const std::vector<GivenStart>& starts = run.starts;
  s.given_starts = points_of(starts);
  // Known solutions resolved before solving, so that a misspelt name fails fast.
  std::vector<Eigen::VectorXd> known;
  for (const auto& sol : p.solutions) known.push_back(solvers::point_over(sol, p, std::nan("")));
  run.search =
      p.game ? search_game(*p.game, mcp, settings, s.given_starts) : solvers::search_mcp(mcp, s);

  const solvers::McpSearch& r = run.search;
  using json = nlohmann::ordered_json;
  auto values_of = [&](const Eigen::VectorXd& z) {
    json values = json::object();
    for (size_t i = 0; i < p.labels.size(); ++i) values[p.labels[i]] = z(static_cast<long>(i));
    return values;
  };
  json vars = json::array();
  for (int i = 0; i < mcp.dimension(); ++i)
    vars.push_back({{"name", p.labels[static_cast<size_t>(i)]},
                    {"lower", std::isfinite(mcp.lower()(i)) ? json(mcp.lower()(i)) : json("-inf")},
                    {"upper", std::isfinite(mcp.upper()(i)) ? json(mcp.upper()(i)) : json("inf")}});
  json failures = json::object();
  for (const auto& [k, v] : r.failures_by_status) failures[k] = v;
  // Non-isolated solutions (solvers/solution_set.hpp).
  std::vector<Eigen::VectorXd> points;
  for (const auto& sol : r.solutions) points.push_back(sol.z);
  const solvers::SolutionSets grouped =
      solvers::solution_sets(mcp, points, 10 * s.newton.tolerance);
  const std::vector<int>& dimension = grouped.local_dimension;
  json sets = json::array();
  for (const auto& set : grouped.sets)
    sets.push_back({{"dimension", set.dimension}, {"solutions", set.members}});
  json sols = json::array();
  for (size_t k = 0; k < r.solutions.size(); ++k) {
    const auto& sol = r.solutions[k];
    json at_lower = json::array(), at_upper = json::array();
    for (int i = 0; i < mcp.dimension(); ++i) {
      if (std::abs(sol.z(i) - mcp.lower()(i)) <= 1e-9)
        at_lower.push_back(p.labels[static_cast<size_t>(i)]);
      if (std::abs(sol.z(i) - mcp.upper()(i)) <= 1e-9)
        at_upper.push_back(p.labels[static_cast<size_t>(i)]);
    }
    sols.push_back({{"id", k},
                    {"values", values_of(sol.z)},
                    {"hits", sol.hits},
                    {"origin", sol.origin},
                    {"natural_residual", sol.solve.natural_residual},
                    {"iterations", sol.solve.iterations},
                    {"at_lower_bound", at_lower},
                    {"at_upper_bound", at_upper},
                    {"local_dimension", dimension[k] >= 0 ? json(dimension[k]) : json(nullptr)}});
  }
  bool all_ok = true;
  json given = json::array();
  for (size_t k = 0; k < r.given.size(); ++k) {
    const auto& g = r.given[k];
    all_ok = all_ok && g.solution >= 0;
    json entry = {{"name", starts[k].name},
                  {"status", solvers::to_string(g.solve.status)},
                  {"message", g.solve.message},
                  {"natural_residual", g.solve.natural_residual},
                  {"iterations", g.solve.total_iterations},
                  {"final_attempt_iterations", g.solve.iterations},
                  {"smoothing_steps", g.solve.smoothing_steps},
                  {"attempts", g.solve.attempts},
                  {"function_evaluations", g.solve.function_evaluations},
                  {"jacobian_evaluations", g.solve.jacobian_evaluations},
                  {"seconds", g.solve.seconds},
                  {"clamped_into_bounds", starts[k].clamped},
                  {"solution", g.solution >= 0 ? json(g.solution) : json(nullptr)}};
    // Where a failed start ended, for a look at what went wrong.
    if (g.solution < 0 && g.solve.z.size() == mcp.dimension())
      entry["final_point"] = values_of(g.solve.z);
    given.push_back(std::move(entry));
  }
  // A known solution is found when a distinct solution agrees on every component it gives.
  json known_json = json::array();
  std::vector<int> known_match(known.size(), -1);
  for (size_t k = 0; k < known.size(); ++k) {
    double best = std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < r.solutions.size(); ++j) {
      double dist = 0;
      for (long i = 0; i < known[k].size(); ++i)
        if (!std::isnan(known[k](i)))
          dist = std::max(dist, std::abs(r.solutions[j].z(i) - known[k](i)) /
                                    std::max(1.0, std::abs(known[k](i))));
      if (dist < best) best = dist, known_match[k] = static_cast<int>(j);
    }
    const bool found = best <= settings.solution_tolerance;
    all_ok = all_ok && found;
    json given_values = json::object();
    const auto& known_point = p.solutions[k];
    for (size_t i = 0; i < known_point.names.size(); ++i)
      given_values[known_point.names[i]] =
          i < known_point.waypoints.size() && !known_point.waypoints[i].empty()
              ? json(known_point.waypoints[i])
              : json(known_point.values[i]);
    known_json.push_back({{"values", given_values},
                          {"found", found},
                          {"solution", found ? json(known_match[k]) : json(nullptr)},
                          {"relative_distance", std::isfinite(best) ? json(best) : json(nullptr)}});
  }
  run.report = {{"schema", "coordkit.mcp-report"},
                {"schema_version", 1},
                {"problem",
                 {{"file", file},
                  {"name", p.name},
                  {"kind", p.game ? "game (KKT system, shared multipliers)" : "mcp"},
                  {"variables", vars}}},
                {"settings",
                 {{"starts", s.starts},
                  {"seed", s.seed},
                  {"scale", s.scale},
                  {"deflation_starts", s.deflation_starts},
                  {"tolerance", s.newton.tolerance}}},
                {"given_starts", given},
                {"starts",
                 {{"converged", r.converged},
                  {"failed_by_status", failures},
                  {"newton_solves", r.solves},
                  {"ranks", solvers::process_count(s.processes)}}},
                {"solutions", sols},
                {"non_isolated_sets", sets},
                {"known_solutions", known_json}};
  run.all_ok = all_ok;
  return run;
}

std::string solve_table(const solvers::ProblemFile& p, const SolveRun& run) {
  const solvers::McpSearch& r = run.search;
  const std::vector<GivenStart>& starts = run.starts;
  const solvers::Mcp& mcp = *p.mcp;
  const json& sets = run.report["non_isolated_sets"];
  const json& known_json = run.report["known_solutions"];
  std::string out;
  appendf(out, "%s: %d of %zu starts converged, %zu distinct solutions, %d Newton solves\n",
          p.name.c_str(), r.converged, static_cast<size_t>(run.random_starts) + r.given.size(),
          r.solutions.size(), r.solves);
  for (size_t k = 0; k < r.given.size(); ++k) {
    const auto& g = r.given[k].solve;
    const std::string smoothing =
        g.smoothing_steps > 0 ? ", " + std::to_string(g.smoothing_steps) + " smoothing steps" : "";
    appendf(out, "  start %s: %s after %d iterations (%d attempts%s), residual %.1e, %.3f s\n",
            starts[k].name.c_str(), solvers::to_string(g.status), g.total_iterations, g.attempts,
            smoothing.c_str(), g.natural_residual, g.seconds);
    if (!starts[k].clamped.empty())
      appendf(out, "    note: %zu components were outside their bounds and were clamped\n",
              starts[k].clamped.size());
  }
  for (size_t k = 0; k < r.solutions.size(); ++k) {
    appendf(out, "  %zu (%s, %d hits, residual %.1e):", k, r.solutions[k].origin.c_str(),
            r.solutions[k].hits, r.solutions[k].solve.natural_residual);
    for (int i = 0; i < mcp.dimension(); ++i)
      appendf(out, " %s = %.9g", p.labels[static_cast<size_t>(i)].c_str(), r.solutions[k].z(i));
    appendf(out, "\n");
  }
  for (const auto& set : sets)
    appendf(out, "  not isolated: %zu of the solutions lie on one set of dimension %d\n",
            set["solutions"].size(), set["dimension"].get<int>());
  for (size_t k = 0; k < known_json.size(); ++k)
    appendf(out, "  known solution %zu: %s\n", k + 1,
            known_json[k]["found"].get<bool>() ? "found" : "NOT found");
  return out;
}

}  // namespace coordkit::app
