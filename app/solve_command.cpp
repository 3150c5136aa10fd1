// coordkit solve FILE: a complementarity problem solved from its standard start (the file's
// `start:`) and seeded random starts, optionally by deflation; every distinct solution with its
// residual and the file's known solutions (`solutions:`) found or not, in DIR/report.json and a
// table. A `kind: mcp` file is solved as written; a game file as the KKT system of all agents
// with shared multipliers (its variational equilibria).
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli.hpp"
#include "command_failure.hpp"
#include "mpi_process_group.hpp"
#include "settings_options.hpp"
#include "solve_report.hpp"

namespace coordkit::app {

int run_solve(const std::vector<std::string>& args) {
  po::options_description d("coordkit solve options");
  d.add_options()("file", po::value<std::string>()->required(),
                  "a kind: mcp problem file or a game file")(
      "start", po::value<std::string>(),
      "standard (every start of the file's start: / starts:, the default), none, one start's "
      "name, name=value,..., or REPORT.json[:K] (the solutions of a previous report)")(
      "check", "exit 3 unless every given start solves and every known solution is found")(
      "out,o", po::value<std::string>()->default_value("out"), "output directory for report.json")(
      "quiet,q", "no table");
  add_setting_options(d,
                      {"starts", "seed", "scale", "deflation_starts", "tolerance", "max_iterations",
                       "stagnation_iterations", "proximal_stages", "smoothing"});
  po::variables_map vm;
  if (!parse_command_line(
          args, d, "file",
          "usage: coordkit solve FILE [--start standard|none|START|NAME=V,...] [--starts N] "
          "[--seed S]\n"
          "                           [--deflation-starts K] [--check] [--out DIR]\n"
          "Solves a complementarity problem with the semismooth Newton method from the file's\n"
          "standard start and random starts, and lists every distinct solution. A game file is\n"
          "solved as its KKT system with shared multipliers (variables by label, multipliers\n"
          "as y.LABEL; see docs/problem-format.md).",
          vm))
    return kOk;
  const std::string file = vm["file"].as<std::string>();
  const solvers::ProblemFile p = solvers::load_problem_file(file);
  interval::RunSettings settings = solve_settings(p);
  apply_setting_options(vm, settings);
  settings.analysis.multistart.processes = process_group();  // under mpirun: shared starts
  const SolveRun run =
      solve_problem(p, settings, vm.count("start") ? vm["start"].as<std::string>() : "standard",
                    vm.count("start") > 0);
  const std::filesystem::path dir(vm["out"].as<std::string>());
  ensure_directory(dir.string());
  write_json((dir / "report.json").string(), run.report);
  if (!vm.count("quiet") && is_writer())
    std::printf("%sreport: %s\n", solve_table(p, run).c_str(),
                (dir / "report.json").string().c_str());
  const solvers::McpSearch& r = run.search;
  if (r.solutions.empty())
    throw CommandFailure("no solution: none of the " +
                         std::to_string(static_cast<size_t>(run.random_starts) + r.given.size()) +
                         " starts converged (the report lists the failures by status)");
  if (vm.count("check") && !run.all_ok)
    throw CommandFailure(
        "check failed: a given start failed or a known solution was not found (see the report)");
  return kOk;
}

}  // namespace coordkit::app
