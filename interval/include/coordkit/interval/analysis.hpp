#pragma once
// Algorithm 1 end to end: first-order solutions from the multistart, their second-order
// classification, membership of every interval S of the family (SOL_S), the mean costs fbar(S)
// and the optimal coordination distribution p*.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "coordkit/classify/classification.hpp"
#include "coordkit/interval/coordinated_equilibria.hpp"
#include "coordkit/interval/coordination.hpp"
#include "coordkit/interval/interval.hpp"
#include "coordkit/interval/miscoordination.hpp"
#include "coordkit/interval/price_of_communication.hpp"
#include "coordkit/problems/compiled_game.hpp"
#include "coordkit/solvers/multistart.hpp"
#include "coordkit/solvers/solution_set.hpp"

namespace coordkit::interval {

using classify::Family;
using classify::to_string;

enum class CoordinationCost { Length, Constant, SquaredLength };  // c_S = scale * (|S|, 1, |S|^2)
const char* to_string(CoordinationCost c);

// A link's cost per stage between two agents (the file's `links:`).
struct LinkCost {
  std::string a, b;
  double cost = 1.0;
};

struct CoordinationSettings {
  Family family = Family::Contiguous;
  CoordinationCost cost = CoordinationCost::Length;  // the paper: c_S = |S|
  double cost_scale = 1.0;
  bool weight_by_hits = false;  // fbar(S): mean over distinct solutions (false) or over starts
  std::optional<std::vector<double>> q;  // nominal distribution over the family; default uniform
  // Coalitions (coordinated_equilibria.hpp): c_(C,S) = c_S * sum of the links' costs of C's pairs
  // (a pair not listed costs 1); without links c_(C,S) = c_S * |C|.
  std::vector<LinkCost> links;
  // q as an expression of the set (nominal.hpp), normalised; empty: `q`, else uniform.
  std::string nominal_q;
  // The price of communication (price_of_communication.hpp): coordinating stops paying where
  // it saves less than this share of what it could.
  double pays_threshold = 0.01;
  std::string validate(int horizon) const;
};

// The coordination family's sets of stages in the report's order: contiguous intervals by start,
// then end; all subsets by mask (bit t - 1 is stage t).
std::vector<std::vector<int>> family_sets(Family family, int horizon);
// c_S of a set of `size` stages.
double coordination_cost(const CoordinationSettings& s, size_t size);

// General-sum coordination (coordinated_equilibria.hpp): SOL_S from the partially coordinated
// games' equilibria.
// Which coalitions coordinate: the whole team (the paper's problem, c_S), every pair and the
// team, or every coalition of at least two agents (c_(C,S), see CoordinationSettings::links).
enum class Coalitions { Team, Pairs, All };
const char* to_string(Coalitions c);

struct EquilibriaSettings {
  bool enabled = false;  // also on when coalitions is not Team
  int starts = 20;       // random starts per set, beside the game's solutions as warm starts
  Coalitions coalitions = Coalitions::Team;
  // When set, called (serialised) with (sets done, sets in all) after each (C, S) is searched.
  std::function<void(int, int)> progress;
  bool active() const { return enabled || coalitions != Coalitions::Team; }
  std::string validate() const;
};

enum class Search { Multistart, Deflation, Both };
const char* to_string(Search s);

struct AnalysisSettings {
  Search search = Search::Multistart;
  solvers::MultistartSettings multistart;
  solvers::DeflationSettings deflation;
  // The classification's settings (classify/classification.hpp); its family is
  // coordination.family.
  classify::SecondOrderSettings second_order;
  classify::ActiveSetSettings activity;
  classify::TeamKktSettings team_kkt;
  classify::ConeSettings cone;  // constrained games: the critical-cone tests
  bool whole_horizon_first = true;
  // Initial guesses (full MCP vectors: variables, then multipliers), solved after the random
  // starts; a solution they reach is added with origin "given start" (warm starts).
  std::vector<Eigen::VectorXd> given_starts;
  classify::ClassificationSettings classification() const;
  CoordinationSettings coordination;
  EquilibriaSettings equilibria;
  // The cost of miscoordination (miscoordination.hpp): mixed profiles evaluated exactly up to
  // this many, sampled beyond; 0: not computed.
  long long miscoordination_profiles = 20000;
  std::string validate(int horizon) const;
};

using classify::ClassifiedSolution;

struct IntervalResult {
  std::vector<int> stages;   // sorted, 1-based
  int start = 0, end = 0;    // for contiguous intervals; 0 otherwise
  std::vector<int> members;  // solution ids in SOL_S
  bool excluded = false;     // SOL_S empty: not in the coordination problem, p = 0
  double fbar = 0.0, q = 0.0, c = 0.0, p = 0.0;
};

// What a given start reached.
struct GivenStartResult {
  std::string status;  // the solve's status, or solvers::kNonFiniteCost
  std::string message;
  int iterations = 0;                // over every attempt (restarts and fallbacks)
  int final_attempt_iterations = 0;  // of the attempt that returned
  int smoothing_steps = 0;
  int attempts = 1;
  double seconds = 0.0;
  int solution = -1;  // the solution id when it converged
};

struct Analysis {
  AnalysisSettings settings;
  std::vector<GivenStartResult> given;   // per settings.given_starts
  solvers::MultistartResult multistart;  // every distinct solution, whatever found it
  solvers::DeflationStats deflation;
  // Per distinct solution its local dimension (-1: too large to tell), and the non-isolated sets
  // (solvers/solution_set.hpp): a continuum of equilibria found as many "distinct" points.
  solvers::SolutionSets solution_sets;
  std::vector<ClassifiedSolution> classified;  // per distinct solution
  bool classified_second_order = true;  // false when some cone test was inconclusive (see note)
  std::string classification_note;
  std::vector<IntervalResult> intervals;
  double coordination_objective = 0.0;
  double coordination_kkt_residual = 0.0;
  double coordination_multiplier = 0.0;
  bool coordination_solved = false;  // false when every SOL_S is empty
  // Agents picking solutions on their own (two or more agents, settings.miscoordination_profiles).
  std::optional<Miscoordination> miscoordination;
  // p* as the cost of communication is scaled (when coordination_solved).
  std::optional<PriceOfCommunication> price;
  // settings.equilibria.enabled: SOL_S from the partially coordinated games.
  std::optional<CoordinatedEquilibria> equilibria;
};

using classify::stage_variables;

// classify::classify_solution with the analysis' classification settings.
ClassifiedSolution classify_solution(const problems::CompiledGame& game, const Eigen::VectorXd& z,
                                     const AnalysisSettings& settings);

// Each solution's weight by hits: a mirror image carries its twin's hits, and a solution that
// only deflation found (0 hits) counts as hit once (weight_by_hits, miscoordination).
std::vector<double> hit_weights(const solvers::MultistartResult& m);

// The solution that `distance` in nominal_q refers to: the least team cost among those not
// rejected; -1 when there is none.
int reference_solution(const Analysis& a);

// nominal_q's values (nominal.hpp) for every (coalition, set), normalised, with the analysis'
// reference solution.
std::vector<double> nominal_distribution(const problems::CompiledGame& game,
                                         const std::string& text, const Analysis& a,
                                         const std::vector<std::vector<int>>& coalitions,
                                         const std::vector<std::vector<int>>& sets);

Analysis run_analysis(const problems::CompiledGame& game, const AnalysisSettings& settings,
                      const std::function<void(int, int)>& progress = {});

}  // namespace coordkit::interval
