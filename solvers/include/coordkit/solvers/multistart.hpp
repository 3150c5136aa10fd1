#pragma once
// Algorithm 1's solution generation: the game's MCP solved from many seeded random starts in
// parallel, converged points merged into distinct solutions with hit counts, mirror images (the
// same solution with interchangeable agents swapped) linked. Start i draws from a stream derived
// from (seed, i) and results are merged in start order, so the outcome does not depend on the
// number of threads.
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "coordkit/problems/compiled_game.hpp"
#include "coordkit/solvers/cancelled.hpp"
#include "coordkit/solvers/infeasibility.hpp"
#include "coordkit/solvers/process_group.hpp"
#include "coordkit/solvers/semismooth_newton.hpp"

namespace coordkit::solvers {

struct StartDistribution {
  enum class Kind { Normal, Uniform };
  Kind kind = Kind::Normal;
  double scale = 1.0;  // standard deviation (normal) or half-width (uniform), around 0
  // Per-variable scales: "a.u" (every stage of a.u) or "a.u[3]" (one stage).
  std::map<std::string, double> overrides;
  // Multipliers start at 0 by default; with a positive scale at |N(0, s)| for inequalities and
  // N(0, s) for equalities, which reaches solutions with active constraints more often.
  double multiplier_scale = 0.0;
  // Constrained formulation: the states of a start follow the dynamics from its random controls
  // (true), or are drawn like the controls (false). Random states violate the dynamics by O(1)
  // at every stage; measured on the robot swap at T = 300: 0 of 8 random-state starts converge.
  bool states_follow_dynamics = true;
  // Random perturbations of initial guesses: start i is centres[i mod k] plus the noise above
  // (multipliers too), instead of the noise around 0. Empty: around 0. `around_given` is the
  // setting (start_centre: given) that asks for the analysis' given starts as centres.
  bool around_given = false;
  std::vector<Eigen::VectorXd> centres;  // full MCP points (variables, then multipliers)
};
const char* to_string(StartDistribution::Kind k);

// Sets the state variables of x (constrained formulation) so that the dynamics hold, stage by
// stage from the initial state, given x's controls; nothing for the substituted formulation.
void follow_dynamics(const problems::CompiledGame& g, std::span<double> x);

struct MultistartResult;

struct MultistartSettings {
  int starts = 1000;       // number of random starts N
  std::uint64_t seed = 1;  // start i uses a generator seeded by (seed, i)
  int threads = 0;         // 0: all hardware threads
  StartDistribution distribution;
  // Two converged points are one solution when their decision variables differ by at most
  // duplicate_tolerance * max(1, |x|_inf) in the infinity norm.
  double duplicate_tolerance = 1e-6;
  // Add the mirror image of every solution (swapping interchangeable agents), polished by Newton,
  // instead of waiting for a random start to hit it. Reported with origin "mirror" and 0 hits.
  bool symmetry_completion = true;
  // Keep adding rounds of `starts` starts until a round finds no new solution (at most max_starts).
  bool until_stable = false;
  int max_starts = 20000;
  // A start that fails is solved again from the same point with the penalised FB function, then
  // with the monotone line search. Measured: on the two-robot swap 91 of 197 failed starts
  // converge with the penalised function, 47 with the monotone search; on the T = 10 game 15 of
  // 88 with the monotone search.
  bool restart_on_failure = true;
  // A start that still fails is solved by Ipopt on the team problem, then by Newton on the
  // game's MCP from Ipopt's point (interior_point_rescue.hpp). The paper's files turn it off:
  // the paper's method is Newton from random starts.
  bool interior_point_rescue = true;
  SemismoothNewtonSettings newton;
  // When set and true, the starts not yet begun are skipped (status not run), and so are the
  // deflated searches not yet begun: an interrupted analysis (the Python module's Ctrl-C) stops
  // at the next start; run_analysis then throws Cancelled.
  const std::atomic<bool>* cancel = nullptr;
  bool cancelled() const { return cancel && cancel->load(); }
  // When set, the processes that share the search (process_group.hpp): each solves its share of
  // the starts and of every deflation round, and all merge the same results.
  const ProcessGroup* processes = nullptr;
  // Checkpoints: `on_progress` sees the search's state after every merged chunk of starts and
  // every until_stable round (the CLI writes it down), and a search given `resume_from` (such a
  // state, decode_checkpoint) goes on from there to the outcome it would have had unstopped.
  std::function<void(const MultistartResult&)> on_progress;
  const MultistartResult* resume_from = nullptr;
  std::string validate() const;
};

struct DistinctSolution {
  Eigen::VectorXd z;             // (x, multipliers) as found by the first start that reached it
  int hits = 0;                  // starts that converged to it
  int first_start = 0;           // index of the first such start
  SemismoothNewtonResult solve;  // the solve of that first start
  double team_cost = 0.0;        // the team objective (sum of the agents' costs if general-sum)
  std::vector<double> agent_costs;
  std::vector<int> mirrors;  // ids of solutions obtained by swapping interchangeable agents
  std::string origin = "multistart";  // "multistart", "deflation" or "mirror"
};

struct MultistartResult {
  std::vector<DistinctSolution> solutions;  // in order of first discovery
  std::vector<int> solution_of_start;       // per start: solution id, or -1 when it failed
  std::map<std::string, int> failures_by_status;
  int converged = 0;
  int threads_used = 1;  // per process
  int ranks = 1;         // processes that shared the search
  double seconds = 0.0;
  std::vector<std::pair<int, int>> interchangeable_agents;  // agent pairs the mirror test used
  // Completeness: (starts done, distinct solutions) at every new discovery and at the end, and
  // the Good-Turing estimate of the probability that one more start finds a new solution
  // (solutions seen exactly once / converged starts).
  std::vector<std::pair<int, int>> discovery;
  double good_turing = 1.0;
  int rounds = 0;                  // extra rounds run by until_stable
  int round_begin_solutions = -1;  // solutions when the until_stable round under way began
  bool stable = false;             // an until_stable round found nothing new
  int rescued_by_restart = 0;  // failed starts that converged when solved again with other settings
  int mirror_solutions_added = 0;
  int symmetry_solves = 0;  // Newton polishes spent on mirror images
  // The first start that ended at a point of local infeasibility (-1: none), and what showed it.
  int first_infeasible_start = -1;
  InfeasibilityTest first_infeasible;
};

// A search's state between chunks as bytes (doubles bit for bit) and back: what a checkpoint
// holds. decode_checkpoint throws std::runtime_error for bytes that are not one.
std::string encode_checkpoint(const MultistartResult& r);
MultistartResult decode_checkpoint(const std::string& bytes);

// A Good-Turing estimate above this is reported as a warning: the search is probably incomplete.
inline constexpr double kGoodTuringWarning = 0.01;

// Good-Turing: the probability that one more start finds a new solution, estimated as the
// number of solutions hit exactly once over the number of converged starts.
double good_turing(const std::vector<int>& hits, int converged);

// The start of index i (x drawn from the distribution and clamped to the bounds, multipliers 0).
Eigen::VectorXd start_point(const problems::CompiledGame& game, const MultistartSettings& s, int i);

// The same for many indices: the per-variable scales (the distribution's overrides, looked up by
// name) are resolved once. point(i) == start_point(game, s, i); both must outlive the sampler.
class MersenneTwister64;
class StartSampler {
 public:
  StartSampler(const problems::CompiledGame& game, const MultistartSettings& s);
  Eigen::VectorXd point(int i) const;
  // point(i) for each of `indices`, the engines seeded several at a time (the seeding is most of
  // drawing a small game's start).
  std::vector<Eigen::VectorXd> points(std::span<const int> indices) const;

 private:
  Eigen::VectorXd draw(MersenneTwister64& rng, int i) const;
  const problems::CompiledGame& game_;
  const MultistartSettings& settings_;
  std::vector<double> scales_;
};

// Agent pairs (i, j) whose variables correspond one to one by name and stage (in order when the
// two agents name their variables differently, as a.x and b.y) and whose swap leaves the
// objectives (f_i <-> f_j for general-sum games) unchanged and maps the constraints onto each
// other one to one (same kind, corresponding owners), checked at seeded random points.
std::vector<std::pair<int, int>> interchangeable_agents(const problems::CompiledGame& game);

// Adds `r` (a converged solve) as a new distinct solution unless it duplicates one; returns its id,
// or -1 when a cost is not finite there (no solution; the multistart counts the start as failed
// with status kNonFiniteCost).
inline constexpr const char* kNonFiniteCost = "non-finite cost";
// Failed starts counted by what their end point shows rather than by the solver's status: the
// iterate beyond kDivergedScale (or not finite), or a positive local minimum of the constraints'
// violation (solvers/infeasibility.hpp).
inline constexpr const char* kDiverging = "diverging";
inline constexpr const char* kLocallyInfeasible = "locally infeasible";
inline constexpr double kDivergedScale = 1e10;
int add_solution(const problems::CompiledGame& game, const MultistartSettings& s,
                 MultistartResult& out, SemismoothNewtonResult&& r, const std::string& origin,
                 int start);
// A given start (a full MCP vector: variables, then multipliers) solved by `solver` and merged
// into `out` as a random start's solution is (origin "given start", one hit). Returns the solve
// and the id of the solution it reached: -1 when it did not converge or a cost is not finite
// there (the status then says "solved"). Throws std::invalid_argument for a start of the wrong
// size.
std::pair<SemismoothNewtonResult, int> add_given_start(const problems::CompiledGame& game,
                                                       const MultistartSettings& s,
                                                       RestartingSolver& solver,
                                                       const Eigen::VectorXd& z0,
                                                       MultistartResult& out);
// Solves starts size(solution_of_start) .. end - 1 in parallel and merges them in start order.
void add_starts(const problems::CompiledGame& game, const MultistartSettings& s, int end,
                MultistartResult& out, const std::function<void(int, int)>& progress, int total);
// Adds the polished mirror image of every known solution; returns how many were new.
int complete_symmetry(const problems::CompiledGame& game, const MultistartSettings& s,
                      MultistartResult& out);
// Recomputes every solution's `mirrors`.
void link_mirrors(const problems::CompiledGame& game, const MultistartSettings& s,
                  MultistartResult& out);

struct DeflationSettings {
  int starts = 20;          // deflated searches start from the first `starts` starts of the stream
  double power = 3.0;       // p in |z - r|^-p
  double shift = 1.0;       // sigma
  int max_deflations = 50;  // new roots sought from one start before moving to the next
  bool all_variables = false;  // the norm over all MCP variables (true) or the decision variables
  // When a deflated solve fails while only one root is known, try once more with p = 1 and the
  // monotone line search.
  // (Measured: on the T = 10 game from 20 starts p = 3 finds 14 new solutions in 69 solves,
  // p = 2 13 in 67, p = 1 11 in 42; on the 27-root closed-form system from 10 starts p = 3 finds
  // all 27 in 64 solves, p = 2 22, p = 1 24. Kojima-Shindo needs the milder form from its
  // standard starts.)
  bool fallback = true;
  // Deflated searches run in rounds of this many starts: the starts of a round run in parallel
  // (threads, processes), each deflating the roots known when the round began and its own, and
  // the round's roots are merged in start order before the next round. 1: each start sees every
  // root found before it (one at a time). The outcome depends on it, never on threads or ranks.
  int round = 8;
  std::string validate() const;
};

struct DeflationStats {
  int starts = 0;
  int solves = 0;         // Newton solves: deflated searches and undeflated polishes
  int found = 0;          // new distinct solutions
  int polish_failed = 0;  // deflated roots the undeflated solver could not confirm
  std::vector<std::pair<int, int>> discovery;  // (solves so far, distinct solutions) at each find
};

// Deflated semismooth Newton from the first `d.starts` starts of the stream: after each root is
// found (and polished by the undeflated solver to the same tolerance) it is deflated and the
// search restarts from the same start, until no new root appears or max_deflations is reached.
DeflationStats run_deflation(const problems::CompiledGame& game, const MultistartSettings& s,
                             const DeflationSettings& d, MultistartResult& out);
// The same from given starting points (full MCP vectors), e.g. a problem's standard start.
DeflationStats run_deflation_from(const problems::CompiledGame& game, const MultistartSettings& s,
                                  const DeflationSettings& d,
                                  const std::vector<Eigen::VectorXd>& starts,
                                  MultistartResult& out);

// Runs every start; `progress(done, total)` is called (serialised) after each one.
MultistartResult run_multistart(const problems::CompiledGame& game, const MultistartSettings& s,
                                const std::function<void(int, int)>& progress = {});

}  // namespace coordkit::solvers
