// The small numerical pieces of solvers/, classify/ and interval/ that the foundation provides.
#include <gtest/gtest.h>

#include <Eigen/SparseCore>
#include <random>

#include "coordkit/classify/definiteness.hpp"
#include "coordkit/interval/interval.hpp"
#include "coordkit/solvers/linear_solver.hpp"

namespace cs = coordkit::solvers;

namespace {
// A random sparse, diagonally dominant (so nonsingular) tridiagonal-plus-coupling matrix.
Eigen::SparseMatrix<double> random_matrix(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 4.0 + u(rng));
    if (i + 1 < n) t.emplace_back(i, i + 1, u(rng));
    if (i > 0) t.emplace_back(i, i - 1, u(rng));
    t.emplace_back(i, (i * 7 + 3) % n, 0.5 * u(rng));
  }
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  return A;
}
}  // namespace

TEST(LinearSolver, DenseAndKluSolveTheSameSystem) {
  const auto A = random_matrix(200, 3);
  const Eigen::VectorXd x_true = Eigen::VectorXd::LinSpaced(200, -1, 1);
  const Eigen::VectorXd b = A * x_true;
  for (auto kind : {cs::LinearSolverKind::DenseLu, cs::LinearSolverKind::Klu}) {
    SCOPED_TRACE(cs::to_string(kind));
    auto s = cs::make_linear_solver(kind);
    ASSERT_TRUE(s->factor(A)) << s->last_error();
    Eigen::VectorXd x;
    ASSERT_TRUE(s->solve(b, x));
    EXPECT_LT((x - x_true).lpNorm<Eigen::Infinity>(), 1e-12);
  }
}

TEST(LinearSolver, DenseStorageSolvesLikeSparseStorage) {
  // Both small (the plain LU loop) and above its limit (Eigen's blocked LU), and KLU through its
  // conversion, which keeps every entry so that a second call refactors on the same pattern.
  for (const int n : {20, 90}) {
    const Eigen::SparseMatrix<double> A = random_matrix(n, 5);
    const Eigen::MatrixXd Ad(A);
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -2, 3);
    for (auto kind : {cs::LinearSolverKind::DenseLu, cs::LinearSolverKind::Klu}) {
      SCOPED_TRACE(std::string(cs::to_string(kind)) + " n = " + std::to_string(n));
      auto sparse = cs::make_linear_solver(kind), dense = cs::make_linear_solver(kind);
      Eigen::VectorXd xs, xd;
      ASSERT_TRUE(sparse->factor(A) && sparse->solve(b, xs));
      for (int k = 0; k < 2; ++k) ASSERT_TRUE(dense->factor(Ad) && dense->solve(b, xd));
      EXPECT_LT((Ad * xd - b).lpNorm<Eigen::Infinity>(), 1e-12);
      EXPECT_LT((xd - xs).lpNorm<Eigen::Infinity>(), 1e-12);
      if (kind == cs::LinearSolverKind::Klu) {
        EXPECT_EQ(dense->stats().symbolic_analyses, 1);
      }
    }
  }
}

TEST(LinearSolver, SmallDenseLuAgreesWithEigenAtEveryPaddedSize) {
  // The small loop pads the rows to a multiple of 8 (up to 64); every order up to the limit and
  // one above it (Eigen's blocked LU), with rows permuted so that partial pivoting must swap.
  for (int n = 1; n <= 65; ++n) {
    SCOPED_TRACE("n = " + std::to_string(n));
    Eigen::MatrixXd A = Eigen::MatrixXd(random_matrix(n, 3)) + Eigen::MatrixXd::Identity(n, n);
    A.row(0).swap(A.row(n - 1));
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1, 2);
    const Eigen::VectorXd expected = Eigen::PartialPivLU<Eigen::MatrixXd>(A).solve(b);
    auto lu = cs::make_linear_solver(cs::LinearSolverKind::DenseLu);
    Eigen::VectorXd x;
    ASSERT_TRUE(lu->factor(A) && lu->solve(b, x)) << lu->last_error();
    EXPECT_LT((x - expected).lpNorm<Eigen::Infinity>(),
              1e-12 * std::max(1.0, expected.lpNorm<Eigen::Infinity>()));
    EXPECT_LT((A * x - b).lpNorm<Eigen::Infinity>(), 1e-12);
  }
}

TEST(LinearSolver, KluAnalysesOnceAndRefactorsWithTheSamePattern) {
  auto s = cs::make_linear_solver(cs::LinearSolverKind::Klu);
  auto A = random_matrix(500, 1);
  for (int k = 0; k < 4; ++k) {
    for (int e = 0; e < A.nonZeros(); ++e) A.valuePtr()[e] *= 1.01;  // new values, same pattern
    ASSERT_TRUE(s->factor(A)) << s->last_error();
    const Eigen::VectorXd b = Eigen::VectorXd::Ones(500);
    Eigen::VectorXd x;
    ASSERT_TRUE(s->solve(b, x));
    EXPECT_LT((A * x - b).lpNorm<Eigen::Infinity>(), 1e-12);
  }
  EXPECT_EQ(s->stats().symbolic_analyses, 1);
  EXPECT_EQ(s->stats().fresh_factorizations, 1);
  EXPECT_EQ(s->stats().refactorizations, 3);
}

TEST(LinearSolver, SingularMatrixIsReportedNotCrashed) {
  Eigen::SparseMatrix<double> A(3, 3);
  A.insert(0, 0) = 1.0;
  A.insert(1, 1) = 1.0;
  A.insert(2, 1) = 1.0;  // column 2 empty: singular
  A.makeCompressed();
  for (auto kind : {cs::LinearSolverKind::DenseLu, cs::LinearSolverKind::Klu}) {
    auto s = cs::make_linear_solver(kind);
    EXPECT_FALSE(s->factor(A));
    EXPECT_NE(s->last_error().find("singular"), std::string::npos) << s->last_error();
  }
}

TEST(Definiteness, RemarkExampleIsPositiveOnPairsButNotOnAllStages) {
  // The paper's Remark: Q = (1/5)[5I, -2J; -2J, 5I] with three stages per agent; variables
  // (x1, x2, x3, y1, y2, y3). Coordinated on S means PD on the x_S, y_S block.
  Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(6, 6);
  Q.topRightCorner(3, 3).setConstant(-0.4);
  Q.bottomLeftCorner(3, 3).setConstant(-0.4);
  using coordkit::classify::definiteness_on;
  EXPECT_TRUE(definiteness_on(Q, {0, 1, 3, 4}).positive_definite);  // S = {1, 2}
  EXPECT_TRUE(definiteness_on(Q, {1, 2, 4, 5}).positive_definite);  // S = {2, 3}
  const auto all = definiteness_on(Q, {0, 1, 2, 3, 4, 5});          // S = {1, 2, 3}
  EXPECT_FALSE(all.positive_definite);
  EXPECT_NEAR(all.min_eigenvalue, 1.0 - 1.2, 1e-12);  // 1 - 0.4 * 3
  EXPECT_NEAR(definiteness_on(Q, {0, 1, 3, 4}).min_eigenvalue, 1.0 - 0.8, 1e-12);
}

TEST(Definiteness, NullSpaceBasisIsOrthonormalAndAnnihilated) {
  Eigen::MatrixXd A(2, 5);
  A << 1, 2, 0, 0, 1, 0, 1, 1, 0, 0;
  const Eigen::MatrixXd Z = coordkit::classify::null_space_basis(A);
  ASSERT_EQ(Z.cols(), 3);
  EXPECT_LT((A * Z).norm(), 1e-12);
  EXPECT_LT((Z.transpose() * Z - Eigen::MatrixXd::Identity(3, 3)).norm(), 1e-12);
  // H indefinite overall but positive on the null space of its negative direction.
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(2, 2);
  H(1, 1) = -1;
  Eigen::MatrixXd B(1, 2);
  B << 0, 1;
  EXPECT_TRUE(coordkit::classify::definiteness_on_basis(H, coordkit::classify::null_space_basis(B))
                  .positive_definite);
}

TEST(Intervals, ContiguousFamilyHasEveryIntervalOnce) {
  const auto I = coordkit::interval::contiguous_intervals(6);
  ASSERT_EQ(I.size(), 21u);
  EXPECT_EQ(I.front(), (coordkit::interval::Interval{1, 1}));
  EXPECT_EQ(I.back(), (coordkit::interval::Interval{6, 6}));
  EXPECT_EQ(I[5].to_string(), "[1, 6]");
  EXPECT_TRUE(I[5].contains(coordkit::interval::Interval{4, 5}));
  EXPECT_FALSE((coordkit::interval::Interval{4, 5}).contains(6));
  EXPECT_THROW(coordkit::interval::contiguous_intervals(0), std::invalid_argument);
}
