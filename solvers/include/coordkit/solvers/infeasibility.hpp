#pragma once
// Is a failed start's end point a certificate of (local) infeasibility? The constraints'
// violation
//   theta(x) = 1/2 sum_j min(g_j(x), 0)^2 + 1/2 sum_j h_j(x)^2
// is minimised over the variable bounds from that point (a projected Levenberg-Marquardt on the
// violated rows); when it stays positive at a point where its projected gradient vanishes, no
// nearby x satisfies the constraints, whatever the objectives: the start ended at a point of local
// infeasibility, as an interior-point method reports it. A point merely near the boundary is not
// taken for one: its violation goes to zero on the way.
#include <Eigen/Dense>
#include <string>

#include "coordkit/problems/compiled_game.hpp"

namespace coordkit::solvers {

struct InfeasibilityTest {
  bool locally_infeasible = false;
  double max_violation = 0.0;  // the largest constraint violation at the end of the descent
  double stationarity = 0.0;   // projected gradient of theta there, relative to |r| |J|
  std::string worst;           // label of the most violated constraint
  int iterations = 0;
};

// Above this violation (infinity norm) a stationary point of theta counts as infeasible.
inline constexpr double kInfeasibleViolation = 1e-6;

// `x` holds the decision variables (the first num_variables() entries of an MCP point).
InfeasibilityTest local_infeasibility(const problems::CompiledGame& game, const Eigen::VectorXd& x,
                                      int max_iterations = 20);

}  // namespace coordkit::solvers
