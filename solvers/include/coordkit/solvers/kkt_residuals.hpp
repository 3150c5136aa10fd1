#pragma once
// KKT residuals of a candidate variational equilibrium (x, y), recomputed from the compiled game
// alone (not from any solver's internal state), per condition.
#include <span>
#include <string>
#include <vector>

#include "coordkit/problems/compiled_game.hpp"

namespace coordkit::solvers {

struct KktResiduals {
  // Per agent: max over its variables of |x_v - mid(l_v, u_v, x_v - d L_i / d x_v)|, the natural
  // residual of stationarity within the variable bounds.
  std::vector<double> stationarity;
  double bound_violation = 0;       // max(0, l - x, x - u)
  double inequality_violation = 0;  // max(0, -g_j)
  double equality_violation = 0;    // max |h_j|
  double complementarity = 0;       // max |y_j g_j| over inequalities
  double multiplier_sign = 0;       // max(0, -y_j) over inequalities
  double max() const;
};

// d L_i / d x_v for every variable v, with i the agent that owns v.
std::vector<double> lagrangian_gradient(const problems::CompiledGame& game,
                                        std::span<const double> x, std::span<const double> y);

KktResiduals kkt_residuals(const problems::CompiledGame& game, std::span<const double> x,
                           std::span<const double> y);

}  // namespace coordkit::solvers
