// coordkit solve FILE: a `kind: mcp` problem solved from seeded random starts (and optionally
// by deflation); every distinct solution with its residual, in DIR/report.json and a table.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "coordkit/problems/loader.hpp"
#include "coordkit/solvers/model_mcp.hpp"

namespace coordkit::app {

int run_solve(const std::vector<std::string>& args) {
  po::options_description d("coordkit solve options");
  d.add_options()("file", po::value<std::string>()->required(), "a kind: mcp problem file")(
      "starts", po::value<int>(), "random starts (file: analysis.starts; default 100)")(
      "seed", po::value<unsigned long long>(), "seed of the starts (default 1)")(
      "scale", po::value<double>(), "standard deviation of the starts (default 1)")(
      "deflation-starts", po::value<int>(), "deflated searches from the first starts (default 0)")(
      "out,o", po::value<std::string>()->default_value("out"), "output directory for report.json")(
      "quiet,q", "no table");
  po::variables_map vm;
  if (!parse_command_line(
          args, d, "file",
          "usage: coordkit solve FILE [--starts N] [--seed S] [--deflation-starts K] [--out DIR]\n"
          "Solves a kind: mcp problem (docs/problem-format.md) from random starts with the\n"
          "semismooth Newton method and lists every distinct solution.",
          vm))
    return kOk;
  const std::string file = vm["file"].as<std::string>();
  const problems::McpModel model = problems::load_mcp(file);
  const problems::CompiledMcpModel m = problems::compile(model);
  solvers::McpSearchSettings s;
  const auto& a = model.analysis;
  if (a.starts) s.starts = *a.starts;
  if (a.seed) s.seed = *a.seed;
  if (a.start_scale) s.scale = *a.start_scale;
  if (a.deflation_starts) s.deflation_starts = *a.deflation_starts;
  if (a.tolerance) s.newton.tolerance = *a.tolerance;
  if (a.max_iterations) s.newton.max_iterations = *a.max_iterations;
  if (a.duplicate_tolerance) s.duplicate_tolerance = *a.duplicate_tolerance;
  if (vm.count("starts")) s.starts = vm["starts"].as<int>();
  if (vm.count("seed")) s.seed = vm["seed"].as<unsigned long long>();
  if (vm.count("scale")) s.scale = vm["scale"].as<double>();
  if (vm.count("deflation-starts")) s.deflation_starts = vm["deflation-starts"].as<int>();
  if (s.starts < 0 || s.deflation_starts < 0 || !(s.scale > 0))
    throw UsageError("starts and deflation starts must be >= 0, scale > 0");
  if (const std::string e = s.newton.validate(); !e.empty()) throw UsageError(e);
  const solvers::McpSearch r = solvers::search_mcp(m, s);

  using json = nlohmann::ordered_json;
  json vars = json::array();
  for (size_t i = 0; i < m.dimension(); ++i)
    vars.push_back(
        {{"name", m.names()[i]},
         {"lower", std::isfinite(m.bounds()[i].lower) ? json(m.bounds()[i].lower) : json("-inf")},
         {"upper", std::isfinite(m.bounds()[i].upper) ? json(m.bounds()[i].upper) : json("inf")}});
  json failures = json::object();
  for (const auto& [k, v] : r.failures_by_status) failures[k] = v;
  json sols = json::array();
  for (size_t k = 0; k < r.solutions.size(); ++k) {
    const auto& sol = r.solutions[k];
    json values = json::object(), at_lower = json::array(), at_upper = json::array();
    for (size_t i = 0; i < m.dimension(); ++i) {
      values[m.names()[i]] = sol.z(static_cast<long>(i));
      if (std::abs(sol.z(static_cast<long>(i)) - m.bounds()[i].lower) <= 1e-9)
        at_lower.push_back(m.names()[i]);
      if (std::abs(sol.z(static_cast<long>(i)) - m.bounds()[i].upper) <= 1e-9)
        at_upper.push_back(m.names()[i]);
    }
    sols.push_back({{"id", k},
                    {"values", values},
                    {"hits", sol.hits},
                    {"origin", sol.origin},
                    {"natural_residual", sol.solve.natural_residual},
                    {"iterations", sol.solve.iterations},
                    {"at_lower_bound", at_lower},
                    {"at_upper_bound", at_upper}});
  }
  const json report = {
      {"schema", "coordkit.mcp-report"},
      {"schema_version", 1},
      {"problem", {{"file", file}, {"name", m.name()}, {"variables", vars}}},
      {"settings",
       {{"starts", s.starts},
        {"seed", s.seed},
        {"scale", s.scale},
        {"deflation_starts", s.deflation_starts},
        {"tolerance", s.newton.tolerance}}},
      {"starts",
       {{"converged", r.converged}, {"failed_by_status", failures}, {"newton_solves", r.solves}}},
      {"solutions", sols}};
  const std::filesystem::path dir(vm["out"].as<std::string>());
  ensure_directory(dir.string());
  write_output((dir / "report.json").string(), report.dump(2) + "\n");
  if (!vm.count("quiet")) {
    std::printf("%s: %d of %d starts converged, %zu distinct solutions, %d Newton solves\n",
                m.name().c_str(), r.converged, s.starts, r.solutions.size(), r.solves);
    for (size_t k = 0; k < r.solutions.size(); ++k) {
      std::printf("  %zu (%s, %d hits, residual %.1e):", k, r.solutions[k].origin.c_str(),
                  r.solutions[k].hits, r.solutions[k].solve.natural_residual);
      for (size_t i = 0; i < m.dimension(); ++i)
        std::printf(" %s = %.9g", m.names()[i].c_str(), r.solutions[k].z(static_cast<long>(i)));
      std::printf("\n");
    }
    std::printf("report: %s\n", (dir / "report.json").string().c_str());
  }
  return kOk;
}

}  // namespace coordkit::app
