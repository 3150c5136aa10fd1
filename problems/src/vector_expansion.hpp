#pragma once
// Vectors of the expression language, expanded into scalar expressions before compile() puts
// anything into the graph: an agent's vector variables (`a.p` for (a.px, a.py)), literals
// [x, y], elementwise + and -, a scalar times or over a vector, and norm, sq_norm and dot.
#include "coordkit/problems/game.hpp"

namespace coordkit::problems {

// The game with every expression's vectors expanded; expressions without vectors are kept as
// they are (the same tree). A vector where a number is needed, vectors of different sizes, or a
// vector given to a scalar function is an InputError at the expression.
Game expand_vectors(const Game& game);

}  // namespace coordkit::problems
