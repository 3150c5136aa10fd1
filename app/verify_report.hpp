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

struct Verification {
  std::vector<VerifiedSolution> solutions;  // in the report's order
  int failures = 0;                         // solutions with a failure
  double tolerance = 0, cost_tolerance = 0;
};

// `problem_file` "": the file the report names. Throws InputError when the report cannot be read
// or does not match the problem, UsageError for a tolerance that is not a finite number >= 0.
Verification verify_report(const std::string& report_path, const std::string& problem_file,
                           double tolerance, double cost_tolerance);

// The table `coordkit verify` prints.
std::string verification_table(const Verification& v);

}  // namespace coordkit::app
