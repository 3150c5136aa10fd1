#pragma once
// The cones of the second-order tests built from a compiled game: a Hessian in the game's pattern
// as a sparse matrix, and each agent's own test (its Lagrangian's Hessian on the directions of its
// own variables, restricted by the active constraints of its Lagrangian).
#include <span>
#include <vector>

#include "coordkit/classify/cone.hpp"
#include "coordkit/classify/critical_cone.hpp"
#include "coordkit/problems/compiled_game.hpp"

namespace coordkit::classify {

// A Hessian (lower-triangle values in the game's hessian_pattern) with both triangles.
SparseMatrix sparse_hessian(const problems::CompiledGame& g, std::span<const double> values);

// One flag per variable: a control (the cones' Cone::control).
std::vector<char> control_flags(const problems::CompiledGame& g);

// Agent i's own second-order test at (x, y): the Hessian of L_i on its own variables, with the
// active rows of the constraints in L_i (shared or private to i).
Cone agent_cone(const problems::CompiledGame& g, int agent, std::span<const double> x,
                std::span<const double> y, const ActiveSet& active,
                problems::CompiledGame::Workspace& ws);

}  // namespace coordkit::classify
