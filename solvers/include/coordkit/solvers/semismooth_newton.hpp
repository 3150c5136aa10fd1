#pragma once
// Semismooth Newton method for box-constrained MCPs on the Fischer-Burmeister reformulation
// (Munson, Facchinei, Ferris, Fischer, Kanzow 2001): Phi(z) = 0 with
//   Phi_i = phi(z_i - l_i, F_i)                      l finite, u infinite
//   Phi_i = -phi(u_i - z_i, -F_i)                    l infinite, u finite
//   Phi_i = phi(z_i - l_i, phi(u_i - z_i, -F_i))     both finite
//   Phi_i = -F_i                                     free
// phi(a, b) = sqrt(a^2 + b^2) - a - b, or the penalised form of Chen, Chen and Kanzow.
// Armijo line search on 1/2 ||Phi||^2 (optionally nonmonotone), a gradient step when the Newton
// direction is not a sufficient descent direction, proximal regularisation when the Newton matrix
// is singular. Convergence is judged by the natural residual.
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coordkit/solvers/linear_solver.hpp"
#include "coordkit/solvers/mcp.hpp"

namespace coordkit::solvers {

enum class SolveStatus {
  NotRun,
  Solved,             // natural residual <= tolerance
  IterationLimit,     // max_iterations reached
  TimeLimit,          // max_seconds reached
  LineSearchStalled,  // no step length satisfied the Armijo condition
  NumericalFailure,   // non-finite F or J, or no usable direction
  Stagnated,          // monotone steps that no longer reduce the merit (see the settings)
};
const char* to_string(SolveStatus s);

enum class LinearSolverChoice { Automatic, DenseLu, Klu };
enum class SmoothingPhase { Auto, On, Off };
const char* to_string(SmoothingPhase s);
const char* to_string(LinearSolverChoice c);

struct SemismoothNewtonSettings {
  double tolerance = 1e-10;    // on the natural residual ||z - mid(l, u, z - F)||_inf
  int max_iterations = 200;    // Newton or gradient iterations
  double max_seconds = 60.0;   // wall-clock limit per solve (RestartingSolver: per start)
  double armijo_sigma = 1e-4;  // sufficient decrease parameter
  double backtrack = 0.5;      // step length factor per line-search trial
  double min_step = 1e-12;     // the line search stalls below this step length
  // Newton direction d must satisfy grad' d <= -rho ||d||^p, or grad' d <= -|Phi|^2 / 2 (at least
  // half the decrease an exact Newton step predicts) with |d| <= max(1, |z|): near a singular
  // solution the merit and its gradient are so small that the first test rejects every step,
  // e.g. F = (1 - z)^4; the bound on |d| keeps rejecting the long steps near a singular point
  // that is no solution.
  double descent_rho = 1e-10;
  double descent_p = 2.1;
  double regularization =
      1e-10;                     // first proximal shift (relative to max |H_ii|) when H is singular
  int regularization_tries = 8;  // shifts grow tenfold per try
  // Nonmonotone Armijo (Grippo, Lampariello, Lucidi): a step must decrease the merit relative to
  // the largest of the last M merits; 1 is the monotone rule. Measured on the paper's T = 10 game
  // from 200 normal(0, 0.8) starts: M = 1 solves 96, M = 10 solves 158, M = 30 solves 190+.
  // A watchdog returns to the best point and switches to the monotone rule after M iterations
  // without a new best merit.
  int nonmonotone_memory = 30;
  // Fail fast. Stop as Stagnated at a stationary point of the merit that is not a solution:
  // |H' Phi|_inf <= stagnation_gradient |Phi|_inf max(1, max |H_ij|) (0 disables).
  double stagnation_gradient = 1e-12;
  // And in monotone mode (memory 1, or after the watchdog), stop as Stagnated after this
  // many consecutive steps that each reduce the merit by less than `stagnation_decrease` (relative)
  // with a step length below `stagnation_step` and no longer than the step before -- iterates
  // caught near a point where the Newton matrix is singular and Phi != 0 (a step length that grows
  // again means they are leaving it). 0 disables the test. Measured on 200 starts of every problem
  // in data/ and ../shared/problems: it cuts 62 % of the iterations of failed solves; the solves it
  // stops that would have converged (14 of 7 000, all on HS071's degenerate KKT system) are
  // retried by the restart policy.
  int stagnation_iterations = 5;
  double stagnation_decrease = 0.01;
  double stagnation_step = 1e-2;
  // Smoothing phase (a homotopy, README "How it solves"): the first steps are the smoothing Newton
  // method of Qi, Sun and Zhou (2000) on phi_mu, phi with sqrt(a^2 + b^2 + 2 mu^2), from
  // mu_0 = smoothing_start |Phi(z0)|_inf down to 1e-10 mu_0 or a solution, then plain FB.
  // Every pair's active set changes at once along the smoothed path, where plain FB on a long
  // horizon moves a contact one stage per step: on the constrained swap from a path guess,
  // 20 / 24 / 43 iterations at T = 100 / 300 / 1000 against 15 / 79 / 267 + 136. On the small
  // standard MCPs it takes more iterations than plain FB and reaches another point of
  // Mathiesen's continuum, so Auto runs it for problems with at least smoothing_min_pairs
  // bounded components, and only for given starts (random_start_settings turns it off).
  SmoothingPhase smoothing = SmoothingPhase::Auto;
  int smoothing_min_pairs = 200;
  double smoothing_start = 0.5;
  double smoothing_reduction = 0.2;  // mu's target: this * mu_0 * min(1, merit / merit_0)
  bool penalized = false;            // penalised Fischer-Burmeister (Chen, Chen, Kanzow)
  double penalty_lambda = 0.95;      // its weight of the FB part, in (0, 1)
  // RestartingSolver's last resort after its restarts failed: at most this many stages of
  // proximal perturbation (proximal_perturbation.hpp); 0 disables it. The searches use it for
  // given starts only (random_start_settings).
  int proximal_stages = 30;
  // RestartingSolver, after its restarts failed (before proximal perturbation): a failure whose
  // first attempt stopped with a natural residual at most this (a near miss) is solved again
  // from that point with the smoothing phase on (0 disables it; only when a component is
  // bounded). FB Newton on a long horizon moves a contact one stage per step and stalls where
  // a contact must change stages; the smoothed path moves them all at once. Measured on 100
  // random starts of the robot swap at T = 100: the 9 starts that all restarts failed stop at
  // residuals 1.0e-3 to 1.7e-3, and this solves all 9 (to the known two solutions, in 9 to 125
  // iterations) instead of handing them to Ipopt (0.3 s each); on the doorway and highway
  // problems the failures far from a solution (residuals 0.05 to 39) are not rescued by it, and
  // the two highway near misses (3e-4) are, in 7 iterations.
  double near_miss_residual = 1e-2;
  LinearSolverChoice linear_solver = LinearSolverChoice::Automatic;
  int dense_threshold = 300;  // Automatic: dense LU up to this dimension, KLU above

  // Empty when valid; otherwise names the field, its value and the bound it breaks.
  std::string validate() const;
};

// The settings for random starts of a search: no proximal perturbation and no smoothing phase (a
// failed random start is one of many and cheap to drop; a given start is the user's guess and
// gets every fallback). Random starts keep plain FB so that searches find what they found.
SemismoothNewtonSettings random_start_settings(SemismoothNewtonSettings s);

// Components with a finite bound (complementarity pairs): what SmoothingPhase::Auto counts.
int bounded_components(const Mcp& p);

// Fail fast after `steps` monotone steps without progress (the default 5), or not at all: 0 turns
// off both stagnation tests. What the problem file's `stagnation_iterations` sets.
void set_fail_fast(SemismoothNewtonSettings& s, int steps);

struct SemismoothNewtonResult {
  SolveStatus status = SolveStatus::NotRun;
  Eigen::VectorXd z;
  double natural_residual = 0.0;  // infinity norm
  std::vector<std::string> condition_names;
  std::vector<double> residual_per_condition;  // max natural residual in each condition group
  double merit = 0.0;                          // 1/2 ||Phi||^2
  int iterations = 0, newton_steps = 0, gradient_steps = 0, regularized_steps = 0;
  int smoothing_steps = 0;  // iterations of the smoothing phase (counted in newton_steps too)
  // Iterations of every attempt and stage that led to this result (RestartingSolver: the
  // failed attempts too; a single solve: `iterations`). Evaluations and seconds count them all.
  int total_iterations = 0;
  int watchdog_restarts =
      0;  // returns to the best point after M nonmonotone steps without progress
  int function_evaluations = 0, jacobian_evaluations = 0;
  LinearSolverKind linear_solver = LinearSolverKind::DenseLu;
  double seconds = 0.0;
  std::string message;     // why it stopped, in words
  bool restarted = false;  // set by the multistart when this is a second solve with other settings
  int attempts = 1;        // solves run for this result (restarts and fallbacks count one each)
};

// Deflation (Farrell, Birkisson, Funke 2015; Farrell, Croci, Surowiec 2020): Newton runs on
// M(z) Phi(z) with M(z) = prod_i (|z - r_i|^-p + shift), which repels the iterates from the known
// roots r_i. The deflated step is the undeflated one scaled by 1 / (1 - grad(log M)' d).
struct Deflation {
  std::vector<Eigen::VectorXd> roots;
  double power = 2.0;
  double shift = 1.0;
  int dimensions = -1;  // the norm uses the first `dimensions` components (-1: all)
};

// Throws std::invalid_argument for settings that do not validate or a start whose size is not
// the problem's (the call failed); every numerical outcome is in the result's status.
SemismoothNewtonResult solve_semismooth_newton(const Mcp& problem, const Eigen::VectorXd& z0,
                                               const SemismoothNewtonSettings& settings,
                                               const Deflation* deflation);

// A solver set up once for one problem — the Newton matrix's pattern and maps, the linear
// solver and its symbolic analysis — and run from many starts (one object per thread). Every
// solve() is as from a new solver (the numerical factorisation is not carried over), so results
// do not depend on reuse. Throws std::invalid_argument for settings that do not validate.
class SemismoothNewtonImpl;
class SemismoothNewtonSolver {
 public:
  SemismoothNewtonSolver(const Mcp& problem, const SemismoothNewtonSettings& settings);
  ~SemismoothNewtonSolver();
  SemismoothNewtonSolver(SemismoothNewtonSolver&&) noexcept;
  SemismoothNewtonResult solve(const Eigen::VectorXd& z0, const Deflation* deflation = nullptr);
  // Solves after this point in time stop as TimeLimit (besides max_seconds per solve): the
  // restart policy's one budget for all attempts of a start.
  void set_deadline(std::chrono::steady_clock::time_point t) { deadline_ = t; }

 private:
  std::unique_ptr<SemismoothNewtonImpl> impl_;
  std::chrono::steady_clock::time_point deadline_ = std::chrono::steady_clock::time_point::max();
};

// The solve, and after a failure the same start again with the penalised FB function, then with
// the monotone line search, then from a near miss the smoothing phase (see near_miss_residual),
// then (when settings.proximal_stages > 0) proximal perturbation (the first that succeeds is
// returned, marked `restarted`, with iterations, evaluations and seconds summed over the
// attempts; when all fail, the first failure). The penalised restart is skipped
// when no component is bounded: it would repeat the first solve exactly. Measured on the robot swap
// and the paper's T = 10 game (issue notes).
class ProximalPerturbationSolver;
class RestartingSolver {
 public:
  RestartingSolver(const Mcp& problem, const SemismoothNewtonSettings& settings);
  ~RestartingSolver();
  RestartingSolver(RestartingSolver&&) noexcept;
  SemismoothNewtonResult solve(const Eigen::VectorXd& z0);

 private:
  const Mcp& problem_;
  SemismoothNewtonSettings settings_;
  SemismoothNewtonSolver first_;
  std::optional<SemismoothNewtonSolver> penalized_, monotone_, smoothing_;
  std::unique_ptr<ProximalPerturbationSolver> proximal_;
  bool bounded_ = true;  // some component has a finite bound (else the penalised restart is moot)
};
SemismoothNewtonResult solve_with_restarts(const Mcp& mcp, const Eigen::VectorXd& z0,
                                           const SemismoothNewtonSettings& s);
SemismoothNewtonResult solve_semismooth_newton(const Mcp& problem, const Eigen::VectorXd& z0,
                                               const SemismoothNewtonSettings& settings = {});

}  // namespace coordkit::solvers
