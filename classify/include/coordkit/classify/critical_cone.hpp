#pragma once
// Active constraints at a solution (x, y) of a constrained game and the linear subspace that the
// second-order tests use: the null space of the Jacobian of the equalities and of the strongly
// active inequalities and bounds (multiplier > 0). Under strict complementarity this subspace is
// the critical cone; with weakly active constraints (active, multiplier = 0) the cone is smaller
// than the subspace, so positive definiteness on the subspace is sufficient, not necessary — the
// active set says `degenerate` then.
#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <span>
#include <string>
#include <vector>

#include "coordkit/problems/compiled_game.hpp"

namespace coordkit::classify {

// Activity is decided on scaled quantities, so that writing a constraint as k * g(x) >= 0 for
// any k > 0 changes nothing:
//  - active: the distance to the constraint's boundary, |g_j| / |grad g_j|_inf (for a bound:
//    the distance to it), at most activity_tolerance * max(1, |x|_inf);
//  - strongly active: the force it exerts, y_j |grad g_j|_inf (for a bound: |dL/dx_v|), above
//    multiplier_tolerance * the force scale max(1, max_k |grad f_k|_inf, max_j |y_j| |grad
//    g_j|_inf).
struct ActiveSetSettings {
  double activity_tolerance = 1e-8;
  double multiplier_tolerance = 1e-8;
  std::string validate() const;
};

struct ActiveSet {
  std::vector<int> equalities;       // constraint indices
  std::vector<int> strongly_active;  // inequality constraint indices
  std::vector<int> weakly_active;    // inequality constraint indices
  std::vector<int> bounds_strong;    // variable indices at a bound with nonzero reduced gradient
  std::vector<int> bounds_weak;      // variable indices at a bound with zero reduced gradient
  bool degenerate() const { return !weakly_active.empty() || !bounds_weak.empty(); }
};

// `dL` is the gradient of the owner's Lagrangian per variable (as in the MCP's F for x).
ActiveSet active_set(const problems::CompiledGame& game, std::span<const double> x,
                     std::span<const double> y, std::span<const double> dL,
                     const ActiveSetSettings& s = {});

// The cone of the second-order tests as constraint rows over all variables: `A` holds the
// gradients of the equalities and strongly active inequalities and unit rows for the strongly
// active bounds; `B` the weakly active ones, signed so that B d >= 0 keeps them satisfied (g >= 0:
// grad g; a lower bound: +e_v; an upper bound: -e_v). `constraints_of` (sorted) limits the
// constraint rows (empty: all).
struct ActiveRows {
  Eigen::SparseMatrix<double> A, B;
};
ActiveRows active_rows(const problems::CompiledGame& game, std::span<const double> x,
                       const ActiveSet& active, const std::vector<int>& constraints_of = {});

}  // namespace coordkit::classify
