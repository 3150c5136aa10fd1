#pragma once
// Coordination in general-sum games: coordinating on S means that during the stages of S the
// team (or a coalition C of its agents) chooses the controls jointly, minimising
// sum_{i in C} w_i f_i, while outside S (and outside C) each agent minimises its own cost. SOL_S is
// then the set of equilibria of that partially coordinated game (solvers/partial_game_mcp.hpp) that
// pass its own second-order tests (classify/partial_equilibrium.hpp), found per S by Newton from
// every solution of the game (warm starts) and from seeded random starts. fbar(S) is their mean
// team cost and p* solves the paper's coordination problem over the sets with members.
//
// For a team game the partially coordinated game on S is the game itself and its tests are the
// paper's: SOL_S, fbar and p* are the paper's (tests/test_beyond_the_paper.cpp).
//
// Coalitions: with N agents, coordination on (C, S) — the agents of C coordinate during S. The
// coordination problem ranges over every (C, S) pair with members, with c_(C,S) = c_S |C| (or
// c_S times the sum of C's link costs) and q_(C,S) = q_S / (number of coalitions).
#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

#include "coordkit/classify/partial_equilibrium.hpp"
#include "coordkit/interval/price_of_communication.hpp"
#include "coordkit/problems/compiled_game.hpp"
#include "coordkit/solvers/multistart.hpp"

namespace coordkit::interval {

struct AnalysisSettings;
struct Analysis;

struct CoordinatedEquilibrium {
  Eigen::VectorXd z;  // (x, y, nu) of the partially coordinated game
  int hits = 0;       // starts that reached it (warm and random)
  // The game solution whose warm start reached it first (-1: a random start did).
  int from_solution = -1;
  int first_random_start = -1;  // the first random start that reached it (-1: none)
  // The game solution it coincides with (decision variables within the duplicate tolerance;
  // -1: none): on a team game every equilibrium is one of the game's solutions.
  int solution = -1;
  double team_cost = 0.0;
  std::vector<double> agent_costs;
  double residual = 0.0;  // natural residual of the partially coordinated game's MCP
  int iterations = 0;
  classify::PartialEquilibriumVerdict verdict;
};

struct CoordinatedSet {
  std::vector<int> coalition;                      // agent indices
  std::vector<int> stages;                         // 1-based, sorted
  std::vector<CoordinatedEquilibrium> equilibria;  // every distinct one found
  std::vector<int> members;  // SOL_S: indices into `equilibria` that pass the tests
  int converged = 0, failed = 0, solves = 0;
  bool excluded = true;  // SOL_S empty
  double fbar = 0.0, q = 0.0, c = 0.0, p = 0.0;
};

// coalitions: all is refused beyond this many agents (2^N - N - 1 coalitions).
inline constexpr int kMaxCoalitionAgents = 12;

struct CoordinatedEquilibria {
  int random_starts = 0;                     // per set
  int warm_starts = 0;                       // per set: the game's solutions
  std::vector<std::vector<int>> coalitions;  // agent indices, each sorted
  // Per coalition (in `coalitions` order), every set S of the coordination family in its order:
  // sets[c * family size + k] is coalition c on the family's k-th set.
  std::vector<CoordinatedSet> sets;
  bool solved = false;  // false when every SOL_S is empty
  double objective = 0.0, multiplier = 0.0, kkt_residual = 0.0;
  std::optional<PriceOfCommunication> price;  // over the (C, S) with members, when solved
  double seconds = 0.0;
};

// Per set of the analysis' family (settings.coordination): the partially coordinated game's
// equilibria, SOL_S, fbar(S) and p*. `analysis` supplies the game's solutions (warm starts).
CoordinatedEquilibria coordinated_equilibria(const problems::CompiledGame& game,
                                             const AnalysisSettings& settings,
                                             const Analysis& analysis);

}  // namespace coordkit::interval
