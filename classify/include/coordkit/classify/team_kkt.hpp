#pragma once
// First order of the team problem at a point x of a game:
//   minimise F(x) = sum_k w_k f_k(x)  subject to every constraint (shared and private) and bound,
// with the team's own multipliers. The multipliers of the active constraints and bounds are the
// least-squares fit of grad F, sign-constrained for inequalities and bounds (Lawson-Hanson):
//   min | grad F - sum_j lambda_j grad c_j - sum_v nu_v (+-e_v) |,  lambda_ineq >= 0, nu >= 0.
// The point is a team KKT point when the residual r of that fit is at most tolerance times the
// solution's force scale max(1, |grad F|_inf, max_j |y_j| |grad c_j|_inf) (y the equilibrium's
// multipliers; all variables, so one scale for every restriction below). Otherwise d = -r moves
// along every active equality, into every active inequality and bound, and has grad F'd = -|r|^2 <
// 0: a first-order direction in which the team improves (Farkas).
//
// `moving` restricts the problem to the directions that move only those variables (the others
// held fixed): rows of the variables in `moving`, constraints that involve one of them. A point
// that is a team KKT point stays one on every restriction, with the same multipliers.
#include <Eigen/Dense>
#include <span>
#include <string>
#include <vector>

#include "coordkit/classify/critical_cone.hpp"
#include "coordkit/problems/compiled_game.hpp"

namespace coordkit::classify {

struct TeamKktSettings {
  double tolerance = 1e-6;  // relative to the force scale (above)
  std::string validate() const;
};

struct TeamKkt {
  bool satisfied = false;
  double residual = 0.0;  // |r|_inf at the fitted multipliers
  double scale = 1.0;     // the force scale the residual is compared with (see above)
  // The equilibrium's own multipliers already satisfy the team's conditions (always so in a team
  // game whose private constraints involve only their owner's variables).
  bool equilibrium_multipliers = false;
  std::vector<double> multipliers;      // per constraint (0 where inactive)
  std::vector<double> dL;               // d(F - lambda'c)/dx_v per variable (bound forces)
  Eigen::VectorXd improving_direction;  // when not satisfied: -r / |r|_inf over all variables
};

// `y` are the equilibrium's multipliers; `active` gives the active constraints and bounds (the
// strongly/weakly split is not used). `moving` sorted, empty: every variable.
TeamKkt team_kkt(const problems::CompiledGame& game, std::span<const double> x,
                 std::span<const double> y, const ActiveSet& active,
                 const std::vector<int>& moving = {}, const TeamKktSettings& s = {});

}  // namespace coordkit::classify
