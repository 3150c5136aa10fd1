// The static separation game against hand-derived values (the paper's Fig. 1 discussion):
//   l(x, y) = tau (x^2 + y^2) + gamma exp(-s^2),  s = (x - y) / rho.
// With phi = gamma exp(-s^2) and A = phi (4 s^2 - 2) / rho^2:
//   grad l = (2 tau x - 2 phi s / rho, 2 tau y + 2 phi s / rho),
//   Hess l = [2 tau + A, -A; -A, 2 tau + A].
// At (c*, -c*), c*^2 = (rho^2 / 4) ln(2 gamma / (tau rho^2)), the gradient vanishes.
#include <gtest/gtest.h>

#include <cmath>

#include "coordkit/classify/definiteness.hpp"
#include "coordkit/problems/compiled_game.hpp"
#include "coordkit/problems/loader.hpp"
#include "test_support.hpp"

namespace cp = coordkit::problems;

namespace {
constexpr double tau = 0.5, gamma_ = 1.0, rho = 1.5;

struct Evaluated {
  double f;
  Eigen::Vector2d grad;
  Eigen::Matrix2d hess;
};

Evaluated evaluate(double x, double y) {
  static const cp::CompiledGame g =
      cp::compile(cp::load_game(coordkit::test::data_path("paper/static.yaml")));
  auto ws = g.make_workspace();
  std::vector<double> p{x, y}, f(1), c, gv(g.gradient_pattern().nnz()), jv,
      hv(g.hessian_pattern().nnz());
  g.evaluate(p, f, c, ws);
  g.first_derivatives(p, gv, jv, ws);
  g.lagrangian_hessian(0, p, {}, hv, ws);
  Evaluated e;
  e.f = f[0];
  e.grad = cp::to_dense(g.gradient_pattern(), gv).row(0).transpose();
  e.hess = cp::to_dense(g.hessian_pattern(), hv, true);
  return e;
}

Evaluated hand_derived(double x, double y) {
  const double s = (x - y) / rho, phi = gamma_ * std::exp(-s * s);
  const double A = phi * (4 * s * s - 2) / (rho * rho);
  Evaluated e;
  e.f = tau * (x * x + y * y) + phi;
  e.grad << 2 * tau * x - 2 * phi * s / rho, 2 * tau * y + 2 * phi * s / rho;
  e.hess << 2 * tau + A, -A, -A, 2 * tau + A;
  return e;
}
}  // namespace

TEST(StaticGame, OriginIsAStrictlyUncoordinatedNashPoint) {
  const Evaluated e = evaluate(0, 0), ref = hand_derived(0, 0);
  EXPECT_DOUBLE_EQ(e.f, 1.0);
  EXPECT_NEAR(e.grad.norm(), 0.0, 1e-15);
  EXPECT_NEAR((e.hess - ref.hess).norm(), 0.0, 1e-14);
  // 2 tau - 2 gamma / rho^2 = 1 - 8/9 on the diagonal: each agent's block is positive ...
  EXPECT_NEAR(e.hess(0, 0), 1.0 - 8.0 / 9.0, 1e-14);
  // ... but the full Hessian is indefinite: eigenvalues 1/9 -+ 8/9.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(e.hess);
  EXPECT_NEAR(eig.eigenvalues()(0), 1.0 / 9.0 - 8.0 / 9.0, 1e-14);
  EXPECT_NEAR(eig.eigenvalues()(1), 1.0 / 9.0 + 8.0 / 9.0, 1e-14);
}

TEST(StaticGame, OpposedPointsAreCoordinatedWithCostOfThePaper) {
  const double c = std::sqrt(rho * rho / 4 * std::log(2 * gamma_ / (tau * rho * rho)));
  const Evaluated e = evaluate(c, -c), ref = hand_derived(c, -c);
  EXPECT_NEAR(e.f, ref.f, 1e-15);
  EXPECT_NEAR(e.f, 0.886, 5e-4);  // the paper's rounded value
  EXPECT_NEAR(e.grad.norm(), 0.0, 1e-14);
  EXPECT_NEAR((e.hess - ref.hess).norm(), 0.0, 1e-14);
  const auto d = coordkit::classify::definiteness_on(e.hess, {0, 1});
  EXPECT_TRUE(d.positive_definite);
  EXPECT_NEAR(d.min_eigenvalue, 1.0, 1e-12);  // 2 tau; the other is 2 tau + 2A
}

TEST(StaticGame, GradientMatchesHandDerivationAwayFromSolutions) {
  for (auto [x, y] : {std::pair{0.3, -0.7}, {1.2, 0.4}, {-2.0, 1.5}}) {
    const Evaluated e = evaluate(x, y), ref = hand_derived(x, y);
    EXPECT_NEAR(e.f, ref.f, 1e-14);
    EXPECT_NEAR((e.grad - ref.grad).norm(), 0.0, 1e-14);
    EXPECT_NEAR((e.hess - ref.hess).norm(), 0.0, 1e-14);
  }
}
