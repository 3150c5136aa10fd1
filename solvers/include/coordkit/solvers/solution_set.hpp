#pragma once
// Non-isolated solutions. At a solution z, the components strictly inside their box and those on
// a bound with F_i = 0 may move; the others are held by their bound. The local dimension is the
// nullity of J restricted to the equations F_i = 0 of the movable components and to their
// columns, counting only the kernel directions along which a step of 1e-3 stays a solution: 0
// for an isolated solution (a singular one too, such as the root of (z - 1)^2), d > 0 when z lies
// on a d-dimensional set of solutions (Mathiesen's segment (t, 0, 0, 0)). Two solutions belong to
// one set when one of them has positive dimension and the segment between them consists of
// solutions too.
#include <Eigen/Dense>
#include <vector>

#include "coordkit/solvers/mcp.hpp"

namespace coordkit::solvers {

// The local dimension at z, or -1 when J is singular there and the problem is too large for the
// dense rank test (more than kLocalDimensionLimit components). A sparse LU first: a nonsingular
// J (most solutions) is an isolated solution at any size.
inline constexpr int kLocalDimensionLimit = 1000;
int local_dimension(const Mcp& mcp, const Eigen::VectorXd& z);

// True when the points at 1/4, 1/2 and 3/4 of the segment from a to b have a natural residual
// at most `tolerance`.
bool joined_by_solutions(const Mcp& mcp, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                         double tolerance);

// Distinct solutions grouped into sets: each point's local dimension, and the groups of positive
// dimension, whose members are joined by segments of solutions to the group's first member. A set's
// dimension is the largest local dimension of its members (an end point of a segment at a corner of
// the box has local dimension 0).
struct SolutionSets {
  struct Set {
    int dimension = 0;
    std::vector<int> members;  // indices into the points, ascending
  };
  std::vector<int> local_dimension;  // per point (-1: too large to tell)
  std::vector<Set> sets;             // of positive dimension only
};
// `local_dimensions`, when given (one per point), are used instead of computing them here (the
// analysis computes them on its threads).
SolutionSets solution_sets(const Mcp& mcp, const std::vector<Eigen::VectorXd>& points,
                           double tolerance, std::vector<int> local_dimensions = {});

}  // namespace coordkit::solvers
