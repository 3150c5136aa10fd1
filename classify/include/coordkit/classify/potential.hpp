#pragma once
// Is a general-sum game a (weighted) potential game? It is when the agents' own gradients
// w_i grad_{x_i} f_i have a common potential P, i.e. when their Jacobian is symmetric:
//   w_i d2 f_i / dx_r dx_c = w_j d2 f_j / dx_r dx_c  for r owned by i, c owned by j != i.
// Then the equilibria are the stationary points of P; otherwise they are in general no
// first-order points of any one objective, the team's included. Decided at seeded random points
// (exact for polynomial games of degree <= 2; a witness entry is kept when it fails).
#include <cstdint>
#include <string>

#include "coordkit/problems/compiled_game.hpp"

namespace coordkit::classify {

struct PotentialTest {
  bool general_sum = false;  // false: a team game, its objective is the potential
  bool potential = true;
  double asymmetry = 0.0;  // largest relative difference of the two sides above
  std::string witness;     // "d2 f_a / d a.x d b.x = 1, d2 f_b / d a.x d b.x = 0"
};

PotentialTest potential_game_test(const problems::CompiledGame& game, int samples = 3,
                                  std::uint64_t seed = 7);

}  // namespace coordkit::classify
