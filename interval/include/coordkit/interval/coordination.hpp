#pragma once
// The paper's coordination problem (eq. dyn_stack_coordination) over the intervals S of a family:
//   min_{p in simplex}  sum_S  c_S (p_S - q_S)^2 + p_S fbar(S).
// It is a separable QP on the simplex: its KKT conditions give p_S(nu) = max(0, q_S +
// (nu - fbar_S) / (2 c_S)) with one multiplier nu of sum p = 1, and sum_S p_S(nu) is monotone
// and piecewise linear in nu, so it is solved exactly by sorting the breakpoints.
#include <string>
#include <vector>

namespace coordkit::interval {

struct CoordinationSolution {
  std::vector<double> p;
  double objective = 0.0;
  double multiplier = 0.0;  // nu, the multiplier of sum p = 1
  double kkt_residual =
      0.0;  // max over stationarity, sign of the bound multipliers, sum p = 1, p >= 0
};

// c_S > 0; sizes equal and nonempty; throws std::invalid_argument otherwise.
CoordinationSolution solve_coordination(const std::vector<double>& c, const std::vector<double>& q,
                                        const std::vector<double>& fbar);

// The KKT residual of any p for the problem (used for the report and by tests).
double coordination_kkt_residual(const std::vector<double>& c, const std::vector<double>& q,
                                 const std::vector<double>& fbar, const std::vector<double>& p,
                                 double multiplier);

}  // namespace coordkit::interval
