#include "coordkit/interval/checks.hpp"

#include <cmath>
#include <random>

#include "coordkit/solvers/kkt_residuals.hpp"

namespace coordkit::interval {

namespace {

Eigen::VectorXd perturbed(const Eigen::VectorXd& x, double size, std::mt19937_64& rng) {
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::VectorXd d(x.size());
  for (Eigen::Index i = 0; i < d.size(); ++i) d(i) = nd(rng);
  return x + size * std::max(1.0, x.lpNorm<Eigen::Infinity>()) * d /
                 std::max(1e-300, d.lpNorm<Eigen::Infinity>());
}

bool same_point(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double tol) {
  return (a - b).lpNorm<Eigen::Infinity>() <= tol * std::max(1.0, b.lpNorm<Eigen::Infinity>());
}

}  // namespace

CrossChecks run_cross_checks(const problems::CompiledGame& game, const Analysis& a,
                             const CheckSettings& s) {
  CrossChecks out;
  out.settings = s;
  const int n = static_cast<int>(game.num_variables());
  std::mt19937_64 rng(s.seed);
  for (size_t id = 0; id < a.multistart.solutions.size(); ++id) {
    const auto& sol = a.multistart.solutions[id];
    const auto& verdict = a.classified[id].verdict;
    const Eigen::VectorXd x = sol.z.head(n);
    SolutionChecks c;
    // Ipopt from perturbed starts.
    c.ipopt_best_cost = sol.team_cost;
    const double tol = s.cost_tolerance * std::max(1.0, std::abs(sol.team_cost));
    // Started next to the solution: Ipopt's polish settings keep it in the solution's basin
    // (its default barrier start can leave a strict local minimum with active constraints).
    solvers::JointSolveSettings polish;
    polish.polish = true;
    for (int k = 0; k < s.perturbations; ++k) {
      const auto r = solvers::solve_joint_ipopt(game, perturbed(x, s.perturbation, rng), polish);
      ++c.ipopt_runs;
      if (!r.converged) {
        // Iterates that diverge to lower costs: the team objective is unbounded below from here.
        if (r.diverging && r.x.size() > 0 && r.cost < sol.team_cost - tol) {
          ++c.ipopt_lower_cost;
          c.ipopt_best_cost = std::min(c.ipopt_best_cost, r.cost);
        } else {
          ++c.ipopt_failed;
        }
        continue;
      }
      c.ipopt_best_cost = std::min(c.ipopt_best_cost, r.cost);
      if (same_point(r.x, x, s.point_tolerance) && std::abs(r.cost - sol.team_cost) <= tol) {
        ++c.ipopt_recovered;
      } else if (r.cost < sol.team_cost - tol) {
        ++c.ipopt_lower_cost;
      } else {
        ++c.ipopt_elsewhere;
      }
    }
    const int converged = c.ipopt_runs - c.ipopt_failed;
    if (verdict.solution_class == classify::SolutionClass::Coordinated) {
      c.ipopt_verdict = converged > 0 && c.ipopt_recovered == converged ? "pass" : "fail";
    } else if (verdict.solution_class == classify::SolutionClass::Uncoordinated) {
      c.ipopt_verdict = converged > 0 && c.ipopt_lower_cost == converged ? "pass" : "fail";
    } else {
      c.ipopt_verdict = "not applicable";
    }
    // NLopt best responses (a Nash check) where every agent block is positive definite.
    const bool nash_candidate = verdict.solution_class != classify::SolutionClass::Rejected;
    c.nash_verdict = nash_candidate ? "pass" : "not applicable";
    // Local best responses: within a box a few perturbations wide around the solution.
    solvers::BestResponseSettings local;
    local.radius = 10 * s.perturbation * std::max(1.0, x.lpNorm<Eigen::Infinity>());
    for (int i = 0; i < static_cast<int>(game.num_agents()); ++i) {
      double worst = 0.0;
      std::string status = "not run";
      if (nash_candidate) {
        for (int k = 0; k <= s.perturbations; ++k) {
          const Eigen::VectorXd start = k == 0 ? x : perturbed(x, s.perturbation, rng);
          const auto br = solvers::best_response_nlopt(game, i, x, start, local);
          status = br.status;
          if (!br.converged) continue;
          worst = std::max(worst, (br.cost_at_solution - br.best_cost) /
                                      std::max(1.0, std::abs(br.cost_at_solution)));
        }
        if (worst > 1e3 * s.cost_tolerance) c.nash_verdict = "fail";
      }
      c.best_response_improvement.push_back(worst);
      c.best_response_status.push_back(status);
    }
    if (c.ipopt_verdict == "fail" || c.nash_verdict == "fail") out.all_passed = false;
    out.solutions.push_back(std::move(c));
  }

  // Ipopt from the multistart's own starts.
  auto& st = out.starts;
  st.starts = std::min(s.ipopt_starts, a.settings.multistart.starts);
  for (int i = 0; i < st.starts; ++i) {
    const Eigen::VectorXd z0 = solvers::start_point(game, a.settings.multistart, i);
    const auto r = solvers::solve_joint_ipopt(game, z0.head(n));
    if (!r.converged) continue;
    ++st.converged;
    // A local minimum: the team Lagrangian's Hessian positive definite on the critical cone at
    // Ipopt's point and multipliers, by the same classification as the multistart's solutions.
    Eigen::VectorXd z(n + r.multipliers.size());
    z << r.x, r.multipliers;
    if (classify_solution(game, z, a.settings).verdict.solution_class !=
        classify::SolutionClass::Coordinated)
      continue;
    ++st.local_minima;
    // Only an equilibrium (a solution of the game's KKT system, with Ipopt's multipliers) can be
    // among the multistart's solutions: in a general-sum game, or with a private constraint on
    // another agent's variables, a team minimum is in general none.
    const std::vector<double> xv(r.x.data(), r.x.data() + n),
        yv(r.multipliers.data(), r.multipliers.data() + r.multipliers.size());
    if (solvers::kkt_residuals(game, xv, yv).max() >
        1e-6 * std::max(1.0, r.x.lpNorm<Eigen::Infinity>())) {
      ++st.not_equilibria;
      continue;
    }
    int match = -1;
    for (size_t id = 0; id < a.multistart.solutions.size() && match < 0; ++id)
      if (same_point(r.x, a.multistart.solutions[id].z.head(n), s.point_tolerance))
        match = static_cast<int>(id);
    if (match < 0) {
      st.missed.push_back({r.cost, r.x, i});
    } else if (a.classified[static_cast<size_t>(match)].verdict.solution_class ==
               classify::SolutionClass::Coordinated) {
      ++st.matched;
    } else {
      ++st.matched_not_coordinated;
    }
  }
  st.verdict = st.missed.empty() && st.matched_not_coordinated == 0 ? "pass" : "fail";
  if (st.verdict == "fail") out.all_passed = false;
  return out;
}

}  // namespace coordkit::interval
