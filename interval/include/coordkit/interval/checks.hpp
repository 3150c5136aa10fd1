#pragma once
// Independent cross-checks of an analysis (`coordkit analyze --checks`):
//  - Ipopt on the joint problem from each solution perturbed in random directions: a coordinated
//    solution must be recovered (same point, same cost); from an uncoordinated one Ipopt must
//    leave for a strictly lower cost.
//  - Ipopt from the multistart's own random starts: every local minimum it finds that is an
//    equilibrium of the game must be one of the solutions classified coordinated; the ones the
//    multistart missed are listed (team minima that are no equilibrium are only counted).
//  - NLopt (SLSQP) best responses at every solution whose agent blocks are positive definite,
//    from the solution and from small perturbations: no agent may improve (a Nash check).
#include <string>
#include <vector>

#include "coordkit/interval/analysis.hpp"
#include "coordkit/solvers/cross_checks.hpp"

namespace coordkit::interval {

struct CheckSettings {
  int perturbations = 4;          // perturbed Ipopt starts per solution (and NLopt starts + 1)
  double perturbation = 1e-3;     // size relative to max(1, |x|_inf)
  int ipopt_starts = 200;         // Ipopt from the first this many multistart starts
  double point_tolerance = 1e-6;  // relative, infinity norm: the same point
  double cost_tolerance = 1e-9;   // relative: the same cost / an improvement
  std::uint64_t seed = 99;
};

struct SolutionChecks {
  // Ipopt from perturbed starts.
  int ipopt_runs = 0, ipopt_recovered = 0, ipopt_lower_cost = 0, ipopt_elsewhere = 0,
      ipopt_failed = 0;
  double ipopt_best_cost = 0.0;
  std::string ipopt_verdict;  // "pass", "fail" or "not applicable"
  // NLopt best responses: the largest improvement each agent found, relative to max(1, |f_i|).
  std::vector<double> best_response_improvement;
  std::vector<std::string> best_response_status;
  std::string nash_verdict;  // "pass", "fail" or "not applicable"
};

struct MissedMinimum {
  double cost = 0.0;
  Eigen::VectorXd x;
  int start = 0;
};

struct StartChecks {
  int starts = 0, converged = 0, local_minima = 0, matched = 0, matched_not_coordinated = 0;
  int not_equilibria = 0;  // team local minima that are not equilibria of the game (not missed)
  std::vector<MissedMinimum> missed;  // local minima that no distinct solution matches
  std::string verdict;  // "pass" when every local minimum matched a coordinated solution
};

struct CrossChecks {
  CheckSettings settings;
  std::vector<SolutionChecks> solutions;
  StartChecks starts;
  bool all_passed = true;
};

CrossChecks run_cross_checks(const problems::CompiledGame& game, const Analysis& analysis,
                             const CheckSettings& settings = {});

}  // namespace coordkit::interval
