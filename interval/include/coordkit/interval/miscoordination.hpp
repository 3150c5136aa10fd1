#pragma once
// The cost of miscoordination: agents that do not coordinate each pick an equilibrium on their
// own, and the joint outcome is a mix — agent a executes solution i while b executes j. A mixed
// profile takes each agent's controls from its own choice; the states follow from the dynamics
// (constrained formulation: CompiledGame::follow_dynamics, whose clamping into a state's bounds
// shows as a residual of that stage's dynamics, counted as a violation), and every constraint's
// violation is counted.
//
// Each agent picks among the non-rejected solutions independently, with probability
// proportional to their hits (the analysis' weights); the expected team cost of the profile is
// the number beside fbar that says why coordinating matters. Exact over every profile when
// there are at most `max_profiles`, else estimated from that many seeded samples.
#include <cstdint>
#include <string>
#include <vector>

#include "coordkit/problems/compiled_game.hpp"

namespace coordkit::interval {

struct Analysis;

struct MixedProfile {
  int agent = 0;     // the agent that executes `executes` ...
  int executes = 0;  // a solution id
  int others = 0;    // ... while every other agent executes this one
  double team_cost = 0.0;
  double max_violation = 0.0;  // over every constraint (g >= 0: max(0, -g); h = 0: |h|)
  std::string worst;           // the most violated constraint's label ("" when none)
};

struct Miscoordination {
  std::vector<int> solutions;           // the non-rejected solutions' ids
  std::vector<double> weights;          // their probabilities (hits, normalised)
  double agreed_cost = 0.0;             // sum w_i cost_i: every agent picks the same solution
  double expected_cost = 0.0;           // independent picks
  double feasible_expected_cost = 0.0;  // over the profiles without violation (NaN: none)
  double violation_probability = 0.0;   // of a profile violating a constraint by > tolerance
  long long profiles = 0;               // evaluated
  bool sampled = false;                 // estimated from samples, not every profile
  double tolerance = 1e-6;
  std::vector<MixedProfile> pairs;  // one agent out of step: every agent, every i != j
};

// Needs the analysis' classified solutions; nothing (no solutions) when fewer than 2 agents or
// no solution passes the agents' tests.
Miscoordination miscoordination(const problems::CompiledGame& game, const Analysis& analysis,
                                long long max_profiles, std::uint64_t seed);

}  // namespace coordkit::interval
