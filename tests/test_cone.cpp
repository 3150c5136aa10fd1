// Positive definiteness on critical cones (classify/cone.hpp): the exact decision of degenerate
// cones against brute-force sampling and against an independent face enumeration, the dense and
// sparse routes against each other, and hand-built games with known answers.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>

#include "coordkit/classify/cone.hpp"
#include "coordkit/classify/definiteness.hpp"
#include "coordkit/classify/null_space.hpp"
#include "coordkit/classify/spectral_radius.hpp"
#include "coordkit/classify/symmetric_matrices.hpp"
#include "coordkit/interval/analysis.hpp"
#include "coordkit/problems/compiled_game.hpp"
#include "coordkit/problems/parse.hpp"

namespace cc = coordkit::classify;
namespace ci = coordkit::interval;
namespace cp = coordkit::problems;

namespace {

cc::SparseMatrix sparse(const Eigen::MatrixXd& M) { return M.sparseView(0.0, 0.0); }

cc::Cone cone_of(const Eigen::MatrixXd& H, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  return {sparse(H), sparse(A), sparse(B)};
}

Eigen::MatrixXd random_symmetric(std::mt19937_64& rng, int n, double low, double high) {
  std::normal_distribution<double> N;
  std::uniform_real_distribution<double> U(low, high);
  Eigen::MatrixXd G(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) G(i, j) = N(rng);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(G).householderQ();
  Eigen::VectorXd lambda(n);
  for (int i = 0; i < n; ++i) lambda(i) = U(rng);
  return Q * lambda.asDiagonal() * Q.transpose();
}

Eigen::MatrixXd random_rows(std::mt19937_64& rng, int m, int n) {
  std::normal_distribution<double> N;
  Eigen::MatrixXd A(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = N(rng);
  return A;
}

// An orthonormal basis of the face subspace null([A; B_J]), J the rows of B in `mask`.
Eigen::MatrixXd face_basis(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, std::uint32_t mask) {
  Eigen::MatrixXd C(A.rows() + __builtin_popcount(mask), A.cols());
  C.topRows(A.rows()) = A;
  int r = static_cast<int>(A.rows());
  for (int i = 0; i < static_cast<int>(B.rows()); ++i)
    if ((mask >> i) & 1u) C.row(r++) = B.row(i);
  return cc::null_space_basis(C);
}

// The smallest d'Hd / |d|^2 over random points of the cone {A d = 0, B d >= 0}: points of the
// subspace null([A; B_J]) for random subsets J of B's rows, kept when the other rows are >= 0
// (the minimiser lies in the relative interior of some face, so every face is sampled).
double sampled_minimum(const Eigen::MatrixXd& H, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                       std::mt19937_64& rng, int samples) {
  std::normal_distribution<double> N;
  const auto w = static_cast<int>(B.rows());
  double best = std::numeric_limits<double>::infinity();
  for (std::uint32_t mask = 0; mask < (1u << w); ++mask) {
    const Eigen::MatrixXd Z = face_basis(A, B, mask);
    if (Z.cols() == 0) continue;
    for (int k = 0; k < samples; ++k) {
      Eigen::VectorXd y(Z.cols());
      for (Eigen::Index i = 0; i < y.size(); ++i) y(i) = N(rng);
      const Eigen::VectorXd d = Z * y;
      if (((B * d).array() < -1e-12).any()) continue;
      best = std::min(best, d.dot(H * d) / d.squaredNorm());
    }
  }
  return best;
}

// An independent exact answer: the minimum of the Rayleigh quotient on the cone is the smallest
// eigenvalue of H on some face subspace null([A; B_J]) whose eigenvector satisfies B d >= 0.
double face_minimum(const Eigen::MatrixXd& H, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const auto w = static_cast<int>(B.rows());
  double best = std::numeric_limits<double>::infinity();
  for (std::uint32_t mask = 0; mask < (1u << w); ++mask) {
    const Eigen::MatrixXd Z = face_basis(A, B, mask);
    if (Z.cols() == 0) continue;
    const cc::SymmetricEigen eig = cc::symmetric_eigen(Z.transpose() * H * Z);
    const Eigen::VectorXd d = Z * eig.vectors.col(0);
    for (double sign : {1.0, -1.0})
      if (((sign * B * d).array() >= -1e-10).all()) best = std::min(best, eig.values(0));
  }
  return best;
}

}  // namespace

TEST(Copositivity, KnownMatrices) {
  Eigen::Matrix2d S;
  S << 1, 2, 2, 1;  // indefinite, but v'Sv > 0 on the orthant
  EXPECT_TRUE(cc::strictly_copositive(S));
  S << 1, -1, -1, 1;  // v = (1, 1) gives 0: copositive, not strictly
  EXPECT_FALSE(cc::strictly_copositive(S));
  S << 1, -2, -2, 1;  // (1, 1) gives -2
  EXPECT_FALSE(cc::strictly_copositive(S));
  S << -1, 5, 5, 2;  // e1 gives -1
  EXPECT_FALSE(cc::strictly_copositive(S));
  Eigen::Matrix3d P;  // positive entries: strictly copositive although indefinite
  P << 1, 3, 3, 3, 1, 3, 3, 3, 1;
  EXPECT_TRUE(cc::strictly_copositive(P));
}

TEST(Cone, ExactDecisionAgreesWithSamplingAndFaceEnumeration) {
  std::mt19937_64 rng(2026);
  std::uniform_int_distribution<int> dim(2, 6), rows(0, 2), weak(1, 4);
  int decided_by_copositivity = 0, positive = 0, negative = 0, found_negative = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = dim(rng), ma = std::min(rows(rng), n - 1), w = weak(rng);
    const Eigen::MatrixXd H = random_symmetric(rng, n, -1.0, 2.0);
    const Eigen::MatrixXd A = random_rows(rng, ma, n), B = random_rows(rng, w, n);
    const double truth = face_minimum(H, A, B);
    if (std::abs(truth) < 1e-3) continue;  // too close to call for sampling
    for (const auto route : {cc::ConeRoute::Dense, cc::ConeRoute::Sparse}) {
      cc::ConeSettings s;
      s.route = route;
      const auto d = cc::decide_on_cone(cone_of(H, A, B), 1e-9, s);
      ASSERT_NE(d.answer, cc::ConeAnswer::Inconclusive)
          << cc::to_string(route) << " route, trial " << trial << ": " << d.reason;
      EXPECT_EQ(d.positive_definite(), truth > 0) << "trial " << trial << " minimum " << truth;
      if (route == cc::ConeRoute::Dense && d.necessary.positive_definite &&
          !d.sufficient.positive_definite)
        ++decided_by_copositivity;
    }
    const double sampled = sampled_minimum(H, A, B, rng, 1000);
    EXPECT_GE(sampled, truth - 1e-9) << "a sample of the cone below the exact minimum";
    if (truth > 0) {
      ++positive;
      EXPECT_GT(sampled, 0.0) << "a negative direction in a cone decided positive definite";
    } else {
      ++negative;
      found_negative += sampled < 0.0;  // a thin negative wedge can escape the samples
    }
  }
  EXPECT_GE(found_negative, 0.9 * negative);
  std::printf("%d positive definite, %d not (%d found by sampling), %d decided by copositivity\n",
              positive, negative, found_negative, decided_by_copositivity);
  // The instances exercise both answers and the exact (copositivity) step itself.
  EXPECT_GT(positive, 30);
  EXPECT_GT(negative, 30);
  EXPECT_GT(decided_by_copositivity, 10);
}

TEST(Cone, DenseAndSparseRoutesAgreeOnLargerRandomCones) {
  std::mt19937_64 rng(7);
  int agree = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 60, ma = 10 + trial % 20, w = trial % 4;
    // Banded H (a chain of stages) with some negative curvature, sparse constraint rows.
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    std::normal_distribution<double> N;
    for (int i = 0; i < n; ++i) {
      H(i, i) = 1.0 + 0.5 * N(rng) - (i % 7 == 0 ? 2.0 : 0.0);
      for (int j = i + 1; j < std::min(n, i + 3); ++j) H(i, j) = H(j, i) = 0.3 * N(rng);
    }
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(ma, n), B = Eigen::MatrixXd::Zero(w, n);
    for (int r = 0; r < ma; ++r)
      for (int k = 0; k < 3; ++k) A(r, (5 * r + 3 * k) % n) = N(rng);
    for (int r = 0; r < w; ++r)
      for (int k = 0; k < 4; ++k) B(r, (11 * r + 7 * k + 1) % n) = N(rng);
    cc::ConeSettings dense, sparse_route;
    dense.route = cc::ConeRoute::Dense;
    sparse_route.route = cc::ConeRoute::Sparse;
    const auto cone = cone_of(H, A, B);
    const auto a = cc::decide_on_cone(cone, 1e-8, dense),
               b = cc::decide_on_cone(cone, 1e-8, sparse_route);
    EXPECT_EQ(a.route, cc::ConeRoute::Dense);
    EXPECT_EQ(b.route, cc::ConeRoute::Sparse);
    EXPECT_TRUE(std::isnan(b.sufficient.min_eigenvalue));
    EXPECT_EQ(a.answer, b.answer) << "trial " << trial << ": dense min eigenvalue "
                                  << a.sufficient.min_eigenvalue;
    EXPECT_EQ(a.necessary.positive_definite, b.necessary.positive_definite) << "trial " << trial;
    EXPECT_EQ(a.sufficient.positive_definite, b.sufficient.positive_definite) << "trial " << trial;
    agree += a.answer == b.answer;
  }
  EXPECT_EQ(agree, 40);
}

TEST(Cone, SparseRouteSurvivesDependentConstraintRows) {
  // The same row twice and a zero row: the regularised inertia does not need full row rank.
  Eigen::MatrixXd H(3, 3), A(3, 3);
  H << 1, 0, 0, 0, 1, 0, 0, 0, -1;
  A << 0, 0, 1, 0, 0, 1, 0, 0, 0;
  cc::ConeSettings s;
  s.route = cc::ConeRoute::Sparse;
  EXPECT_TRUE(
      cc::decide_on_cone(cone_of(H, A, Eigen::MatrixXd(0, 3)), 1e-9, s).positive_definite());
  A.row(0) << 1, 0, 0;  // now the negative direction e3 is free
  A.row(1) << 1, 0, 0;
  EXPECT_EQ(cc::decide_on_cone(cone_of(H, A, Eigen::MatrixXd(0, 3)), 1e-9, s).answer,
            cc::ConeAnswer::NotPositiveDefinite);
}

TEST(Cone, ManyWeakConstraintsAreInconclusiveWithBothBounds) {
  // 3 weakly active rows beyond max_weak = 2: the subspace tests disagree, nothing exact.
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(3, 3);
  H(2, 2) = -1;
  Eigen::MatrixXd B = Eigen::MatrixXd::Identity(3, 3);
  cc::ConeSettings s;
  s.max_weak = 2;
  const auto d = cc::decide_on_cone(cone_of(H, Eigen::MatrixXd(0, 3), B), 1e-9, s);
  EXPECT_EQ(d.answer, cc::ConeAnswer::Inconclusive);
  EXPECT_TRUE(d.necessary.positive_definite);
  EXPECT_FALSE(d.sufficient.positive_definite);
  EXPECT_NE(d.reason.find("3 weakly active"), std::string::npos) << d.reason;
  s.max_weak = 12;  // decided: e3 is in the orthant with curvature -1
  EXPECT_EQ(cc::decide_on_cone(cone_of(H, Eigen::MatrixXd(0, 3), B), 1e-9, s).answer,
            cc::ConeAnswer::NotPositiveDefinite);
}

TEST(CriticalCone, DegenerateConstraintWhereTheSubspaceOfActiveConstraintsMisleads) {
  // f = x^2 - y^2 with y >= 0 at the origin: the constraint is active with multiplier 0. On the
  // subspace where every active constraint holds with equality (d_y = 0) the Hessian is +2, but
  // the critical cone {d_y >= 0} contains (0, 1) with curvature -2: not a local minimum.
  cp::Game g;
  g.add_agent("a").add_control("x").add_control("y");
  g.add_team_term(cp::parse_expression("a.x^2 - a.y^2"));
  g.add_constraint("floor", cp::parse_comparison("a.y >= 0"));
  const auto cg = cp::compile(g);
  const Eigen::Vector3d z(0, 0, 0);
  ci::AnalysisSettings s;
  const auto c = ci::classify_solution(cg, z, s);
  EXPECT_EQ(c.active.weakly_active.size(), 1u);
  EXPECT_TRUE(c.exact);
  EXPECT_EQ(c.verdict.solution_class, cc::SolutionClass::Rejected);
  // The two subspace tests, from the same cone: the necessary side says yes.
  cc::Cone cone{sparse(Eigen::Vector2d(2, -2).asDiagonal().toDenseMatrix()), cc::SparseMatrix(0, 2),
                sparse(Eigen::RowVector2d(0, 1))};
  const auto d = cc::decide_on_cone(cone, 1e-9);
  EXPECT_TRUE(d.necessary.positive_definite);
  EXPECT_NEAR(d.necessary.min_eigenvalue, 2.0, 1e-12);
  EXPECT_EQ(d.answer, cc::ConeAnswer::NotPositiveDefinite);
}

TEST(CriticalCone, WeaklyActiveBoundsMakeAnIndefiniteHessianAMinimum) {
  // f = x^2/2 + 2xy + y^2/2 on x, y >= 0 at the origin: both bounds active with zero reduced
  // gradient; H is indefinite (eigenvalue -1 along (1, -1)) but d'Hd > 0 on the orthant, so the
  // origin is a strict local minimum: exactly decided, coordinated.
  cp::Game g;
  g.add_agent("a").add_control("x", {0.0, cp::kInf});
  g.add_agent("b").add_control("y", {0.0, cp::kInf});
  g.add_team_term(cp::parse_expression("a.x^2 / 2 + 2 * a.x * b.y + b.y^2 / 2"));
  const auto cg = cp::compile(g);
  const auto c = ci::classify_solution(cg, Eigen::Vector2d(0, 0), ci::AnalysisSettings{});
  EXPECT_TRUE(c.on_subspace);
  EXPECT_EQ(c.active.bounds_weak.size(), 2u);
  EXPECT_TRUE(c.exact);
  EXPECT_EQ(c.verdict.solution_class, cc::SolutionClass::Coordinated);
  EXPECT_NEAR(c.verdict.full.min_eigenvalue, -1.0, 1e-12);  // the sufficient side's evidence
}

TEST(Cone, TinyWeakGradientNeitherCrashesNorPassesWrongly) {
  // B = [3e-12, 0] on H = diag(-1, 1): e1 has curvature -1 and either sign of d1 is (up to
  // rounding) in the cone, so the answer is no on both routes (and no exception).
  Eigen::MatrixXd B(1, 2);
  B << 3e-12, 0;
  for (const auto route : {cc::ConeRoute::Dense, cc::ConeRoute::Sparse}) {
    cc::ConeSettings s;
    s.route = route;
    const auto d = cc::decide_on_cone(
        cone_of(Eigen::Vector2d(-1, 1).asDiagonal().toDenseMatrix(), Eigen::MatrixXd(0, 2), B),
        1e-9, s);
    EXPECT_EQ(d.answer, cc::ConeAnswer::NotPositiveDefinite) << cc::to_string(route);
  }
}

TEST(Cone, SparseRouteIsScaleInvariant) {
  // H = diag(-1e9, 1e4) with the constraint d1 = 0: positive definite on {d1 = 0}. With an
  // absolute delta the penalty 1/delta = 1e8 would lose against -1e9; scaled rows and a delta
  // relative to |H| decide it as the dense route does, also for a constraint row of size 1e-3.
  for (const double row : {1.0, 1e-3}) {
    Eigen::MatrixXd A(1, 2);
    A << row, 0;
    const auto cone =
        cone_of(Eigen::Vector2d(-1e9, 1e4).asDiagonal().toDenseMatrix(), A, Eigen::MatrixXd(0, 2));
    for (const auto route : {cc::ConeRoute::Dense, cc::ConeRoute::Sparse}) {
      cc::ConeSettings s;
      s.route = route;
      EXPECT_TRUE(cc::decide_on_cone(cone, 1e-8 * 1e9, s).positive_definite())
          << cc::to_string(route) << " row " << row;
    }
  }
}

TEST(CriticalCone, FixedVariableIsAnEqualityEvenWithZeroReducedGradient) {
  // x fixed at 1 (lower = upper) with dL/dx = 0 there: it cannot move either way, so the
  // negative curvature along x does not count; y has +2: coordinated.
  cp::Game g;
  g.add_agent("a").add_control("x", {1.0, 1.0}).add_control("y");
  g.add_team_term(cp::parse_expression("-(a.x - 1)^2 + a.y^2"));
  const auto cg = cp::compile(g);
  const auto c = ci::classify_solution(cg, Eigen::Vector2d(1, 0), ci::AnalysisSettings{});
  EXPECT_EQ(c.active.bounds_strong.size(), 1u);
  EXPECT_TRUE(c.active.bounds_weak.empty());
  EXPECT_EQ(c.verdict.solution_class, cc::SolutionClass::Coordinated);
}

// The condensed null space (singleton columns solved from their rows, the rest by QR) spans the
// same subspace as a QR of all rows, with an orthonormal basis: on a dynamics chain with active
// inequalities, with a dependent row, with a pivot too small to take, and on a dense matrix.
TEST(NullSpace, CondensedBasisSpansTheSameSubspaceAsTheQr) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> N;
  auto check = [](const Eigen::MatrixXd& A, const char* what,
                  const std::vector<char>& control = {}) {
    SCOPED_TRACE(what);
    SCOPED_TRACE(control.empty() ? "controls not given" : "controls given");
    const Eigen::SparseMatrix<double> S = A.sparseView();
    const Eigen::MatrixXd Zq = cc::null_space_basis(A);
    const Eigen::MatrixXd Zc = cc::condensed_null_space_basis(S, 1e-10, 0.1, control);
    ASSERT_EQ(Zc.cols(), Zq.cols());
    const Eigen::Index k = Zc.cols();
    EXPECT_LT((Zc.transpose() * Zc - Eigen::MatrixXd::Identity(k, k)).lpNorm<Eigen::Infinity>(),
              1e-12);
    if (A.rows()) {
      EXPECT_LT((A * Zc).lpNorm<Eigen::Infinity>(), 1e-12 * A.lpNorm<Eigen::Infinity>());
    }
    EXPECT_LT((Zc * Zc.transpose() - Zq * Zq.transpose()).lpNorm<Eigen::Infinity>(), 1e-10);
  };
  // Two agents, T = 6: states z[2..7] and controls u[1..6] each, z[t+1] - z[t] - u[t] = 0, and
  // two active inequalities coupling the agents' states.
  const int T = 6, per = 2 * T;  // variables per agent: u[1..T], z[2..T+1]
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * T + 2, 2 * per);
  for (int a = 0; a < 2; ++a)
    for (int t = 1; t <= T; ++t) {
      const int row = a * T + t - 1, u = a * per + t - 1, z_next = a * per + T + t - 1;
      A(row, z_next) = 1.0;
      if (t >= 2) A(row, z_next - 1) = -1.0;
      A(row, u) = -(1.0 + 0.1 * N(rng));
    }
  A(2 * T, T + 2) = 1.0;  // z_a[4] - z_b[4]
  A(2 * T, per + T + 2) = -1.0;
  A(2 * T + 1, 2 * T - 1) = 0.5;  // on both agents' last states
  A(2 * T + 1, per + 2 * T - 1) = 2.0;
  // The controls u: solved forward from them, every dynamics row gives its next state.
  std::vector<char> control(static_cast<size_t>(2 * per), 0);
  for (int a = 0; a < 2; ++a)
    for (int t = 1; t <= T; ++t) control[static_cast<size_t>(a * per + t - 1)] = 1;
  for (const auto& c : {std::vector<char>{}, control}) {
    check(A, "dynamics chain with active inequalities", c);
    Eigen::MatrixXd dependent(A.rows() + 1, A.cols());
    dependent << A, A.row(2 * T) + 2 * A.row(2 * T + 1);
    check(dependent, "a dependent row", c);
    Eigen::MatrixXd small = A;
    small(0, 0) = 1e-3;  // a.u[1], a singleton column, with too small a pivot in its row
    check(small, "a pivot below the threshold", c);
    Eigen::MatrixXd slow = A;
    slow(2, T + 2) = 1e-3;  // a.z[4] in its dynamics row: too small a pivot to solve forward
    check(slow, "a next state with too small a pivot", c);
    // A bound on a control (a row with one entry) and a row that mixes a control and a state,
    // a.u[2] + a.z[2] = 0 (a.z[2] follows a.u[1] forward): a control solved for from a row that
    // reads a state solved forward from controls could make a cycle.
    Eigen::MatrixXd mixed(A.rows() + 2, A.cols());
    mixed << A, Eigen::RowVectorXd::Zero(A.cols()), Eigen::RowVectorXd::Zero(A.cols());
    mixed(A.rows(), per + 3) = 1.0;  // b.u[4] = 0
    mixed(A.rows() + 1, 1) = 1.0;    // a.u[2]
    mixed(A.rows() + 1, T) = 1.0;    // + a.z[2]
    check(mixed, "a bound on a control and a row mixing a control and a state", c);
  }
  Eigen::MatrixXd dense(5, 9);
  for (int i = 0; i < dense.size(); ++i) dense(i) = N(rng);
  check(dense, "dense");
  check(Eigen::MatrixXd(0, 4), "no rows");
}

TEST(SpectralRadius, LanczosAgreesWithTheDenseEigensolver) {
  // Sparse symmetric matrices above the dense limit: indefinite banded ones whose largest
  // |eigenvalue| is at either end of the spectrum, and ones with a repeated extreme eigenvalue and
  // a large eigenspace (the Krylov space becomes invariant early).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const int n : {65, 120, 300}) {
    for (const double shift : {-3.0, 0.0, 3.0}) {
      std::vector<Eigen::Triplet<double>> t;
      for (int i = 0; i < n; ++i) {
        t.emplace_back(i, i, shift + u(rng));
        for (const int off : {1, 7})
          if (i + off < n) {
            const double v = u(rng);
            t.emplace_back(i, i + off, v);
            t.emplace_back(i + off, i, v);
          }
      }
      Eigen::SparseMatrix<double> H(n, n);
      H.setFromTriplets(t.begin(), t.end());
      const double exact = cc::symmetric_eigenvalues(Eigen::MatrixXd(H)).cwiseAbs().maxCoeff();
      EXPECT_NEAR(cc::spectral_radius(H), exact, 1e-11 * exact)
          << "n = " << n << " shift " << shift;
    }
    Eigen::SparseMatrix<double> D(n, n);  // diag(-5, 2, 2, ..., 2)
    for (int i = 0; i < n; ++i) D.insert(i, i) = i == 0 ? -5.0 : 2.0;
    EXPECT_NEAR(cc::spectral_radius(D), 5.0, 1e-12);
  }
  EXPECT_EQ(cc::spectral_radius(Eigen::SparseMatrix<double>(0, 0)), 0.0);
}
