#pragma once
// `coordkit verify` without its command line: every residual, cost and second-order verdict of
// a stored analysis report recomputed from the problem and the stored variables and
// multipliers. Shared by the CLI and the Python module.
#include <string>
#include <vector>

namespace coordkit::app {

struct VerifiedSolution {
  double stored_cost = 0, cost_difference = 0;
  double stationarity = 0, feasibility = 0, complementarity = 0;  // largest residual of each
  std::string stored_class, recomputed_class;
  std::vector<std::string> failures;  // "residual", "cost", "class", "coordinated sets"
};

// An equilibrium of a partially coordinated game (the report's coordinated_equilibria):
// its residual in that game's MCP, its team cost and whether it passes that game's tests,
// recomputed from its stored point (or, for one named by `solution`, that solution's).
struct VerifiedEquilibrium {
  int set = 0, index = 0;  // coordinated_equilibria.sets[set].equilibria[index]
  double residual = 0, cost_difference = 0;
  bool stored_passes = false, recomputed_passes = false;
  std::vector<std::string> failures;  // "residual", "cost", "passes", "members"
};

struct Verification {
  std::vector<VerifiedSolution> solutions;  // in the report's order
  std::vector<VerifiedEquilibrium> equilibria;
  int failures = 0;  // solutions and equilibria with a failure
  double tolerance = 0, cost_tolerance = 0;
};

// `problem_file` "": the file the report names. Throws InputError when the report cannot be read
// or does not match the problem, UsageError for a tolerance that is not a finite number >= 0.
Verification verify_report(const std::string& report_path, const std::string& problem_file,
                           double tolerance, double cost_tolerance);

// The table `coordkit verify` prints.
std::string verification_table(const Verification& v);

}  // namespace coordkit::app
