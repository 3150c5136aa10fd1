#include "coordkit/solvers/infeasibility.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <vector>

namespace coordkit::solvers {

namespace {

// The violated rows: r_j = min(g_j, 0) for inequalities, h_j for equalities.
struct Violation {
  Eigen::VectorXd r;
  Eigen::SparseMatrix<double> J;  // d r / d x on the violated rows (the others are zero rows)
  double theta = 0.0;
};

class Descent {
 public:
  explicit Descent(const problems::CompiledGame& g)
      : g_(g),
        ws_(g.make_workspace()),
        n_(static_cast<int>(g.num_variables())),
        m_(static_cast<int>(g.num_constraints())),
        f_(g.num_objectives()),
        c_(g.num_constraints()),
        grad_(g.gradient_pattern().nnz()),
        jac_(g.jacobian_pattern().nnz()),
        lower_(n_),
        upper_(n_) {
    for (int i = 0; i < n_; ++i) {
      lower_(i) = g.variables()[static_cast<size_t>(i)].bounds.lower;
      upper_(i) = g.variables()[static_cast<size_t>(i)].bounds.upper;
    }
  }

  Eigen::VectorXd clamp(const Eigen::VectorXd& x) const {
    return x.cwiseMax(lower_).cwiseMin(upper_);
  }

  // theta and the residual at x; with `jacobian`, also d r / d x.
  bool evaluate(const Eigen::VectorXd& x, Violation& v, bool jacobian) {
    g_.evaluate(std::span<const double>(x.data(), static_cast<size_t>(n_)), f_, c_, ws_);
    v.r.resize(m_);
    for (int j = 0; j < m_; ++j) {
      const bool inequality =
          g_.constraints()[static_cast<size_t>(j)].kind == problems::ConstraintKind::Inequality;
      v.r(j) = inequality ? std::min(c_[static_cast<size_t>(j)], 0.0) : c_[static_cast<size_t>(j)];
    }
    if (!v.r.allFinite()) return false;
    v.theta = 0.5 * v.r.squaredNorm();
    if (!jacobian) return true;
    g_.first_derivatives(std::span<const double>(x.data(), static_cast<size_t>(n_)), grad_, jac_,
                         ws_);
    const auto& p = g_.jacobian_pattern();
    std::vector<Eigen::Triplet<double>> t;
    for (int j = 0; j < m_; ++j) {
      if (v.r(j) == 0.0) continue;
      for (int k = p.row_start[static_cast<size_t>(j)]; k < p.row_start[static_cast<size_t>(j) + 1];
           ++k)
        t.emplace_back(j, p.col[static_cast<size_t>(k)], jac_[static_cast<size_t>(k)]);
    }
    v.J.resize(m_, n_);
    v.J.setFromTriplets(t.begin(), t.end());
    return true;
  }

  const problems::CompiledGame& g_;
  problems::CompiledGame::Workspace ws_;
  int n_, m_;
  std::vector<double> f_, c_, grad_, jac_;
  Eigen::VectorXd lower_, upper_;
};

}  // namespace

InfeasibilityTest local_infeasibility(const problems::CompiledGame& game, const Eigen::VectorXd& x0,
                                      int max_iterations) {
  InfeasibilityTest out;
  if (game.num_constraints() == 0) return out;
  Descent d(game);
  Eigen::VectorXd x = d.clamp(x0.head(static_cast<Eigen::Index>(game.num_variables())));
  Violation v;
  if (!d.evaluate(x, v, true)) return out;
  double lambda = 1e-3;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  Eigen::VectorXd gradient = v.J.transpose() * v.r;
  // Within the violation that counts as feasible the answer is known: stop there (most failed
  // starts of feasible problems end near feasibility, and the descent is their only cost).
  auto feasible = [&] {
    return v.r.size() == 0 || v.r.lpNorm<Eigen::Infinity>() <= kInfeasibleViolation;
  };
  Eigen::SparseMatrix<double> identity(v.J.cols(), v.J.cols());
  identity.setIdentity();
  for (; out.iterations < max_iterations && !feasible(); ++out.iterations) {
    // Levenberg-Marquardt on the violated rows, projected Newton style: a variable at a bound
    // that the gradient pushes against is held there (its column dropped), the rest step freely
    // and are clamped into their bounds.
    Eigen::VectorXd free = Eigen::VectorXd::Ones(x.size());
    for (Eigen::Index i = 0; i < x.size(); ++i)
      if ((x(i) <= d.lower_(i) && gradient(i) > 0) || (x(i) >= d.upper_(i) && gradient(i) < 0))
        free(i) = 0.0;
    const Eigen::SparseMatrix<double> Jf = v.J * free.asDiagonal();
    const Eigen::SparseMatrix<double> A = Jf.transpose() * Jf;
    const Eigen::VectorXd rhs = Jf.transpose() * v.r;
    const double scale = std::max(1.0, A.diagonal().cwiseAbs().maxCoeff());
    ldlt.analyzePattern(A + identity);
    bool accepted = false;
    for (int tries = 0; tries < 8 && !accepted; ++tries, lambda *= 10) {
      ldlt.factorize(A + (lambda * scale) * identity);
      if (ldlt.info() != Eigen::Success) continue;
      const Eigen::VectorXd trial = d.clamp(x - ldlt.solve(rhs));
      Violation w;
      if (d.evaluate(trial, w, false) && w.theta < v.theta * (1 - 1e-12)) {
        x = trial;
        accepted = true;
      }
    }
    if (!accepted) break;
    lambda = std::max(1e-12, lambda / 100);
    d.evaluate(x, v, true);
    gradient = v.J.transpose() * v.r;
  }
  const Eigen::VectorXd projected = d.clamp(x - gradient) - x;
  out.max_violation = v.r.size() ? v.r.lpNorm<Eigen::Infinity>() : 0.0;
  const double jnorm = v.J.nonZeros()
                           ? Eigen::Map<const Eigen::VectorXd>(v.J.valuePtr(), v.J.nonZeros())
                                 .lpNorm<Eigen::Infinity>()
                           : 0.0;
  out.stationarity = projected.lpNorm<Eigen::Infinity>() /
                     std::max(1e-300, out.max_violation * std::max(1.0, jnorm));
  if (out.max_violation > 0.0) {
    Eigen::Index worst = 0;
    v.r.cwiseAbs().maxCoeff(&worst);
    out.worst = game.constraints()[static_cast<size_t>(worst)].label;
  }
  out.locally_infeasible = out.max_violation > kInfeasibleViolation && out.stationarity <= 1e-6;
  return out;
}

}  // namespace coordkit::solvers
