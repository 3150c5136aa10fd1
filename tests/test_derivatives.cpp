// Exact derivatives of every problem file in data/ against central finite differences at seeded
// random points, and the two formulations of the paper's dynamic game against each other.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <map>

#include "coordkit/problems/compiled_game.hpp"
#include "coordkit/problems/loader.hpp"
#include "test_support.hpp"

namespace cp = coordkit::problems;
using coordkit::test::fd_tolerance;

namespace {

struct Derivatives {
  std::vector<double> f, c;
  Eigen::MatrixXd grad;  // objectives x variables
  Eigen::MatrixXd jac;   // constraints x variables
};

Derivatives at(const cp::CompiledGame& g, const std::vector<double>& x,
               cp::CompiledGame::Workspace& ws) {
  Derivatives d;
  d.f.resize(g.num_objectives());
  d.c.resize(g.num_constraints());
  g.evaluate(x, d.f, d.c, ws);
  std::vector<double> gv(g.gradient_pattern().nnz()), jv(g.jacobian_pattern().nnz());
  g.first_derivatives(x, gv, jv, ws);
  d.grad = cp::to_dense(g.gradient_pattern(), gv);
  d.jac = cp::to_dense(g.jacobian_pattern(), jv);
  return d;
}

// Gradient in x of sum_k w_k f_k - sum_j y_j c_j, from exact first derivatives.
Eigen::VectorXd weighted_gradient(const Derivatives& d, const Eigen::VectorXd& w,
                                  const Eigen::VectorXd& y) {
  Eigen::VectorXd g = d.grad.transpose() * w;
  if (d.jac.rows() > 0) g -= d.jac.transpose() * y;
  return g;
}

class DataFileDerivatives : public ::testing::TestWithParam<const char*> {};

}  // namespace

TEST_P(DataFileDerivatives, MatchFiniteDifferences) {
  const cp::CompiledGame g = cp::compile(cp::load_game(coordkit::test::data_path(GetParam())));
  auto ws = g.make_workspace();
  const size_t n = g.num_variables(), m = g.num_constraints(), K = g.num_objectives();
  const double h = 1e-5;
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto x = coordkit::test::random_point(n, seed);
    const auto yv = coordkit::test::random_point(m, seed + 100);
    const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(yv.data(), static_cast<long>(m));
    const Derivatives d = at(g, x, ws);
    // Gradients and Jacobian: column by column.
    for (size_t i = 0; i < n; ++i) {
      auto xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      const Derivatives dp = at(g, xp, ws), dm = at(g, xm, ws);
      for (size_t k = 0; k < K; ++k)
        ASSERT_NEAR(d.grad(static_cast<long>(k), static_cast<long>(i)),
                    (dp.f[k] - dm.f[k]) / (2 * h), fd_tolerance(h, std::abs(d.f[k])))
            << "objective " << k << " d/d" << g.variables()[i].label;
      for (size_t j = 0; j < m; ++j)
        ASSERT_NEAR(d.jac(static_cast<long>(j), static_cast<long>(i)),
                    (dp.c[j] - dm.c[j]) / (2 * h), fd_tolerance(h, std::abs(d.c[j])))
            << g.constraints()[j].label << " d/d" << g.variables()[i].label;
    }
    // Each agent's Lagrangian Hessian: differences of the exact Lagrangian gradient.
    for (int a = 0; a < static_cast<int>(g.num_agents()); ++a) {
      Eigen::VectorXd w = Eigen::VectorXd::Zero(static_cast<long>(K));
      w(g.objective_of(a)) = 1.0;
      Eigen::VectorXd ya = y;
      for (size_t j = 0; j < m; ++j)
        if (!g.in_lagrangian(a, static_cast<int>(j))) ya(static_cast<long>(j)) = 0.0;
      std::vector<double> hv(g.hessian_pattern().nnz());
      g.lagrangian_hessian(a, x, yv, hv, ws);
      const Eigen::MatrixXd H = cp::to_dense(g.hessian_pattern(), hv, true);
      const Eigen::VectorXd g0 = weighted_gradient(d, w, ya);
      for (size_t i = 0; i < n; ++i) {
        auto xp = x, xm = x;
        xp[i] += h;
        xm[i] -= h;
        const Eigen::VectorXd fd =
            (weighted_gradient(at(g, xp, ws), w, ya) - weighted_gradient(at(g, xm, ws), w, ya)) /
            (2 * h);
        for (size_t r = 0; r < n; ++r)
          ASSERT_NEAR(H(static_cast<long>(r), static_cast<long>(i)), fd(static_cast<long>(r)),
                      fd_tolerance(h, std::abs(g0(static_cast<long>(r)))))
              << "agent " << a << " d2L/d" << g.variables()[r].label << " d"
              << g.variables()[i].label;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Data, DataFileDerivatives,
                         ::testing::Values("paper/static.yaml", "paper/dynamic_T6.yaml",
                                           "paper/dynamic_T10.yaml", "paper/remark_quadratic.yaml",
                                           "robots/swap_2d.yaml"));

// The compiled MCP tape against F and J assembled from the separate tapes (each agent's objective
// gradient, the constraint Jacobian, each agent's Lagrangian Hessian): two code paths, one answer.
class CompiledMcp : public ::testing::TestWithParam<const char*> {};

TEST_P(CompiledMcp, MatchesTheAgentsDerivatives) {
  const cp::CompiledGame g = cp::compile(cp::load_game(coordkit::test::data_path(GetParam())));
  auto ws = g.make_workspace();
  const long n = static_cast<long>(g.num_variables()), m = static_cast<long>(g.num_constraints());
  const auto& pattern = g.mcp_jacobian_pattern();
  ASSERT_EQ(pattern.rows, n + m);
  for (unsigned seed : {1u, 2u}) {
    auto x = coordkit::test::random_point(static_cast<size_t>(n), seed);
    for (size_t i = 0; i < x.size(); ++i) {  // inside the bounds (q^1.8 needs q >= 0)
      const auto& b = g.variables()[i].bounds;
      if (std::isfinite(b.lower)) x[i] = b.lower + 1 + std::abs(x[i]);
      if (std::isfinite(b.upper)) x[i] = std::min(x[i], b.upper - 0.5);
    }
    const auto yv = coordkit::test::random_point(static_cast<size_t>(m), seed + 100);
    const Derivatives d = at(g, x, ws);
    Eigen::VectorXd F_ref(n + m);
    Eigen::MatrixXd J_ref = Eigen::MatrixXd::Zero(n + m, n + m);
    std::vector<Eigen::MatrixXd> H(g.num_agents());
    for (int a = 0; a < static_cast<int>(g.num_agents()); ++a) {
      std::vector<double> hv(g.hessian_pattern().nnz());
      g.lagrangian_hessian(a, x, yv, hv, ws);
      H[static_cast<size_t>(a)] = cp::to_dense(g.hessian_pattern(), hv, true);
    }
    for (long v = 0; v < n; ++v) {
      const int a = g.variables()[static_cast<size_t>(v)].agent;
      F_ref(v) = d.grad(g.objective_of(a), v);
      for (long j = 0; j < m; ++j) {
        if (!g.in_lagrangian(a, static_cast<int>(j))) continue;
        F_ref(v) -= yv[static_cast<size_t>(j)] * d.jac(j, v);
        J_ref(v, n + j) = -d.jac(j, v);
      }
      J_ref.row(v).head(n) = H[static_cast<size_t>(a)].row(v);
    }
    for (long j = 0; j < m; ++j) {
      F_ref(n + j) = d.c[static_cast<size_t>(j)];
      J_ref.row(n + j).head(n) = d.jac.row(j);
    }
    std::vector<double> z(x);
    z.insert(z.end(), yv.begin(), yv.end());
    std::vector<double> F(static_cast<size_t>(n + m)), J(pattern.nnz());
    // J first (at a point F has not seen), then F, then J again at F's point.
    g.mcp_jacobian(z, J, ws);
    const std::vector<double> J_cold = J;
    g.mcp_function(z, F, ws);
    g.mcp_jacobian(z, J, ws);
    EXPECT_EQ(J, J_cold);
    Eigen::MatrixXd J_tape = Eigen::MatrixXd::Zero(n + m, n + m);
    for (long c = 0; c < n + m; ++c)
      for (int k = pattern.col_start[static_cast<size_t>(c)];
           k < pattern.col_start[static_cast<size_t>(c) + 1]; ++k)
        J_tape(pattern.row[static_cast<size_t>(k)], c) = J[static_cast<size_t>(k)];
    const double scale = std::max(1.0, J_ref.lpNorm<Eigen::Infinity>());
    for (long r = 0; r < n + m; ++r) {
      ASSERT_NEAR(F[static_cast<size_t>(r)], F_ref(r), 1e-12 * std::max(1.0, std::abs(F_ref(r))))
          << "F row " << r;
      for (long c = 0; c < n + m; ++c)
        ASSERT_NEAR(J_tape(r, c), J_ref(r, c), 1e-12 * scale) << "J(" << r << ", " << c << ")";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Data, CompiledMcp,
                         ::testing::Values("paper/static.yaml", "paper/dynamic_T10.yaml",
                                           "robots/three_robots.yaml",
                                           "robots/merge_general_sum.yaml", "gnep/harker.yaml",
                                           "gnep/river_basin.yaml", "gnep/nash_cournot.yaml",
                                           "mcp/hs071.yaml"));

// The substituted Hessian in the controls equals the reduced Hessian of the constrained
// formulation's Lagrangian, Z' H_L Z with Z = [I; dz/du], at multipliers that make the
// Lagrangian stationary in the states.
TEST(Formulations, SubstitutedHessianIsTheReducedConstrainedHessian) {
  const cp::Game game = cp::load_game(coordkit::test::data_path("paper/dynamic_T6.yaml"));
  cp::CompileOptions constrained_options;
  constrained_options.formulation = cp::Formulation::Constrained;
  const cp::CompiledGame sub = cp::compile(game), con = cp::compile(game, constrained_options);
  auto ws_s = sub.make_workspace();
  auto ws_c = con.make_workspace();
  const auto u = coordkit::test::random_point(sub.num_variables(), 11, 1.5);
  // The constrained point: same controls, states from the dynamics.
  std::map<std::string, double> value;
  for (size_t i = 0; i < u.size(); ++i) value[sub.variables()[i].label] = u[i];
  std::vector<double> z(sub.states().size());
  sub.state_trajectory(u, z, ws_s);
  for (size_t s = 0; s < z.size(); ++s) value[sub.states()[s].label] = z[s];
  std::vector<double> x(con.num_variables());
  std::vector<int> controls, states;
  for (size_t i = 0; i < x.size(); ++i) {
    x[i] = value.at(con.variables()[i].label);
    (con.variables()[i].kind == cp::VariableInfo::Kind::Control ? controls : states)
        .push_back(static_cast<int>(i));
  }
  const Derivatives d = at(con, x, ws_c);
  for (double c : d.c) ASSERT_NEAR(c, 0.0, 1e-12);  // dynamics hold
  auto cols = [](const Eigen::MatrixXd& M, const std::vector<int>& idx) {
    Eigen::MatrixXd out(M.rows(), static_cast<long>(idx.size()));
    for (size_t k = 0; k < idx.size(); ++k) out.col(static_cast<long>(k)) = M.col(idx[k]);
    return out;
  };
  const Eigen::MatrixXd Ju = cols(d.jac, controls), Jz = cols(d.jac, states);
  const Eigen::VectorXd grad_z = cols(d.grad, states).row(0).transpose();
  // Stationarity in the states: grad_z f - Jz' mu = 0.
  const Eigen::VectorXd mu = Jz.transpose().fullPivLu().solve(grad_z);
  std::vector<double> muv(mu.data(), mu.data() + mu.size());
  std::vector<double> hv(con.hessian_pattern().nnz());
  con.weighted_hessian(x, std::vector<double>{1.0}, muv, hv, ws_c);
  const Eigen::MatrixXd HL = cp::to_dense(con.hessian_pattern(), hv, true);
  Eigen::MatrixXd Z =
      Eigen::MatrixXd::Zero(static_cast<long>(x.size()), static_cast<long>(controls.size()));
  const Eigen::MatrixXd dz_du = -Jz.fullPivLu().solve(Ju);
  for (size_t k = 0; k < controls.size(); ++k) Z(controls[k], static_cast<long>(k)) = 1.0;
  for (size_t k = 0; k < states.size(); ++k) Z.row(states[k]) = dz_du.row(static_cast<long>(k));
  const Eigen::MatrixXd reduced = Z.transpose() * HL * Z;
  // The substituted Hessian, with its variables in the constrained order of the controls.
  std::vector<double> hs(sub.hessian_pattern().nnz());
  sub.lagrangian_hessian(0, u, {}, hs, ws_s);
  const Eigen::MatrixXd Hs = cp::to_dense(sub.hessian_pattern(), hs, true);
  std::map<std::string, long> sub_index;
  for (size_t i = 0; i < u.size(); ++i) sub_index[sub.variables()[i].label] = static_cast<long>(i);
  for (size_t r = 0; r < controls.size(); ++r)
    for (size_t c = 0; c < controls.size(); ++c)
      EXPECT_NEAR(reduced(static_cast<long>(r), static_cast<long>(c)),
                  Hs(sub_index.at(con.variables()[controls[r]].label),
                     sub_index.at(con.variables()[controls[c]].label)),
                  1e-10);
  // And the objective values agree.
  std::vector<double> fs(1), cs;
  sub.evaluate(u, fs, cs, ws_s);
  EXPECT_NEAR(fs[0], d.f[0], 1e-12);
}

// Kinks and ties: every derivative is finite, an element of the generalised gradient, and equal
// to finite differences wherever the function is smooth.
namespace {
cp::CompiledGame kink_game(const std::string& expr) {
  return cp::compile(cp::load_game_from_string(
      "agents:\n  - {name: a, controls: [x]}\n  - {name: b, controls: [y]}\nobjective: [{expr: \"" +
      expr + "\"}]\n"));
}
// Gradient and (dense) Hessian of the team objective at (x, y).
std::pair<Eigen::Vector2d, Eigen::Matrix2d> derivatives_at(const cp::CompiledGame& g, double x,
                                                           double y) {
  auto ws = g.make_workspace();
  const std::vector<double> p{x, y};
  std::vector<double> gv(g.gradient_pattern().nnz()), jv, hv(g.hessian_pattern().nnz());
  g.first_derivatives(p, gv, jv, ws);
  g.lagrangian_hessian(0, p, {}, hv, ws);
  const Eigen::MatrixXd G = cp::to_dense(g.gradient_pattern(), gv);
  return {G.row(0).transpose(), cp::to_dense(g.hessian_pattern(), hv, true)};
}
}  // namespace

TEST(Kinks, HypotAtTheOriginTakesAnElementOfTheGeneralisedGradient) {
  const auto g = kink_game("hypot(a.x, b.y)");
  EXPECT_EQ(g.nonsmooth_functions().count("hypot"), 1u);
  const auto [grad, hess] = derivatives_at(g, 0, 0);
  EXPECT_TRUE(grad.allFinite() && hess.allFinite()) << grad << "\n" << hess;
  EXPECT_LE(grad.norm(), 1.0);  // in the unit disc, the subdifferential of the norm at 0
  // Away from the kink: (x, y) / r and (I - u u') / r.
  const auto [g1, h1] = derivatives_at(g, 3, 4);
  EXPECT_NEAR(g1(0), 0.6, 1e-15);
  EXPECT_NEAR(g1(1), 0.8, 1e-15);
  EXPECT_NEAR(h1(0, 0), (1 - 0.36) / 5, 1e-15);
  EXPECT_NEAR(h1(0, 1), -0.48 / 5, 1e-15);
}

// max(x, 0)^1.5: derivative 1.5 max(x, 0)^0.5, second derivative 0.75 x^-0.5 for x > 0 and
// exactly 0 on the branch x < 0 (not 0 * inf = NaN), and at the kink x = 0.
TEST(Kinks, PowersOfMaxAreZeroOnTheFlatBranch) {
  const auto g = kink_game("max(a.x, 0)^1.5 + min(b.y, 0)^2 * 0 + b.y^2");
  for (double x : {-2.0, -1e-300, 0.0}) {
    const auto [grad, hess] = derivatives_at(g, x, 1);
    EXPECT_EQ(grad(0), 0.0) << x;
    EXPECT_EQ(hess(0, 0), 0.0) << x;
    EXPECT_TRUE(hess.allFinite()) << x;
  }
  const auto [grad, hess] = derivatives_at(g, 4, 1);
  EXPECT_NEAR(grad(0), 1.5 * 2, 1e-14);
  EXPECT_NEAR(hess(0, 0), 0.75 / 2, 1e-14);
}

// Ties of min and max, and abs at 0: one branch's derivative, a convex combination of the two.
TEST(Kinks, TiesTakeOneBranch) {
  const auto mx = derivatives_at(kink_game("max(a.x, b.y)"), 0.5, 0.5).first;
  EXPECT_EQ(mx(0) + mx(1), 1.0);
  EXPECT_GE(mx.minCoeff(), 0.0);
  const auto mn = derivatives_at(kink_game("min(a.x, b.y)"), 0.5, 0.5).first;
  EXPECT_EQ(mn(0) + mn(1), 1.0);
  const auto ab = derivatives_at(kink_game("abs(a.x) + abs(b.y)"), 0, -1).first;
  EXPECT_EQ(ab(0), 0.0);  // sign(0) = 0, in [-1, 1]
  EXPECT_EQ(ab(1), -1.0);
}

// Away from kinks the same expressions agree with central differences.
TEST(Kinks, SmoothPartsMatchFiniteDifferences) {
  const auto g = kink_game("hypot(a.x, b.y) + max(a.x, 0)^1.5 + abs(b.y) + min(a.x, b.y)^2");
  const double h = 1e-6;
  for (auto [x, y] : {std::pair{0.7, -0.3}, std::pair{1.3, 2.1}, std::pair{-0.4, 0.9}}) {
    const auto [grad, hess] = derivatives_at(g, x, y);
    for (int i = 0; i < 2; ++i) {
      const double dx = i == 0 ? h : 0, dy = i == 1 ? h : 0;
      const Eigen::Vector2d fd =
          (derivatives_at(g, x + dx, y + dy).first - derivatives_at(g, x - dx, y - dy).first) /
          (2 * h);
      EXPECT_NEAR(hess(0, i), fd(0), 1e-6) << x << ", " << y;
      EXPECT_NEAR(hess(1, i), fd(1), 1e-6) << x << ", " << y;
    }
  }
}
