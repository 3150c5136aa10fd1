#pragma once
// Algorithm 1's solution generation: the game's MCP solved from many seeded random starts in
// parallel, converged points merged into distinct solutions with hit counts, mirror images (the
// same solution with interchangeable agents swapped) linked. Start i draws from a stream derived
// from (seed, i) and results are merged in start order, so the outcome does not depend on the
// number of threads.
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "coordkit/problems/compiled_game.hpp"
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
};
const char* to_string(StartDistribution::Kind k);

struct MultistartSettings {
  int starts = 1000;       // number of random starts N
  std::uint64_t seed = 1;  // start i uses a generator seeded by (seed, i)
  int threads = 0;         // 0: all hardware threads
  StartDistribution distribution;
  // Two converged points are one solution when their decision variables differ by at most
  // duplicate_tolerance * max(1, |x|_inf) in the infinity norm.
  double duplicate_tolerance = 1e-6;
  SemismoothNewtonSettings newton;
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
};

struct MultistartResult {
  std::vector<DistinctSolution> solutions;  // in order of first discovery
  std::vector<int> solution_of_start;       // per start: solution id, or -1 when it failed
  std::map<std::string, int> failures_by_status;
  int converged = 0;
  int threads_used = 1;
  double seconds = 0.0;
  std::vector<std::pair<int, int>> interchangeable_agents;  // agent pairs the mirror test used
};

// The start of index i (x drawn from the distribution and clamped to the bounds, multipliers 0).
Eigen::VectorXd start_point(const problems::CompiledGame& game, const MultistartSettings& s, int i);

// Agent pairs (i, j) whose variables correspond one to one by name and stage and whose swap
// leaves the objectives (f_i <-> f_j for general-sum games) and the constraint values unchanged,
// checked at seeded random points.
std::vector<std::pair<int, int>> interchangeable_agents(const problems::CompiledGame& game);

// Runs every start; `progress(done, total)` is called (serialised) after each one.
MultistartResult run_multistart(const problems::CompiledGame& game, const MultistartSettings& s,
                                const std::function<void(int, int)>& progress = {});

}  // namespace coordkit::solvers
