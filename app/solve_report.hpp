#pragma once
// `coordkit solve` without its command line: a problem file's MCP solved from the given starts,
// seeded random starts and deflation, every distinct solution and the file's known solutions
// found or not, as the report (schema coordkit.mcp-report, docs/report.md) and as the table the
// CLI prints. Shared by the CLI and the Python module, so that both give the same report.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "coordkit/interval/settings.hpp"
#include "coordkit/solvers/model_mcp.hpp"
#include "coordkit/solvers/problem_file.hpp"
#include "start_option.hpp"

namespace coordkit::app {

struct SolveRun {
  std::vector<GivenStart> starts;  // the given starts, named, within the bounds
  solvers::McpSearch search;
  nlohmann::ordered_json report;
  int random_starts = 0;
  bool all_ok = false;  // every given start solved and every known solution found
};

// solve's defaults (fewer starts than an analysis, no deflation), then the file's analysis
// section; the caller applies its own options on top.
interval::RunSettings solve_settings(const solvers::ProblemFile& p);

// `start_mode` as --start (start_option.hpp); `explicit_mode`: the user asked for it.
// Throws UsageError for invalid solver settings, InputError for a start that cannot be used.
SolveRun solve_problem(const solvers::ProblemFile& p, const interval::RunSettings& settings,
                       const std::string& start_mode, bool explicit_mode);

// The table `coordkit solve` prints.
std::string solve_table(const solvers::ProblemFile& p, const SolveRun& run);

}  // namespace coordkit::app
