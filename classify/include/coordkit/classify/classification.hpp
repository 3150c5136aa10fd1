#pragma once
// The one classification path for a first-order solution z = (x, y) of a game (a variational
// equilibrium), constrained or not, team or general-sum:
//   1. activity at x, scale-invariant (critical_cone.hpp), split by the equilibrium's multipliers;
//   2. each agent's own second-order test: its Lagrangian's Hessian on the critical cone of its
//      own variables and constraints;
//   3. the team problem (minimise sum_k w_k f_k subject to every constraint): first order with the
//      team's own multipliers (team_kkt.hpp), then its Lagrangian's Hessian on its critical cone;
//   4. for sets of stages S: the same first- and second-order tests in the directions that move
//      only the controls of S (the states follow through the linearised dynamics).
// Classes: rejected when an agent's own test fails; coordinated when the team's first- and
// second-order tests pass; uncoordinated otherwise (a Nash point the team could improve on).
// For team games whose private constraints involve only their owner, the equilibrium's
// multipliers are the team's and steps 3-4 are the paper's tests, unchanged.
//
// Unconstrained games (no constraint and no active bound) take the same tests on principal
// sub-blocks of the Hessian, with one sliding Cholesky factorisation for the contiguous sweep.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "coordkit/classify/cone.hpp"
#include "coordkit/classify/critical_cone.hpp"
#include "coordkit/classify/second_order.hpp"
#include "coordkit/classify/team_kkt.hpp"
#include "coordkit/problems/compiled_game.hpp"

namespace coordkit::classify {

enum class Family { Contiguous, AllSubsets };
const char* to_string(Family f);

struct ClassificationSettings {
  SecondOrderSettings second_order;  // the eigenvalue threshold
  ActiveSetSettings activity;        // scale-invariant activity
  TeamKktSettings team_kkt;          // the team's first-order test
  ConeSettings cone;                 // constrained games: the critical-cone tests
  Family family = Family::Contiguous;
  // Contiguous family: when the joint test (= the whole horizon's) passes, skip the sweep
  // (exact: every interval is then coordinated). Off only to measure the sweep (bench/).
  bool whole_horizon_first = true;
  std::string validate() const;
};

struct ClassifiedSolution {
  JointVerdict verdict;
  // The team's first-order test (its residual, multipliers, an improving direction).
  TeamKkt team;
  // For an uncoordinated solution: a unit direction over all variables in which the team's cost
  // decreases (first order: -r of the team fit; second order: a least-curvature eigenvector of
  // the team Lagrangian's Hessian on the critical cone, dense route), and which order it is.
  Eigen::VectorXd improving_direction;
  std::string improving_order;  // "first", "second", or "" when none is known
  // Constrained games: the tests are on the critical cone of the active constraints.
  bool on_subspace = false;
  ActiveSet active;                    // at the equilibrium's multipliers
  ActiveSet team_active;               // at the team's multipliers
  ConeRoute route = ConeRoute::Dense;  // of the cone tests
  bool exact = true;                   // every cone test decided (none inconclusive)
  std::string inconclusive_reason;     // of the first undecided test
  int cone_tests = 0;                  // critical-cone decisions made for this solution
  int staged_tests = 0;                // of them, interval tests by the stage recursion
  std::vector<int>
      contiguous_end;         // Family::Contiguous: per start s, the last e with [s, e] coordinated
  std::vector<bool> subsets;  // Family::AllSubsets: per mask
  std::vector<std::vector<int>> maximal_sets;   // non-dominated coordinated stage sets
  std::vector<double> maximal_min_eigenvalues;  // evidence for each maximal set
  bool agents_pass() const;
};

// The stages of each decision variable (controls at stages 1..T); index 0 is unused.
StageVariables stage_variables(const problems::CompiledGame& game);

ClassifiedSolution classify_solution(const problems::CompiledGame& game, const Eigen::VectorXd& z,
                                     const ClassificationSettings& settings);

}  // namespace coordkit::classify
