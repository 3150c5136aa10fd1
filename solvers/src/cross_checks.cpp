#include "coordkit/solvers/cross_checks.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

#include "ipopt_c_api.hpp"

namespace coordkit::solvers {

namespace {

constexpr double kBig = 1e19;  // Ipopt's infinity

// Ipopt's outcome in words. IpoptSolve returns an application status; the algorithm ran (and
// the solution arrays hold its last point) for every status from Maximum_CpuTime_Exceeded up and
// for Invalid_Number_Detected, and stopped before it otherwise.
bool ipopt_ran(ApplicationReturnStatus s) {
  return s >= Maximum_CpuTime_Exceeded || s == Invalid_Number_Detected;
}
std::string ipopt_status(ApplicationReturnStatus s) {
  switch (s) {
    case Solve_Succeeded:
      return "solve succeeded";
    case Maximum_Iterations_Exceeded:
      return "iteration limit";
    case Search_Direction_Becomes_Too_Small:
      return "tiny step";
    case Solved_To_Acceptable_Level:
      return "acceptable point";
    case Infeasible_Problem_Detected:
      return "locally infeasible";
    case Diverging_Iterates:
      return "diverging iterates";
    case Restoration_Failed:
      return "restoration failure";
    case Error_In_Step_Computation:
      return "error in step computation";
    case Invalid_Number_Detected:
      return "invalid number";
    default:
      return "failed";
  }
}

// The joint problem behind Ipopt's C callbacks (their user data). Every callback catches
// everything: an exception must not unwind through Ipopt.
class JointProblem {
 public:
  explicit JointProblem(const problems::CompiledGame& g) : g_(g), ws_(g.make_workspace()) {
    f_.resize(g.num_objectives());
    c_.resize(g.num_constraints());
    grad_.resize(g.gradient_pattern().nnz());
    jac_.resize(g.jacobian_pattern().nnz());
    hess_.resize(g.hessian_pattern().nnz());
    x_.resize(g.num_variables());
    w_.resize(g.num_objectives());
    y_.resize(g.num_constraints());
  }

  static Bool eval_f(Index, Number* x, Bool, Number* obj, UserDataPtr self) {
    return guarded(self, [&](JointProblem& p) {
      p.values(x);
      *obj = p.g_.team_cost(p.f_);
    });
  }
  static Bool eval_grad_f(Index n, Number* x, Bool, Number* grad, UserDataPtr self) {
    return guarded(self, [&](JointProblem& p) {
      p.first(x);
      std::fill(grad, grad + n, 0.0);
      const auto& pattern = p.g_.gradient_pattern();
      const auto& w = p.g_.team_weights();
      for (int k = 0; k < pattern.rows; ++k)
        for (int e = pattern.row_start[static_cast<size_t>(k)];
             e < pattern.row_start[static_cast<size_t>(k) + 1]; ++e)
          grad[pattern.col[static_cast<size_t>(e)]] +=
              w[static_cast<size_t>(k)] * p.grad_[static_cast<size_t>(e)];
    });
  }
  static Bool eval_g(Index, Number* x, Bool, Index m, Number* gv, UserDataPtr self) {
    return guarded(self, [&](JointProblem& p) {
      p.values(x);
      std::copy(p.c_.begin(), p.c_.begin() + m, gv);
    });
  }
  static Bool eval_jac_g(Index, Number* x, Bool, Index, Index, Index* rows, Index* cols, Number* v,
                         UserDataPtr self) {
    return guarded(self, [&](JointProblem& p) {
      if (!v) return triplets(p.g_.jacobian_pattern(), rows, cols);
      p.first(x);
      std::copy(p.jac_.begin(), p.jac_.end(), v);
    });
  }
  static Bool eval_h(Index, Number* x, Bool, Number sigma, Index m, Number* lambda, Bool, Index,
                     Index* rows, Index* cols, Number* v, UserDataPtr self) {
    return guarded(self, [&](JointProblem& p) {
      if (!v) return triplets(p.g_.hessian_pattern(), rows, cols);
      // Ipopt's Lagrangian is sigma f + lambda'c; ours is w f - y'c, so y = -lambda.
      std::copy(x, x + p.x_.size(), p.x_.begin());
      for (size_t k = 0; k < p.w_.size(); ++k) p.w_[k] = sigma * p.g_.team_weights()[k];
      for (Index j = 0; j < m; ++j) p.y_[static_cast<size_t>(j)] = -lambda[j];
      p.g_.weighted_hessian(p.x_, p.w_, p.y_, p.hess_, p.ws_);
      std::copy(p.hess_.begin(), p.hess_.end(), v);
    });
  }
  // Called once per iteration: the last count is the number of iterations.
  static Bool count_iteration(Index, Index iteration, Number, Number, Number, Number, Number,
                              Number, Number, Number, Index, UserDataPtr self) {
    static_cast<JointProblem*>(self)->iterations_ = iteration;
    return TRUE;
  }
  int iterations() const { return iterations_; }

 private:
  // Row and column of every entry of a compressed-row pattern, in its order.
  static void triplets(const problems::SparsePattern& p, Index* rows, Index* cols) {
    for (int r = 0; r < p.rows; ++r)
      for (int e = p.row_start[static_cast<size_t>(r)]; e < p.row_start[static_cast<size_t>(r) + 1];
           ++e) {
        rows[e] = r;
        cols[e] = p.col[static_cast<size_t>(e)];
      }
  }
  template <class F>
  static Bool guarded(UserDataPtr self, F&& f) {
    try {
      f(*static_cast<JointProblem*>(self));
      return TRUE;
    } catch (...) {
      return FALSE;
    }
  }
  void values(const Number* x) {
    std::copy(x, x + x_.size(), x_.begin());
    g_.evaluate(x_, f_, c_, ws_);
  }
  void first(const Number* x) {
    std::copy(x, x + x_.size(), x_.begin());
    g_.first_derivatives(x_, grad_, jac_, ws_);
  }

  const problems::CompiledGame& g_;
  problems::CompiledGame::Workspace ws_;
  std::vector<double> f_, c_, grad_, jac_, hess_, x_, w_, y_;
  int iterations_ = 0;
};

// An IpoptProblem, freed on every path out.
struct IpoptProblemOwner {
  const detail::IpoptCApi& api;
  IpoptProblem problem;
  ~IpoptProblemOwner() {
    if (problem) api.free_problem(problem);
  }
  // The C interface takes its keywords as char*: copies, so that nothing const is written.
  void option(std::string key, std::string value) const {
    api.add_str_option(problem, key.data(), value.data());
  }
  void option(std::string key, int value) const { api.add_int_option(problem, key.data(), value); }
  void option(std::string key, double value) const {
    api.add_num_option(problem, key.data(), value);
  }
};

// ---- NLopt best response ------------------------------------------------------------------

struct BrData {
  const problems::CompiledGame* g;
  int agent;
  std::vector<int> vars;  // agent's variable indices
  std::vector<int> cons;  // constraints in its Lagrangian
  std::vector<double> x, f, c, grad, jac;
  problems::CompiledGame::Workspace ws;
  bool failed = false;
  nlopt_opt opt = nullptr;
  int evaluations = 0;

  void at(const double* xi) {
    for (size_t k = 0; k < vars.size(); ++k) x[static_cast<size_t>(vars[k])] = xi[k];
  }
};

double br_objective(unsigned n, const double* xi, double* grad, void* data) {
  auto* d = static_cast<BrData*>(data);
  try {
    ++d->evaluations;
    d->at(xi);
    d->g->evaluate(d->x, d->f, d->c, d->ws);
    const int k = d->g->objective_of(d->agent);
    if (grad) {
      d->g->first_derivatives(d->x, d->grad, d->jac, d->ws);
      std::fill(grad, grad + n, 0.0);
      const auto& p = d->g->gradient_pattern();
      for (int e = p.row_start[static_cast<size_t>(k)]; e < p.row_start[static_cast<size_t>(k) + 1];
           ++e) {
        const auto it =
            std::lower_bound(d->vars.begin(), d->vars.end(), p.col[static_cast<size_t>(e)]);
        if (it != d->vars.end() && *it == p.col[static_cast<size_t>(e)])
          grad[it - d->vars.begin()] = d->grad[static_cast<size_t>(e)];
      }
    }
    return d->f[static_cast<size_t>(k)];
  } catch (...) {
    d->failed = true;
    nlopt_force_stop(d->opt);
    return std::numeric_limits<double>::quiet_NaN();
  }
}

// NLopt wants fc(x) <= 0 (and = 0 for equalities): fc = -c for our c >= 0.
void br_constraints(unsigned m, double* result, unsigned n, const double* xi, double* grad,
                    void* data, bool equality) {
  auto* d = static_cast<BrData*>(data);
  try {
    d->at(xi);
    d->g->evaluate(d->x, d->f, d->c, d->ws);
    if (grad) d->g->first_derivatives(d->x, d->grad, d->jac, d->ws);
    unsigned row = 0;
    for (int j : d->cons) {
      const bool eq =
          d->g->constraints()[static_cast<size_t>(j)].kind == problems::ConstraintKind::Equality;
      if (eq != equality) continue;
      result[row] = -d->c[static_cast<size_t>(j)];
      if (grad) {
        std::fill(grad + row * n, grad + (row + 1) * n, 0.0);
        const auto& p = d->g->jacobian_pattern();
        for (int e = p.row_start[static_cast<size_t>(j)];
             e < p.row_start[static_cast<size_t>(j) + 1]; ++e) {
          const auto it =
              std::lower_bound(d->vars.begin(), d->vars.end(), p.col[static_cast<size_t>(e)]);
          if (it != d->vars.end() && *it == p.col[static_cast<size_t>(e)])
            grad[row * n + static_cast<unsigned>(it - d->vars.begin())] =
                -d->jac[static_cast<size_t>(e)];
        }
      }
      ++row;
    }
    (void)m;
  } catch (...) {
    d->failed = true;
    nlopt_force_stop(d->opt);
  }
}
void br_inequalities(unsigned m, double* r, unsigned n, const double* x, double* g, void* d) {
  br_constraints(m, r, n, x, g, d, false);
}
void br_equalities(unsigned m, double* r, unsigned n, const double* x, double* g, void* d) {
  br_constraints(m, r, n, x, g, d, true);
}

std::string nlopt_status(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS:
      return "success";
    case NLOPT_STOPVAL_REACHED:
      return "stopval reached";
    case NLOPT_FTOL_REACHED:
      return "ftol reached";
    case NLOPT_XTOL_REACHED:
      return "xtol reached";
    case NLOPT_MAXEVAL_REACHED:
      return "evaluation limit";
    case NLOPT_MAXTIME_REACHED:
      return "time limit";
    case NLOPT_ROUNDOFF_LIMITED:
      return "roundoff limited";
    case NLOPT_FORCED_STOP:
      return "forced stop";
    case NLOPT_INVALID_ARGS:
      return "invalid arguments";
    case NLOPT_OUT_OF_MEMORY:
      return "out of memory";
    default:
      return "failure";
  }
}

}  // namespace

JointSolve solve_joint_ipopt(const problems::CompiledGame& game, const Eigen::VectorXd& x0,
                             const JointSolveSettings& s) {
  JointSolve out;
  out.status = "not run";
  // Debian's Ipopt 3.11 solves with MUMPS, whose Fortran code keeps state between calls: one
  // solve at a time (threads of a multistart take turns).
  static std::mutex one_at_a_time;
  const std::lock_guard<std::mutex> lock(one_at_a_time);
  const detail::IpoptCApi& api = detail::ipopt_c_api();
  if (!api.error.empty()) {
    out.status = api.error;
    return out;
  }
  const auto n = static_cast<Index>(game.num_variables());
  const auto m = static_cast<Index>(game.num_constraints());
  std::vector<Number> xl(static_cast<size_t>(n)), xu(static_cast<size_t>(n));
  std::vector<Number> gl(static_cast<size_t>(m), 0.0), gu(static_cast<size_t>(m));
  for (Index i = 0; i < n; ++i) {
    const auto& b = game.variables()[static_cast<size_t>(i)].bounds;
    xl[static_cast<size_t>(i)] = std::isfinite(b.lower) ? b.lower : -kBig;
    xu[static_cast<size_t>(i)] = std::isfinite(b.upper) ? b.upper : kBig;
    if (!s.fixed.empty() && s.fixed[static_cast<size_t>(i)])
      xl[static_cast<size_t>(i)] = xu[static_cast<size_t>(i)] = x0(i);
  }
  for (Index j = 0; j < m; ++j)
    gu[static_cast<size_t>(j)] =
        game.constraints()[static_cast<size_t>(j)].kind == problems::ConstraintKind::Inequality
            ? kBig
            : 0.0;
  const IpoptProblemOwner ipopt{
      api,
      api.create_problem(n, xl.data(), xu.data(), m, gl.data(), gu.data(),
                         static_cast<Index>(game.jacobian_pattern().nnz()),
                         static_cast<Index>(game.hessian_pattern().nnz()), 0, &JointProblem::eval_f,
                         &JointProblem::eval_g, &JointProblem::eval_grad_f,
                         &JointProblem::eval_jac_g, &JointProblem::eval_h)};
  if (!ipopt.problem) {
    out.status = "ipopt could not create the problem";
    return out;
  }
  ipopt.option("print_level", 0);
  ipopt.option("sb", std::string("yes"));
  ipopt.option("tol", s.tolerance);
  ipopt.option("max_iter", s.max_iterations);
  ipopt.option("max_cpu_time", s.max_seconds);
  ipopt.option("bound_relax_factor", 0.0);
  if (s.polish) {
    ipopt.option("bound_push", 1e-9);
    ipopt.option("bound_frac", 1e-9);
    ipopt.option("mu_init", 1e-6);
  }
  JointProblem problem(game);
  api.set_intermediate_callback(ipopt.problem, &JointProblem::count_iteration);
  std::vector<Number> x(x0.data(), x0.data() + x0.size()), lambda(static_cast<size_t>(m));
  Number cost = 0.0;
  const ApplicationReturnStatus st =
      api.solve(ipopt.problem, x.data(), nullptr, &cost, lambda.data(), nullptr, nullptr, &problem);
  out.iterations = problem.iterations();
  if (!ipopt_ran(st)) {
    out.status = "ipopt failed (status " + std::to_string(static_cast<int>(st)) + ")";
    return out;
  }
  out.status = ipopt_status(st);
  out.converged = st == Solve_Succeeded;
  out.diverging = st == Diverging_Iterates;
  out.x = Eigen::Map<const Eigen::VectorXd>(x.data(), n);
  out.multipliers = -Eigen::Map<const Eigen::VectorXd>(lambda.data(), m);
  out.cost = cost;
  return out;
}

BestResponse best_response_nlopt(const problems::CompiledGame& game, int agent,
                                 const Eigen::VectorXd& x_others, const Eigen::VectorXd& x_start,
                                 const BestResponseSettings& s) {
  BrData d{&game, agent, game.agent_variables(agent), {}, {}, {}, {},
           {},    {},    game.make_workspace()};
  for (int j = 0; j < static_cast<int>(game.num_constraints()); ++j)
    if (game.in_lagrangian(agent, j)) d.cons.push_back(j);
  d.x.assign(x_others.data(), x_others.data() + x_others.size());
  d.f.resize(game.num_objectives());
  d.c.resize(game.num_constraints());
  d.grad.resize(game.gradient_pattern().nnz());
  d.jac.resize(game.jacobian_pattern().nnz());
  const unsigned n = static_cast<unsigned>(d.vars.size());
  BestResponse out;
  std::vector<double> xi(n), lo(n), hi(n);
  for (unsigned k = 0; k < n; ++k) {
    const auto& b = game.variables()[static_cast<size_t>(d.vars[k])].bounds;
    lo[k] = b.lower;
    hi[k] = b.upper;
    if (s.radius > 0) {
      lo[k] = std::max(lo[k], x_others(d.vars[k]) - s.radius);
      hi[k] = std::min(hi[k], x_others(d.vars[k]) + s.radius);
    }
    xi[k] = std::clamp(x_start(d.vars[k]), lo[k], hi[k]);
  }
  {
    std::vector<double> at_solution(n);
    for (unsigned k = 0; k < n; ++k) at_solution[k] = x_others(d.vars[k]);
    out.cost_at_solution = br_objective(n, at_solution.data(), nullptr, &d);
  }
  d.opt = nlopt_create(NLOPT_LD_SLSQP, n);
  nlopt_set_lower_bounds(d.opt, lo.data());
  nlopt_set_upper_bounds(d.opt, hi.data());
  nlopt_set_min_objective(d.opt, br_objective, &d);
  unsigned m_ineq = 0, m_eq = 0;
  for (int j : d.cons)
    (game.constraints()[static_cast<size_t>(j)].kind == problems::ConstraintKind::Equality
         ? m_eq
         : m_ineq)++;
  if (m_ineq) {
    const std::vector<double> tol(m_ineq, 1e-10);
    nlopt_add_inequality_mconstraint(d.opt, m_ineq, br_inequalities, &d, tol.data());
  }
  if (m_eq) {
    const std::vector<double> tol(m_eq, 1e-10);
    nlopt_add_equality_mconstraint(d.opt, m_eq, br_equalities, &d, tol.data());
  }
  nlopt_set_ftol_rel(d.opt, s.relative_tolerance);
  nlopt_set_xtol_rel(d.opt, 1e-12);
  nlopt_set_maxeval(d.opt, s.max_evaluations);
  double best = 0;
  const nlopt_result r = nlopt_optimize(d.opt, xi.data(), &best);
  nlopt_destroy(d.opt);
  out.best_cost = best;
  out.x = x_others;
  for (unsigned k = 0; k < n; ++k) out.x(d.vars[k]) = xi[k];
  // Feasibility at the returned point: SLSQP may end slightly off a nonconvex constraint, where
  // a lower cost proves nothing.
  {
    std::vector<double> xv(out.x.data(), out.x.data() + out.x.size());
    game.evaluate(xv, d.f, d.c, d.ws);
    game.first_derivatives(xv, d.grad, d.jac, d.ws);
    const auto& p = game.jacobian_pattern();
    for (int j : d.cons) {
      const auto jj = static_cast<size_t>(j);
      double norm = 1.0;
      for (int e = p.row_start[jj]; e < p.row_start[jj + 1]; ++e)
        norm = std::max(norm, std::abs(d.jac[static_cast<size_t>(e)]));
      const double v = game.constraints()[jj].kind == problems::ConstraintKind::Equality
                           ? std::abs(d.c[jj])
                           : std::max(0.0, -d.c[jj]);
      out.violation = std::max(out.violation, v / norm);
    }
  }
  const bool stopped_on_tolerance = r == NLOPT_SUCCESS || r == NLOPT_FTOL_REACHED ||
                                    r == NLOPT_XTOL_REACHED || r == NLOPT_STOPVAL_REACHED;
  const bool feasible = out.violation <= s.feasibility_tolerance;
  out.status = d.failed ? "callback failed" : !feasible ? "infeasible" : nlopt_status(r);
  out.converged = !d.failed && stopped_on_tolerance && feasible;
  return out;
}

}  // namespace coordkit::solvers
