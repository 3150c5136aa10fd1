#pragma once
// Lowers a game's collisions and obstacles into constraints at horizon T (compile() calls it).
#include "coordkit/problems/geometry.hpp"

namespace coordkit::problems {

// The game with one constraint per pair and per (obstacle, agent), and per substep, appended
// after its own; `out` receives what was resolved, for the checks between samples.
Game lower_geometry(const Game& game, int horizon, Geometry& out);

}  // namespace coordkit::problems
