#pragma once
// The second-order tests of an equilibrium of a partially coordinated game (a coalition C
// choosing its members' controls jointly on the stages S, solvers/partial_game_mcp.hpp):
//   - the coalition's test: the Hessian of L_C on the critical cone of its directions (C's
//     controls at S, with C's states following the linearised dynamics), restricted by the active
//     constraints of L_C;
//   - each agent's own test on its whole trajectory, as the paper's (ind_hessian): its
//     Lagrangian's Hessian on the critical cone of its own variables and constraints.
// One threshold for every block: relative_tolerance * max(1, spectral radius of L_C's Hessian),
// as the classification of the game's solutions uses the team Hessian's. For a team game with C
// every agent these are exactly the paper's tests of coordination on S (eqs. set_Hessian and
// ind_hessian).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "coordkit/classify/classification.hpp"
#include "coordkit/solvers/partial_game_mcp.hpp"

namespace coordkit::classify {

struct PartialEquilibriumVerdict {
  double threshold = 0.0;
  BlockEvidence coalition;            // L_C on the coalition's directions
  std::vector<BlockEvidence> agents;  // each agent's own test
  bool exact = true;                  // every cone test decided
  std::string inconclusive_reason;
  bool passes() const;
};

// `z` = (x, y, nu), a solution of `mcp`. `mcp` is evaluated (one instance per thread).
PartialEquilibriumVerdict classify_partial_equilibrium(const solvers::PartialGameMcp& mcp,
                                                       const Eigen::VectorXd& z,
                                                       const ClassificationSettings& settings);

}  // namespace coordkit::classify
