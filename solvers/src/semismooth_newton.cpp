#include "coordkit/solvers/semismooth_newton.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>

#include "coordkit/solvers/proximal_perturbation.hpp"

namespace coordkit::solvers {

const char* to_string(SolveStatus s) {
  switch (s) {
    case SolveStatus::NotRun:
      return "not run";
    case SolveStatus::Solved:
      return "solved";
    case SolveStatus::IterationLimit:
      return "iteration limit";
    case SolveStatus::TimeLimit:
      return "time limit";
    case SolveStatus::LineSearchStalled:
      return "line search stalled";
    case SolveStatus::NumericalFailure:
      return "numerical failure";
    case SolveStatus::Stagnated:
      return "stagnated";
  }
  return "?";
}

const char* to_string(LinearSolverChoice c) {
  switch (c) {
    case LinearSolverChoice::Automatic:
      return "automatic";
    case LinearSolverChoice::DenseLu:
      return "dense-lu";
    case LinearSolverChoice::Klu:
      return "klu";
  }
  return "?";
}

std::string SemismoothNewtonSettings::validate() const {
  auto bad = [](const char* field, double v, const char* bound) {
    return std::string(field) + " = " + std::to_string(v) + " must be " + bound;
  };
  if (!(tolerance > 0)) return bad("tolerance", tolerance, "> 0");
  if (max_iterations < 1) return bad("max_iterations", max_iterations, ">= 1");
  if (!(max_seconds > 0)) return bad("max_seconds", max_seconds, "> 0");
  if (!(armijo_sigma > 0 && armijo_sigma < 0.5))
    return bad("armijo_sigma", armijo_sigma, "in (0, 0.5)");
  if (!(backtrack > 0 && backtrack < 1)) return bad("backtrack", backtrack, "in (0, 1)");
  if (!(min_step > 0 && min_step < 1)) return bad("min_step", min_step, "in (0, 1)");
  if (!(descent_rho >= 0)) return bad("descent_rho", descent_rho, ">= 0");
  if (!(descent_p > 2)) return bad("descent_p", descent_p, "> 2");
  if (!(regularization > 0)) return bad("regularization", regularization, "> 0");
  if (regularization_tries < 0) return bad("regularization_tries", regularization_tries, ">= 0");
  if (nonmonotone_memory < 1) return bad("nonmonotone_memory", nonmonotone_memory, ">= 1");
  if (!(penalty_lambda > 0 && penalty_lambda < 1))
    return bad("penalty_lambda", penalty_lambda, "in (0, 1)");
  if (dense_threshold < 0) return bad("dense_threshold", dense_threshold, ">= 0");
  if (!(stagnation_gradient >= 0 && stagnation_gradient < 1))
    return bad("stagnation_gradient", stagnation_gradient, "in [0, 1)");
  if (proximal_stages < 0) return bad("proximal_stages", proximal_stages, ">= 0");
  if (!(near_miss_residual >= 0 && std::isfinite(near_miss_residual)))
    return bad("near_miss_residual", near_miss_residual, ">= 0 and finite");
  if (!(smoothing_start > 0 && std::isfinite(smoothing_start)))
    return bad("smoothing_start", smoothing_start, "> 0 and finite");
  if (!(smoothing_reduction > 0 && smoothing_reduction < 1))
    return bad("smoothing_reduction", smoothing_reduction, "in (0, 1)");
  if (smoothing_min_pairs < 0) return bad("smoothing_min_pairs", smoothing_min_pairs, ">= 0");
  if (stagnation_iterations < 0) return bad("stagnation_iterations", stagnation_iterations, ">= 0");
  if (!(stagnation_decrease > 0 && stagnation_decrease < 1))
    return bad("stagnation_decrease", stagnation_decrease, "in (0, 1)");
  if (!(stagnation_step > 0 && stagnation_step <= 1))
    return bad("stagnation_step", stagnation_step, "in (0, 1]");
  return {};
}

SemismoothNewtonSettings random_start_settings(SemismoothNewtonSettings s) {
  s.proximal_stages = 0;
  s.smoothing = SmoothingPhase::Off;
  return s;
}

int bounded_components(const Mcp& p) {
  int k = 0;
  for (Eigen::Index i = 0; i < p.dimension(); ++i)
    k += std::isfinite(p.lower()(i)) || std::isfinite(p.upper()(i)) ? 1 : 0;
  return k;
}

const char* to_string(SmoothingPhase s) {
  switch (s) {
    case SmoothingPhase::Auto:
      return "auto";
    case SmoothingPhase::On:
      return "on";
    case SmoothingPhase::Off:
      return "off";
  }
  return "?";
}

void set_fail_fast(SemismoothNewtonSettings& s, int steps) {
  s.stagnation_iterations = steps;
  s.stagnation_gradient = steps == 0 ? 0.0 : SemismoothNewtonSettings{}.stagnation_gradient;
}

SemismoothNewtonResult solve_with_restarts(const Mcp& mcp, const Eigen::VectorXd& z0,
                                           const SemismoothNewtonSettings& s) {
  return RestartingSolver(mcp, s).solve(z0);
}

std::vector<std::string> Mcp::component_labels() const {
  std::vector<std::string> labels;
  for (int i = 1; i <= dimension(); ++i) labels.push_back("z" + std::to_string(i));
  return labels;
}

PatternWithDiagonal with_diagonal(const Eigen::SparseMatrix<double>& J) {
  const int n = static_cast<int>(J.rows());
  std::vector<Eigen::Triplet<double>> t;
  for (int c = 0; c < J.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(J, c); it; ++it)
      t.emplace_back(it.row(), it.col(), 0.0);
  for (int i = 0; i < n; ++i) t.emplace_back(i, i, 0.0);
  PatternWithDiagonal p;
  p.pattern.resize(n, n);
  p.pattern.setFromTriplets(t.begin(), t.end());
  p.pattern.makeCompressed();
  const Eigen::SparseMatrix<double>& H = p.pattern;
  auto index_of = [&H](int r, int c) {
    const int* begin = H.innerIndexPtr() + H.outerIndexPtr()[c];
    const int* end = H.innerIndexPtr() + H.outerIndexPtr()[c + 1];
    return static_cast<int>(std::lower_bound(begin, end, r) - H.innerIndexPtr());
  };
  for (int c = 0; c < J.outerSize(); ++c)
    for (int k = J.outerIndexPtr()[c]; k < J.outerIndexPtr()[c + 1]; ++k)
      p.from_j.push_back(index_of(J.innerIndexPtr()[k], c));
  for (int i = 0; i < n; ++i) p.diagonal.push_back(index_of(i, i));
  return p;
}

void natural_residual(const Eigen::VectorXd& z, const Eigen::VectorXd& F, const Eigen::VectorXd& l,
                      const Eigen::VectorXd& u, Eigen::VectorXd& r) {
  // z - mid(l, u, z - F) written as mid(z - u, F, z - l): the same number without subtracting F
  // from z, which loses F entirely when |z| dwarfs it (a free z of -1.8e20 with F = 1 had
  // residual 0 and counted as a solution).
  r.resize(z.size());
  for (Eigen::Index i = 0; i < z.size(); ++i)
    r(i) = std::abs(std::max(z(i) - u(i), std::min(F(i), z(i) - l(i))));
}

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();
// A solve that meets the tolerance with a residual above this fraction of the previous one
// converges linearly (a singular solution) and is polished with up to kPolishSteps more steps.
constexpr double kSlowConvergence = 0.05;
constexpr int kPolishSteps = 100;
// The smoothing phase ends (plain Fischer-Burmeister from there) when mu falls below this
// fraction of its start; mu falls at most by kSmoothingMaxDecrease per step.
constexpr double kSmoothingEnd = 1e-10;
constexpr double kSmoothingMaxDecrease = 0.1;

// phi(a, b) and its partial derivatives (an element of the B-subdifferential at (0, 0)). With
// a smoothing parameter mu > 0, sqrt(a^2 + b^2 + 2 mu^2) - a - b (Kanzow 1996): smooth, with
// roots on the curve ab = mu^2, a, b > 0 (the central path of an interior-point method).
struct Phi {
  bool penalized;
  double lambda;
  double mu = 0.0;
  double radius(double a, double b) const {
    return mu > 0 ? std::hypot(std::hypot(a, b), std::sqrt(2.0) * mu) : std::hypot(a, b);
  }
  // d phi / d mu.
  double dmu(double a, double b) const {
    return mu > 0 ? (penalized ? lambda : 1.0) * 2 * mu / radius(a, b) : 0.0;
  }
  void operator()(double a, double b, double& v, double& da, double& db) const {
    const double r = radius(a, b);
    double ga, gb;
    if (r > 0) {
      ga = a / r - 1;
      gb = b / r - 1;
    } else {
      ga = gb = std::sqrt(0.5) - 1;
    }
    // For a, b > 0, r - a - b cancels: 1 - 1e-17 - 1 is 0, so a component with a = 1e-17 and
    // b = 1 would count as solved and hold its neighbours 1e-17^(1/4) off their root (quarquad).
    // -2ab / (r + a + b) is the same number without the cancellation (2 mu^2 - 2ab smoothed).
    if (a > 0 && b > 0)
      v = 2 * mu * (mu / (r + a + b)) - 2 * a * (b / (r + a + b));  // b / (...) < 1: no overflow
    else
      v = r - a - b;
    if (!penalized) {
      da = ga;
      db = gb;
      return;
    }
    const double ap = std::max(a, 0.0), bp = std::max(b, 0.0);
    v = lambda * v - (1 - lambda) * ap * bp;
    da = lambda * ga - (1 - lambda) * (a > 0 ? bp : 0.0);
    db = lambda * gb - (1 - lambda) * (b > 0 ? ap : 0.0);
  }
};

class Solver {
 public:
  Solver(const Mcp& p, const SemismoothNewtonSettings& s)
      : p_(p), s_(s), phi_{s.penalized, s.penalty_lambda}, l_(p.lower()), u_(p.upper()) {
    n_ = p.dimension();
    smoothing_ =
        s.smoothing == SmoothingPhase::On ||
        (s.smoothing == SmoothingPhase::Auto && bounded_components(p) >= s.smoothing_min_pairs);
    J_ = p.jacobian_pattern();
    J_.makeCompressed();
    dense_ = s.linear_solver == LinearSolverChoice::DenseLu ||
             (s.linear_solver == LinearSolverChoice::Automatic && n_ <= s.dense_threshold);
    // The dense LU gets H on dense storage: no sparse pattern, scatter map or conversion.
    if (dense_)
      Hd_.setZero(n_, n_);
    else
      build_newton_pattern();
    linear_ = make_linear_solver(dense_ ? LinearSolverKind::DenseLu : LinearSolverKind::Klu);
    // A free component's Phi_i is -F_i, with the constant derivatives (0, -1) set here once.
    Da_.setZero(n_);
    Db_.setConstant(n_, -1.0);
    Dm_.setZero(n_);
    for (int i = 0; i < n_; ++i)
      if (std::isfinite(l_(i)) || std::isfinite(u_(i))) bounded_.push_back(i);
  }

  SemismoothNewtonResult run(const Eigen::VectorXd& z0) {
    const auto start = std::chrono::steady_clock::now();
    linear_->forget_numeric();  // every run as from a new solver: results do not depend on reuse
    SemismoothNewtonResult res;
    res.linear_solver = linear_->kind();
    res.condition_names = p_.condition_names();
    // Polishing a slowly converging solution: the best point since the tolerance was met.
    bool polishing = false;
    int polish_steps = 0;
    double polished_residual = 0.0, previous_residual = kInf, last_step = kInf;
    Eigen::VectorXd polished_z, polished_F;
    auto finish = [&](SolveStatus st, std::string msg) {
      if (polishing) {
        z_ = polished_z;
        F_ = polished_F;
        snap_to_box(res);
        merit_ = merit_of(z_, F_, Phi_);
        res.merit = merit_;
        st = SolveStatus::Solved;
        msg = "natural residual below tolerance (polished " + std::to_string(polish_steps) +
              " more steps: linear convergence to a singular solution)";
      }
      res.status = st;
      res.total_iterations = res.iterations;
      res.message = std::move(msg);
      res.z = z_;
      residuals(res);
      res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return res;
    };
    // Bad settings or a start of the wrong size are the call's failure, not a solve outcome.
    if (const std::string err = s_.validate(); !err.empty())
      throw std::invalid_argument("semismooth Newton settings: " + err);
    if (z0.size() != n_)
      throw std::invalid_argument("semismooth Newton start: " + std::to_string(z0.size()) +
                                  " entries, the problem has " + std::to_string(n_));
    z_ = z0.cwiseMax(l_).cwiseMin(u_);
    p_.evaluate(z_, F_);
    ++res.function_evaluations;
    // J at the start is kept for the first iteration when it is finite.
    bool jacobian_current = F_.allFinite() && (++res.jacobian_evaluations, jacobian_finite(z_));
    if (!jacobian_current) {
      // Functions such as q^0.8 are singular on a bound (q = 0) but fine inside: start a hair
      // inside the bounds instead.
      for (Eigen::Index i = 0; i < z_.size(); ++i) {
        const double scale = std::isfinite(l_(i))   ? std::abs(l_(i))
                             : std::isfinite(u_(i)) ? std::abs(u_(i))
                                                    : 0.0;
        const double m = 1e-8 * std::max(1.0, scale);
        if (u_(i) - l_(i) > 2 * m) z_(i) = std::clamp(z_(i), l_(i) + m, u_(i) - m);
      }
      p_.evaluate(z_, F_);
      ++res.function_evaluations;
      if (!F_.allFinite())
        return finish(SolveStatus::NumericalFailure, "F is not finite at the start");
    }
    start_smoothing();
    merit_ = merit_of(z_, F_, Phi_);
    std::deque<double> history{merit_};
    Eigen::VectorXd d, grad, z_trial, F_trial, Phi_trial;
    // Watchdog: when the nonmonotone search has not improved on the best point for M iterations,
    // go back to the best point and continue with the monotone rule.
    int memory = s_.nonmonotone_memory, since_best = 0, stalled = 0;
    double previous_step = 1.0;
    double best_merit = merit_;
    Eigen::VectorXd best_z = z_, best_F = F_, best_Phi = Phi_;
    // The smoothing phase is over: plain FB with the nonmonotone search from this point.
    auto end_smoothing = [&] {
      phi_.mu = 0.0;
      merit_ = merit_of(z_, F_, Phi_);
      history.assign(1, merit_);
      memory = s_.nonmonotone_memory;
      best_merit = merit_;
      best_z = z_;
      best_F = F_;
      best_Phi = Phi_;
      since_best = stalled = 0;
    };
    for (;;) {
      natural_residual(z_, F_, l_, u_, r_);
      res.natural_residual = r_.size() ? r_.lpNorm<Eigen::Infinity>() : 0.0;
      if (phi_.mu > 0 && res.natural_residual <= s_.tolerance) end_smoothing();
      res.merit = merit_;
      if (polishing) {
        if (res.natural_residual <= polished_residual) {
          polished_residual = res.natural_residual;
          polished_z = z_;
          polished_F = F_;
        }
        // Linear convergence with rate r leaves a distance of about |step| / (1 - r) to the
        // solution: stop when the step is at rounding level (the residual may round to 0 long
        // before: F = (1 - z)^4 at 1e-5 of the root).
        if (last_step <= 1e-12 * std::max(1.0, z_.lpNorm<Eigen::Infinity>()) ||
            ++polish_steps >= kPolishSteps)
          return finish(SolveStatus::Solved, "");
      } else if (res.natural_residual <= s_.tolerance &&
                 res.natural_residual > kSlowConvergence * previous_residual &&
                 deflation_ == nullptr) {
        // The tolerance met at a linear rate (a quadratic rate would have jumped past it): a
        // singular solution, where a residual of 1e-10 can leave 1e-5 of distance (F = (z-1)^2).
        // Keep the Newton steps going while they shrink.
        polishing = true;
        polished_residual = res.natural_residual;
        polished_z = z_;
        polished_F = F_;
      } else if (res.natural_residual <= s_.tolerance) {
        snap_to_box(res);
        return finish(SolveStatus::Solved, "natural residual below tolerance");
      }
      if (res.iterations >= s_.max_iterations)
        return finish(SolveStatus::IterationLimit,
                      "reached " + std::to_string(s_.max_iterations) + " iterations");
      if (const auto now = std::chrono::steady_clock::now();
          std::chrono::duration<double>(now - start).count() > s_.max_seconds || now > deadline_)
        return finish(SolveStatus::TimeLimit, "reached the time limit");
      ++res.iterations;
      if (!jacobian_current) {
        ++res.jacobian_evaluations;
        p_.jacobian(z_, J_);
      }
      jacobian_current = false;
      if (phi_.mu > 0) {
        double t = 1.0;
        if (smoothing_step(res, d, z_trial, F_trial, Phi_trial, t)) {
          previous_step = t;
          last_step = t * d.lpNorm<Eigen::Infinity>();
          previous_residual = res.natural_residual;
          ++res.smoothing_steps;
          if (phi_.mu <= kSmoothingEnd * mu_bar_) end_smoothing();
          continue;
        }
        end_smoothing();  // the smoothing path is lost: plain FB from the same point
      }
      newton_matrix();
      if (dense_)
        grad.noalias() = Hd_.transpose() * Phi_;
      else
        grad = H_.transpose() * Phi_;
      // Every entry of H meets a component of Phi (finite here) in H' Phi: a non-finite
      // Jacobian shows in n numbers, without a pass over its nonzeros per iteration.
      if (!grad.allFinite())
        return finish(SolveStatus::NumericalFailure, "the Jacobian is not finite");
      rhs_ = -Phi_;
      bool newton = solve_newton(d, res);
      if (deflation_) {
        // Merit m^2 |Phi|^2 / 2: gradient m^2 (H' Phi + |Phi|^2 grad log m); step d / (1 - g'd).
        Eigen::VectorXd glog;
        const double m2 = deflation_square(z_, &glog);
        grad = m2 * (grad + Phi_.squaredNorm() * glog);
        if (newton) {
          const double tau = 1.0 / (1.0 - glog.dot(d));
          newton = std::isfinite(tau) && tau > 0;
          if (newton) d *= tau;
        }
      }
      // A stationary point of the merit that is not a solution: H' Phi = 0 with Phi != 0 (then
      // d = -grad = 0 passes the Armijo test forever).
      // (Not while polishing: at a singular solution H vanishes with Phi.)
      if (!polishing && s_.stagnation_gradient > 0 &&
          grad.lpNorm<Eigen::Infinity>() <=
              s_.stagnation_gradient * Phi_.lpNorm<Eigen::Infinity>() * newton_matrix_scale())
        return finish(SolveStatus::Stagnated,
                      "stationary point of the merit function: |grad| = " +
                          std::to_string(grad.lpNorm<Eigen::Infinity>()) +
                          " with |Phi| = " + std::to_string(Phi_.lpNorm<Eigen::Infinity>()));
      if (newton) {
        const double slope = grad.dot(d);
        newton = std::isfinite(slope) &&
                 (slope <= -s_.descent_rho * std::pow(d.norm(), s_.descent_p) ||
                  (slope <= -0.5 * Phi_.squaredNorm() &&
                   d.lpNorm<Eigen::Infinity>() <= std::max(1.0, z_.lpNorm<Eigen::Infinity>())));
      }
      if (!newton) d = -grad;
      const double merit_before_step = merit_;
      const double reference = *std::max_element(history.begin(), history.end());
      double t = 1.0;
      bool accepted = false;
      for (int attempt = 0; attempt < 2 && !accepted; ++attempt) {
        const double slope = grad.dot(d);
        for (t = 1.0; t >= s_.min_step; t *= s_.backtrack) {
          z_trial = z_ + t * d;
          p_.evaluate(z_trial, F_trial);
          ++res.function_evaluations;
          if (!F_trial.allFinite()) continue;
          const double m = merit_of(z_trial, F_trial, Phi_trial);
          if (m <= reference + s_.armijo_sigma * t * slope) {
            accepted = true;
            merit_ = m;
            break;
          }
        }
        if (!accepted && newton) {  // fall back to the steepest-descent direction once
          newton = false;
          d = -grad;
        } else {
          break;
        }
      }
      if (!accepted)
        return finish(SolveStatus::LineSearchStalled, "no step length down to " +
                                                          std::to_string(s_.min_step) +
                                                          " decreased the merit function");
      (newton ? res.newton_steps : res.gradient_steps)++;
      z_.swap(z_trial);
      F_.swap(F_trial);
      Phi_.swap(Phi_trial);
      const bool monotone_step = memory == 1;
      if (merit_ < best_merit) {
        best_merit = merit_;
        best_z = z_;
        best_F = F_;
        best_Phi = Phi_;
        since_best = 0;
      } else if (memory > 1 && ++since_best >= memory) {
        z_ = best_z;
        F_ = best_F;
        Phi_ = best_Phi;
        merit_ = best_merit;
        memory = 1;
        ++res.watchdog_restarts;
        history.clear();
        stalled = 0;
      }
      if (monotone_step && s_.stagnation_iterations > 0) {
        // A step length that grows again means the iterates are leaving the bad region.
        const bool no_progress = merit_ > (1 - s_.stagnation_decrease) * merit_before_step &&
                                 t < s_.stagnation_step && t <= previous_step;
        stalled = no_progress ? stalled + 1 : 0;
        if (stalled >= s_.stagnation_iterations)
          return finish(SolveStatus::Stagnated,
                        std::to_string(stalled) +
                            " monotone steps each reduced the merit by less than " +
                            std::to_string(s_.stagnation_decrease) + " (step lengths below " +
                            std::to_string(s_.stagnation_step) + ")");
      }
      previous_step = t;
      last_step = t * d.lpNorm<Eigen::Infinity>();
      previous_residual = res.natural_residual;
      history.push_back(merit_);
      while (static_cast<int>(history.size()) > memory) history.pop_front();
    }
  }

 public:
  void set_deflation(const Deflation* d) { deflation_ = d && !d->roots.empty() ? d : nullptr; }
  void set_deadline(Clock::time_point t) { deadline_ = t; }

 private:
  // The merit 1/2 |Phi_mu|^2 M^2 + 1/2 mu^2 (mu = 0 outside the smoothing phase).
  double merit_of(const Eigen::VectorXd& z, const Eigen::VectorXd& F, Eigen::VectorXd& out) {
    return phi_values(z, F, out) * deflation_square(z) + 0.5 * phi_.mu * phi_.mu;
  }

  void start_smoothing() {
    phi_.mu = mu_bar_ = 0.0;
    if (!smoothing_ || deflation_) return;
    phi_values(z_, F_, Phi_);
    mu_bar_ = s_.smoothing_start * Phi_.lpNorm<Eigen::Infinity>();
    phi_.mu = mu_bar_;
    merit_ref_ = merit_of(z_, F_, Phi_);
  }

  // One step of the smoothing Newton method of Qi, Sun and Zhou (2000) on (mu, Phi_mu(z)) = 0:
  // mu moves towards smoothing_reduction * mu_0 * min(1, merit / merit_0) (so it falls with the
  // residual, quadratically near a solution) and z by the Newton step of Phi_mu for that move,
  // both scaled by one Armijo search on 1/2 (mu^2 + |Phi_mu|^2). False (nothing changed) when
  // no step length is accepted or the Newton matrix is singular.
  bool smoothing_step(SemismoothNewtonResult& res, Eigen::VectorXd& d, Eigen::VectorXd& z_trial,
                      Eigen::VectorXd& F_trial, Eigen::VectorXd& Phi_trial, double& t) {
    const double mu = phi_.mu;
    newton_matrix();
    // Off the smoothed path (|Phi_mu|_inf > mu) mu is held (a centring step): measured on the
    // swap (README, How it solves), a mu that falls while the iterates lag behind leaves them at a
    // kink of the plain function, where the steps shrink as in plain FB.
    const double target =
        Phi_.lpNorm<Eigen::Infinity>() > mu
            ? mu
            : std::max(kSmoothingMaxDecrease * mu,
                       s_.smoothing_reduction * mu_bar_ * std::min(1.0, merit_ / merit_ref_));
    const double dmu = std::min(target, mu) - mu;
    rhs_ = -Phi_ - dmu * Dm_;
    if (!solve_newton(d, res)) return false;
    const double slope = mu * dmu - Phi_.squaredNorm();
    if (!(slope < 0)) return false;
    for (t = 1.0; t >= s_.min_step; t *= s_.backtrack) {
      z_trial = z_ + t * d;
      p_.evaluate(z_trial, F_trial);
      ++res.function_evaluations;
      if (!F_trial.allFinite()) continue;
      phi_.mu = mu + t * dmu;
      const double m = merit_of(z_trial, F_trial, Phi_trial);
      if (m <= merit_ + s_.armijo_sigma * t * slope) {
        merit_ = m;
        z_.swap(z_trial);
        F_.swap(F_trial);
        Phi_.swap(Phi_trial);
        ++res.newton_steps;
        return true;
      }
    }
    phi_.mu = mu;
    return false;
  }

  // M(z)^2 (1 without deflation) and, when asked, grad log M(z).
  double deflation_square(const Eigen::VectorXd& z, Eigen::VectorXd* glog = nullptr) const {
    if (glog) glog->setZero(z.size());
    if (!deflation_) return 1.0;
    const Eigen::Index k = deflation_->dimensions < 0 ? z.size() : deflation_->dimensions;
    const double p = deflation_->power, shift = deflation_->shift;
    double log_m = 0.0;
    for (const Eigen::VectorXd& r : deflation_->roots) {
      const Eigen::VectorXd diff = z.head(k) - r.head(k);
      const double dist = std::max(diff.norm(), 1e-300);
      const double inv = std::pow(dist, -p);
      log_m += std::log(inv + shift);
      if (glog) glog->head(k) += (-p * inv / (dist * dist) / (inv + shift)) * diff;
    }
    return std::exp(2.0 * std::min(log_m, 300.0));
  }

  // Phi(z) for given F; returns 1/2 ||Phi||^2. Fills D_a, D_b when `derivatives` (the free
  // components' are constant, set in the constructor).
  double phi_values(const Eigen::VectorXd& z, const Eigen::VectorXd& F, Eigen::VectorXd& out,
                    bool derivatives = false) {
    // -F everywhere (vectorised), then the bounded components.
    out = -F;
    for (const int i : bounded_) {
      const bool lo = std::isfinite(l_(i)), hi = std::isfinite(u_(i));
      double v, da = 0, db = 0, dm = 0;
      if (lo && !hi) {
        phi_(z(i) - l_(i), F(i), v, da, db);
        if (derivatives) dm = phi_.dmu(z(i) - l_(i), F(i));
      } else if (!lo && hi) {
        double pa, pb;
        phi_(u_(i) - z(i), -F(i), v, pa, pb);
        v = -v;
        da = pa;
        db = pb;
        if (derivatives) dm = -phi_.dmu(u_(i) - z(i), -F(i));
      } else {
        double s, sa, sb, pa, pb;
        phi_(u_(i) - z(i), -F(i), s, sa, sb);
        phi_(z(i) - l_(i), s, v, pa, pb);
        da = pa - pb * sa;
        db = -pb * sb;
        if (derivatives) dm = phi_.dmu(z(i) - l_(i), s) + pb * phi_.dmu(u_(i) - z(i), -F(i));
      }
      out(i) = v;
      if (derivatives) {
        Da_(i) = da;
        Db_(i) = db;
        Dm_(i) = dm;
      }
    }
    return 0.5 * out.squaredNorm();
  }

  // The pattern of H = diag(Da) + diag(Db) J: J's pattern plus the diagonal, fixed once.
  void build_newton_pattern() {
    PatternWithDiagonal p = with_diagonal(J_);
    H_ = std::move(p.pattern);
    j_to_h_ = std::move(p.from_j);
    diag_ = std::move(p.diagonal);
  }

  // The iterates may end a rounding error outside the bounds (FB does not keep them in): the
  // solution on the box when it is as good there.
  void snap_to_box(SemismoothNewtonResult& res) {
    const Eigen::VectorXd boxed = z_.cwiseMax(l_).cwiseMin(u_);
    if (boxed == z_) return;
    Eigen::VectorXd Fb;
    p_.evaluate(boxed, Fb);
    ++res.function_evaluations;
    natural_residual(boxed, Fb, l_, u_, r_);
    if (Fb.allFinite() && r_.lpNorm<Eigen::Infinity>() <= s_.tolerance) {
      z_ = boxed;
      F_ = Fb;
    }
  }

  bool jacobian_finite(const Eigen::VectorXd& z) {
    p_.jacobian(z, J_);
    return Eigen::Map<const Eigen::VectorXd>(J_.valuePtr(), J_.nonZeros()).allFinite();
  }

  void newton_matrix() {
    phi_values(z_, F_, Phi_, true);
    const double* j = J_.valuePtr();
    const int* rows = J_.innerIndexPtr();
    if (dense_ && J_.nonZeros() == static_cast<Eigen::Index>(n_) * n_) {
      // A full pattern is J on column-major storage already: one vectorised row scaling.
      Hd_.noalias() = Db_.asDiagonal() * Eigen::Map<const Eigen::MatrixXd>(j, n_, n_);
      Hd_.diagonal() += Da_;
      return;
    }
    if (dense_) {
      Hd_.setZero();
      const int* outer = J_.outerIndexPtr();
      for (int c = 0; c < n_; ++c) {
        double* col = Hd_.col(c).data();
        for (int k = outer[c]; k < outer[c + 1]; ++k) col[rows[k]] = Db_(rows[k]) * j[k];
      }
      Hd_.diagonal() += Da_;
      return;
    }
    double* h = H_.valuePtr();
    std::fill(h, h + H_.nonZeros(), 0.0);
    for (Eigen::Index k = 0; k < J_.nonZeros(); ++k)
      h[j_to_h_[static_cast<size_t>(k)]] = Db_(rows[k]) * j[k];
    for (int i = 0; i < n_; ++i) h[diag_[static_cast<size_t>(i)]] += Da_(i);
  }

  // max(1, max |H_ij|): the scale against which H' Phi counts as zero.
  double newton_matrix_scale() const {
    const Eigen::Map<const Eigen::VectorXd> h(dense_ ? Hd_.data() : H_.valuePtr(),
                                              dense_ ? Hd_.size() : H_.nonZeros());
    return std::max(1.0, h.size() ? h.lpNorm<Eigen::Infinity>() : 0.0);
  }

  double& diagonal_entry(int i) {
    return dense_ ? Hd_(i, i) : H_.valuePtr()[diag_[static_cast<size_t>(i)]];
  }

  bool factor_and_solve(Eigen::VectorXd& d) {
    const bool factored = dense_ ? linear_->factor(Hd_) : linear_->factor(H_);
    return factored && linear_->solve(rhs_, d) && d.allFinite();
  }

  // Solves H d = rhs_ (-Phi unless the smoothing phase set it).
  bool solve_newton(Eigen::VectorXd& d, SemismoothNewtonResult& res) {
    if (factor_and_solve(d)) return true;
    // Singular: proximal shifts H + delta I with growing delta.
    double scale = 1.0;
    for (int i = 0; i < n_; ++i) scale = std::max(scale, std::abs(diagonal_entry(i)));
    double delta = s_.regularization * scale;
    for (int k = 0; k < s_.regularization_tries; ++k, delta *= 10) {
      for (int i = 0; i < n_; ++i) diagonal_entry(i) += delta;
      const bool ok = factor_and_solve(d);
      for (int i = 0; i < n_; ++i) diagonal_entry(i) -= delta;
      if (ok) {
        ++res.regularized_steps;
        return true;
      }
    }
    return false;
  }

  void residuals(SemismoothNewtonResult& res) {
    res.residual_per_condition.assign(res.condition_names.size(), 0.0);
    if (F_.size() != n_) return;
    natural_residual(z_, F_, l_, u_, r_);
    res.natural_residual = r_.size() ? r_.lpNorm<Eigen::Infinity>() : 0.0;
    for (int i = 0; i < n_; ++i) {
      auto& slot = res.residual_per_condition[static_cast<size_t>(p_.condition_of(i))];
      slot = std::max(slot, r_(i));
    }
  }

  const Mcp& p_;
  SemismoothNewtonSettings s_;
  Phi phi_;
  const Eigen::VectorXd& l_;
  const Eigen::VectorXd& u_;
  int n_ = 0;
  Eigen::VectorXd z_, F_, Phi_, Da_, Db_, Dm_, r_, rhs_;
  std::vector<int> bounded_;  // the components with a finite bound
  // The smoothing phase (mu itself is phi_.mu): mu_0 and the merit at the start.
  double mu_bar_ = 0.0, merit_ref_ = 0.0;
  bool smoothing_ = false;  // the phase runs (the settings ask for it, for this problem)
  double merit_ = 0.0;
  Eigen::SparseMatrix<double> J_, H_;  // H: the sparse path's Newton matrix
  Eigen::MatrixXd Hd_;                 // the dense path's
  bool dense_ = false;
  std::vector<int> j_to_h_, diag_;
  std::unique_ptr<LinearSolver> linear_;
  const Deflation* deflation_ = nullptr;
  Clock::time_point deadline_ = Clock::time_point::max();
};

}  // namespace

class SemismoothNewtonImpl : public Solver {
 public:
  using Solver::Solver;
};

SemismoothNewtonSolver::SemismoothNewtonSolver(const Mcp& problem,
                                               const SemismoothNewtonSettings& settings) {
  if (const std::string err = settings.validate(); !err.empty())
    throw std::invalid_argument("semismooth Newton settings: " + err);
  impl_ = std::make_unique<SemismoothNewtonImpl>(problem, settings);
}
SemismoothNewtonSolver::~SemismoothNewtonSolver() = default;
SemismoothNewtonSolver::SemismoothNewtonSolver(SemismoothNewtonSolver&&) noexcept = default;

SemismoothNewtonResult SemismoothNewtonSolver::solve(const Eigen::VectorXd& z0,
                                                     const Deflation* deflation) {
  impl_->set_deflation(deflation);
  impl_->set_deadline(deadline_);
  return impl_->run(z0);
}

namespace {
// The restarts are plain FB: the smoothing phase belongs to the first attempt.
SemismoothNewtonSettings with(SemismoothNewtonSettings s, bool penalized, int memory) {
  s.smoothing = SmoothingPhase::Off;
  if (penalized) s.penalized = true;
  if (memory > 0) s.nonmonotone_memory = memory;
  return s;
}
}  // namespace

RestartingSolver::RestartingSolver(const Mcp& problem, const SemismoothNewtonSettings& s)
    : problem_(problem), settings_(s), first_(problem, s) {
  // Without a finite bound every Phi_i is -F_i under either function: the penalised restart
  // would repeat the first solve step for step.
  bounded_ = problem.lower().array().isFinite().any() || problem.upper().array().isFinite().any();
}

RestartingSolver::~RestartingSolver() = default;
RestartingSolver::RestartingSolver(RestartingSolver&&) noexcept = default;

SemismoothNewtonResult RestartingSolver::solve(const Eigen::VectorXd& z0) {
  // One time budget for every attempt of this start: max_seconds from now.
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(std::min(settings_.max_seconds, 1e9)));
  first_.set_deadline(deadline);
  if (penalized_) penalized_->set_deadline(deadline);
  if (monotone_) monotone_->set_deadline(deadline);
  if (smoothing_) smoothing_->set_deadline(deadline);
  if (proximal_) proximal_->set_deadline(deadline);
  SemismoothNewtonResult r = first_.solve(z0);
  if (r.status == SolveStatus::Solved) return r;
  // The restart solvers are set up on the first failure only.
  if (!penalized_ && bounded_) {
    penalized_.emplace(problem_, with(settings_, true, 0));
    penalized_->set_deadline(deadline);
  }
  if (!monotone_) {
    monotone_.emplace(problem_, with(settings_, false, 1));
    monotone_->set_deadline(deadline);
  }
  int attempts = 1, iterations = r.total_iterations, fevals = r.function_evaluations,
      jevals = r.jacobian_evaluations;
  double seconds = r.seconds;
  auto success = [&](SemismoothNewtonResult again, const char* how) {
    again.message += how;
    again.restarted = true;
    again.attempts = attempts;
    again.total_iterations += iterations;
    again.function_evaluations += fevals;
    again.jacobian_evaluations += jevals;
    again.seconds += seconds;
    return again;
  };
  auto count = [&](const SemismoothNewtonResult& again) {
    ++attempts;
    if (again.status == SolveStatus::Solved) return;
    iterations += again.total_iterations;
    fevals += again.function_evaluations;
    jevals += again.jacobian_evaluations;
    seconds += again.seconds;
  };
  for (auto* other : {&penalized_, &monotone_}) {
    if (!*other) continue;
    SemismoothNewtonResult again = (*other)->solve(z0);
    count(again);
    if (again.status == SolveStatus::Solved)
      return success(std::move(again), " (after a restart with other settings)");
  }
  if (bounded_ && r.z.size() == z0.size() && r.natural_residual <= settings_.near_miss_residual) {
    if (!smoothing_) {
      SemismoothNewtonSettings s = with(settings_, false, 0);
      s.smoothing = SmoothingPhase::On;
      smoothing_.emplace(problem_, s);
      smoothing_->set_deadline(deadline);
    }
    SemismoothNewtonResult again = smoothing_->solve(r.z);
    count(again);
    if (again.status == SolveStatus::Solved)
      return success(std::move(again), " (after a smoothing restart from a near miss)");
  }
  if (settings_.proximal_stages > 0) {
    if (!proximal_) {
      proximal_ = std::make_unique<ProximalPerturbationSolver>(problem_, with(settings_, false, 0));
      proximal_->set_deadline(deadline);
    }
    SemismoothNewtonResult again = proximal_->solve(z0);
    count(again);
    if (again.status == SolveStatus::Solved) return success(std::move(again), "");
  }
  r.attempts = attempts;
  r.total_iterations = iterations;
  r.function_evaluations = fevals;
  r.jacobian_evaluations = jevals;
  r.seconds = seconds;
  return r;
}

SemismoothNewtonResult solve_semismooth_newton(const Mcp& problem, const Eigen::VectorXd& z0,
                                               const SemismoothNewtonSettings& settings,
                                               const Deflation* deflation) {
  return SemismoothNewtonSolver(problem, settings).solve(z0, deflation);
}

SemismoothNewtonResult solve_semismooth_newton(const Mcp& problem, const Eigen::VectorXd& z0,
                                               const SemismoothNewtonSettings& settings) {
  return solve_semismooth_newton(problem, z0, settings, nullptr);
}

}  // namespace coordkit::solvers
