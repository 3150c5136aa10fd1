// The stage recursion for interval tests (classify/staged_intervals.hpp) against the definition:
// on random trajectory problems (states linked stage to stage by linear dynamics, stage-local
// and neighbouring Hessian entries, extra rows within a stage), its answer for every interval,
// asked in the sweep's order and in random order, equals the positive definiteness of the
// principal submatrix of H - tau I + C'C / delta (a dense Cholesky) and, where the margin is
// clear, of the reduced Hessian Z'(H - tau I)Z on the null space of the interval's rows.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <random>

#include "coordkit/classify/definiteness.hpp"
#include "coordkit/classify/staged_intervals.hpp"
#include "coordkit/classify/symmetric_matrices.hpp"

namespace cc = coordkit::classify;

namespace {

struct Problem {
  Eigen::MatrixXd H, C;
  cc::StageLayout layout;
};

// N stages; states at stages 2..N (3 each), controls at stages 1..N - 1 (2 each).
Problem random_problem(int N, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Problem p;
  p.layout.stages = N;
  std::vector<std::vector<int>> states(static_cast<size_t>(N) + 1),
      controls(static_cast<size_t>(N) + 1);
  auto add = [&](int stage, bool control) {
    const int v = static_cast<int>(p.layout.stage.size());
    p.layout.stage.push_back(stage);
    p.layout.control.push_back(control);
    (control ? controls : states)[static_cast<size_t>(stage)].push_back(v);
  };
  for (int k = 1; k <= N; ++k) {
    if (k > 1)
      for (int i = 0; i < 3; ++i) add(k, false);
    if (k < N)
      for (int i = 0; i < 2; ++i) add(k, true);
  }
  const auto n = static_cast<Eigen::Index>(p.layout.stage.size());
  p.H = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index v = 0; v < n; ++v)
    p.H(v, v) =
        p.layout.control[static_cast<size_t>(v)] ? 0.85 + 1.15 * u(rng) : 0.55 + 0.45 * u(rng);
  // Couplings within a stage and between neighbouring stages.
  for (Eigen::Index r = 0; r < n; ++r)
    for (Eigen::Index c = 0; c < r; ++c)
      if (std::abs(p.layout.stage[static_cast<size_t>(r)] -
                   p.layout.stage[static_cast<size_t>(c)]) <= 1 &&
          u(rng) > 0.6)
        p.H(r, c) = p.H(c, r) = 0.2 * u(rng);
  std::vector<Eigen::VectorXd> rows;
  // x_k = A x_{k-1} + B u_{k-1}, A = I + small (an integrator's: the regularised test is exact
  // only while the rows restricted to an interval stay far from dependent).
  for (int k = 2; k <= N; ++k)
    for (size_t i = 0; i < 3; ++i) {
      Eigen::VectorXd row = Eigen::VectorXd::Zero(n);
      row(states[static_cast<size_t>(k)][i]) = 1.0;
      for (size_t j = 0; j < states[static_cast<size_t>(k) - 1].size(); ++j)
        row(states[static_cast<size_t>(k) - 1][j]) = -(i == j ? 1.0 : 0.0) + 0.2 * u(rng);
      for (int j : controls[static_cast<size_t>(k) - 1]) row(j) = u(rng);
      rows.push_back(row);
    }
  for (int k = 1; k <= N; ++k)  // an active constraint within a stage, now and then
    if (u(rng) > 0.5 && !controls[static_cast<size_t>(k)].empty()) {
      Eigen::VectorXd row = Eigen::VectorXd::Zero(n);
      for (int j : controls[static_cast<size_t>(k)]) row(j) = u(rng);
      for (int j : states[static_cast<size_t>(k)]) row(j) = u(rng);
      rows.push_back(row);
    }
  p.C.resize(static_cast<Eigen::Index>(rows.size()), n);
  for (size_t r = 0; r < rows.size(); ++r) p.C.row(static_cast<Eigen::Index>(r)) = rows[r];
  return p;
}

std::vector<int> kept(const Problem& p, int s, int e) {
  std::vector<int> keep;
  for (size_t v = 0; v < p.layout.stage.size(); ++v)
    if (!p.layout.control[v] || (p.layout.stage[v] >= s && p.layout.stage[v] <= e))
      keep.push_back(static_cast<int>(v));
  return keep;
}

bool reference_cholesky(const Problem& p, double tau, double delta, int s, int e) {
  Eigen::MatrixXd M = p.H - tau * Eigen::MatrixXd::Identity(p.H.rows(), p.H.cols());
  for (Eigen::Index r = 0; r < p.C.rows(); ++r)
    M += p.C.row(r).transpose() * p.C.row(r) / (p.C.row(r).squaredNorm() * delta);
  const auto keep = kept(p, s, e);
  Eigen::MatrixXd Ms(keep.size(), keep.size());
  for (size_t i = 0; i < keep.size(); ++i)
    for (size_t j = 0; j < keep.size(); ++j)
      Ms(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = M(keep[i], keep[j]);
  return cc::cholesky_succeeds(Ms);
}

// The smallest eigenvalue of H - tau I on the null space of the interval's rows.
double reduced_min_eigenvalue(const Problem& p, double tau, int s, int e) {
  const auto keep = kept(p, s, e);
  const auto k = static_cast<Eigen::Index>(keep.size());
  Eigen::MatrixXd Hs(k, k), Cs(p.C.rows(), k);
  for (Eigen::Index i = 0; i < k; ++i) {
    Cs.col(i) = p.C.col(keep[static_cast<size_t>(i)]);
    for (Eigen::Index j = 0; j < k; ++j)
      Hs(i, j) = p.H(keep[static_cast<size_t>(i)], keep[static_cast<size_t>(j)]);
  }
  const Eigen::MatrixXd Z = cc::null_space_basis(Cs);
  if (Z.cols() == 0) return std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd R = Z.transpose() * Hs * Z;
  return cc::symmetric_eigenvalues(0.5 * (R + R.transpose()))(0) - tau;
}

}  // namespace

TEST(StagedIntervals, EveryIntervalAsTheDefinitionInAnyOrder) {
  std::mt19937 rng(11);
  int passed = 0, failed = 0, eigen_checked = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const int N = 6 + trial;
    const Problem p = random_problem(N, rng);
    const double tau = 1e-3, delta = 1e-8;
    const auto H = Eigen::SparseMatrix<double>(p.H.sparseView());
    const auto C = Eigen::SparseMatrix<double>(p.C.sparseView());
    auto test = cc::StagedIntervalTest::build(H, {&C}, tau, delta, p.layout);
    ASSERT_TRUE(test.has_value());
    std::vector<std::pair<int, int>> intervals;
    for (int s = 1; s < N; ++s)
      for (int e = s; e < N; ++e) intervals.emplace_back(s, e);
    std::vector<std::pair<int, int>> shuffled = intervals;
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    for (const auto& order : {intervals, shuffled})
      for (const auto& [s, e] : order) {
        const bool expected = reference_cholesky(p, tau, delta, s, e);
        EXPECT_EQ(test->positive_definite(s, e), expected)
            << "N " << N << " [" << s << ", " << e << "]";
        (expected ? passed : failed) += 1;
        const double m = reduced_min_eigenvalue(p, tau, s, e);
        if (std::abs(m) > 1e-4) {
          ++eigen_checked;
          EXPECT_EQ(expected, m > 0) << "N " << N << " [" << s << ", " << e << "] m " << m;
        }
      }
    // The sweep's order: a window whose ends never move left.
    auto sweep = cc::StagedIntervalTest::build(H, {&C}, tau, delta, p.layout);
    int e = 0;
    for (int s = 1; s < N; ++s) {
      e = std::max(e, s - 1);
      while (e + 1 < N) {
        const bool expected = reference_cholesky(p, tau, delta, s, e + 1);
        ASSERT_EQ(sweep->positive_definite(s, e + 1), expected)
            << "N " << N << " [" << s << ", " << e + 1 << "]";
        if (!expected) break;
        ++e;
      }
    }
  }
  // The problems exercise both answers, and the eigenvalue check is not vacuous.
  EXPECT_GT(passed, 200);
  EXPECT_GT(failed, 200);
  EXPECT_GT(eigen_checked, 0.9 * (passed + failed));
}

TEST(StagedIntervals, RefusesEntriesAcrossMoreThanOneStage) {
  cc::StageLayout layout{3, {1, 2, 3}, {1, 0, 0}};
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(3, 3);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(1, 3);
  C(0, 0) = 1;
  C(0, 1) = 1;
  const Eigen::SparseMatrix<double> Cs = C.sparseView();
  EXPECT_TRUE(cc::StagedIntervalTest::build(H.sparseView(), {&Cs}, 0, 1e-8, layout).has_value());
  H(0, 2) = H(2, 0) = 0.1;  // stage 1 with stage 3
  EXPECT_FALSE(cc::StagedIntervalTest::build(H.sparseView(), {&Cs}, 0, 1e-8, layout).has_value());
  H(0, 2) = H(2, 0) = 0;
  C(0, 2) = 1;  // a row over stages 1..3
  const Eigen::SparseMatrix<double> wide = C.sparseView();
  EXPECT_FALSE(cc::StagedIntervalTest::build(H.sparseView(), {&wide}, 0, 1e-8, layout).has_value());
}
