// coordkit verify REPORT.json: recompute every residual and every second-order verdict of a
// stored report from its variables and multipliers, and fail loudly when something differs.
#include <cstdio>

#include "cli.hpp"
#include "verify_report.hpp"

namespace coordkit::app {

int run_verify(const std::vector<std::string>& args) {
  po::options_description d("coordkit verify options");
  d.add_options()("report", po::value<std::string>()->required(),
                  "report.json written by coordkit analyze")(
      "problem", po::value<std::string>(),
      "the problem file (default: the one named in the report)")(
      "tol", po::value<double>()->default_value(1e-8),
      "largest accepted KKT residual (any condition)")("cost-tol",
                                                       po::value<double>()->default_value(1e-9),
                                                       "largest accepted relative cost difference");
  po::variables_map vm;
  if (!parse_command_line(
          args, d, "report",
          "usage: coordkit verify REPORT.json [--problem FILE] [--tol T] [--cost-tol C]\n"
          "Recomputes every solution's KKT residuals, cost and second-order verdicts\n"
          "from the problem and the stored variables and multipliers. Exit code 3 when\n"
          "a residual exceeds --tol or a cost or verdict differs.",
          vm))
    return kOk;
  const Verification v =
      verify_report(vm["report"].as<std::string>(),
                    vm.count("problem") ? vm["problem"].as<std::string>() : std::string(),
                    vm["tol"].as<double>(), vm["cost-tol"].as<double>());
  std::fputs(verification_table(v).c_str(), stdout);
  return v.failures ? kFailure : kOk;
}

}  // namespace coordkit::app
