#include "coordkit/solvers/solution_set.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <vector>

#include "coordkit/solvers/linear_solver.hpp"

namespace coordkit::solvers {

int local_dimension(const Mcp& mcp, const Eigen::VectorXd& z) {
  const int n = mcp.dimension();
  Eigen::VectorXd F;
  mcp.evaluate(z, F);
  Eigen::SparseMatrix<double> J = mcp.jacobian_pattern();
  mcp.jacobian(z, J);
  const double scale = std::max(1.0, F.size() ? F.lpNorm<Eigen::Infinity>() : 0.0);
  std::vector<int> movable;
  for (int i = 0; i < n; ++i) {
    const double gap = 1e-9 * std::max(1.0, std::abs(z(i)));
    const bool at_bound = z(i) - mcp.lower()(i) <= gap || mcp.upper()(i) - z(i) <= gap;
    // On a bound with F_i != 0 the bound holds z_i; otherwise z_i may move with F_i = 0.
    if (!at_bound || std::abs(F(i)) <= 1e-8 * scale) movable.push_back(i);
  }
  if (movable.empty()) return 0;
  // J on the movable rows and columns, sparse. A nonsingular one (the common case: KLU factors it
  // with a pivot ratio above 1e-14) means an isolated solution by the inverse function theorem,
  // at the cost of a sparse factorisation; a singular one goes to the rank-revealing test.
  std::vector<int> position(static_cast<size_t>(n), -1);
  for (size_t k = 0; k < movable.size(); ++k)
    position[static_cast<size_t>(movable[k])] = static_cast<int>(k);
  std::vector<Eigen::Triplet<double>> entries;
  for (int c = 0; c < J.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(J, c); it; ++it) {
      const int pr = position[static_cast<size_t>(it.row())], pc = position[static_cast<size_t>(c)];
      if (pr < 0 || pc < 0 || it.value() == 0) continue;
      entries.emplace_back(pr, pc, it.value());
    }
  const auto m = static_cast<Eigen::Index>(movable.size());
  Eigen::SparseMatrix<double> S(m, m);
  S.setFromTriplets(entries.begin(), entries.end());
  S.makeCompressed();
  if (!entries.empty() && make_linear_solver(LinearSolverKind::Klu)->factor(S)) return 0;
  if (n > kLocalDimensionLimit) return -1;
  const Eigen::MatrixXd R(S);
  // The kernel of R to first order (rank-revealing LU, pivots below 1e-8 of the largest are
  // zero); a kernel direction counts when a step of 1e-3 along it (either way) stays a solution
  // to 100 times the residual at z: F = (z - 1)^2 has a singular but isolated root at 1.
  Eigen::FullPivLU<Eigen::MatrixXd> lu(R);
  lu.setThreshold(1e-8);
  if (lu.rank() == R.cols()) return 0;
  const Eigen::MatrixXd kernel = lu.kernel();
  Eigen::VectorXd r;
  natural_residual(z, F, mcp.lower(), mcp.upper(), r);
  const double base = std::max(1e-10, r.size() ? r.lpNorm<Eigen::Infinity>() : 0.0);
  const double h = 1e-3 * std::max(1.0, z.lpNorm<Eigen::Infinity>());
  int dimension = 0;
  Eigen::VectorXd Fp;
  for (Eigen::Index k = 0; k < kernel.cols(); ++k) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(n);
    for (size_t c = 0; c < movable.size(); ++c)
      v(movable[c]) = kernel(static_cast<Eigen::Index>(c), k);
    if (v.lpNorm<Eigen::Infinity>() == 0) continue;
    v /= v.lpNorm<Eigen::Infinity>();
    for (const double sign : {1.0, -1.0}) {
      const Eigen::VectorXd p = (z + sign * h * v).cwiseMax(mcp.lower()).cwiseMin(mcp.upper());
      if ((p - z).lpNorm<Eigen::Infinity>() < 0.5 * h) continue;  // the box stops this way
      mcp.evaluate(p, Fp);
      natural_residual(p, Fp, mcp.lower(), mcp.upper(), r);
      if (r.lpNorm<Eigen::Infinity>() <= 100 * base) {
        ++dimension;
        break;
      }
    }
  }
  return dimension;
}

bool joined_by_solutions(const Mcp& mcp, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                         double tolerance) {
  Eigen::VectorXd F, r;
  for (const double t : {0.25, 0.5, 0.75}) {
    const Eigen::VectorXd z = (1 - t) * a + t * b;
    mcp.evaluate(z, F);
    natural_residual(z, F, mcp.lower(), mcp.upper(), r);
    if (!(r.size() == 0 || r.lpNorm<Eigen::Infinity>() <= tolerance)) return false;
  }
  return true;
}

SolutionSets solution_sets(const Mcp& mcp, const std::vector<Eigen::VectorXd>& points,
                           double tolerance, std::vector<int> local_dimensions) {
  const size_t n = points.size();
  SolutionSets out;
  if (local_dimensions.size() == n) {
    out.local_dimension = std::move(local_dimensions);
  } else {
    out.local_dimension.resize(n);
    for (size_t k = 0; k < n; ++k) out.local_dimension[k] = local_dimension(mcp, points[k]);
  }
  std::vector<int> set_of(n), set_dimension(n);
  for (size_t k = 0; k < n; ++k) {
    const int d = out.local_dimension[k];
    set_of[k] = static_cast<int>(k);
    set_dimension[k] = d;
    for (size_t j = 0; j < k; ++j)
      if (set_of[j] == static_cast<int>(j) && (set_dimension[j] > 0 || d > 0) &&
          joined_by_solutions(mcp, points[j], points[k], tolerance)) {
        set_of[k] = static_cast<int>(j);
        set_dimension[j] = std::max(set_dimension[j], d);
        break;
      }
  }
  for (size_t k = 0; k < n; ++k) {
    if (set_dimension[k] <= 0 || set_of[k] != static_cast<int>(k)) continue;
    SolutionSets::Set set{set_dimension[k], {}};
    for (size_t j = 0; j < n; ++j)
      if (set_of[j] == static_cast<int>(k)) set.members.push_back(static_cast<int>(j));
    out.sets.push_back(std::move(set));
  }
  return out;
}

}  // namespace coordkit::solvers
