// The semismooth Newton MCP solver on standard small complementarity problems from their usual
// starting points, and the game -> MCP mapping.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "coordkit/problems/loader.hpp"
#include "coordkit/solvers/game_mcp.hpp"
#include "coordkit/solvers/semismooth_newton.hpp"
#include "test_support.hpp"

namespace cs = coordkit::solvers;
namespace cp = coordkit::problems;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A dense test problem given by F and its Jacobian.
class DenseMcp final : public cs::Mcp {
 public:
  using Fn = std::function<void(const Eigen::VectorXd&, Eigen::VectorXd&, Eigen::MatrixXd*)>;
  DenseMcp(Eigen::VectorXd l, Eigen::VectorXd u, Fn f)
      : l_(std::move(l)), u_(std::move(u)), f_(std::move(f)) {}
  int dimension() const override { return static_cast<int>(l_.size()); }
  const Eigen::VectorXd& lower() const override { return l_; }
  const Eigen::VectorXd& upper() const override { return u_; }
  void evaluate(const Eigen::VectorXd& z, Eigen::VectorXd& F) const override { f_(z, F, nullptr); }
  void jacobian(const Eigen::VectorXd& z, Eigen::SparseMatrix<double>& J) const override {
    Eigen::VectorXd F;
    Eigen::MatrixXd D;
    f_(z, F, &D);
    J = D.sparseView(0.0, 0.0);
    J = dense_pattern_from(D);
  }
  Eigen::SparseMatrix<double> jacobian_pattern() const override {
    return dense_pattern_from(Eigen::MatrixXd::Ones(dimension(), dimension()));
  }

 private:
  static Eigen::SparseMatrix<double> dense_pattern_from(const Eigen::MatrixXd& D) {
    Eigen::SparseMatrix<double> J(D.rows(), D.cols());
    std::vector<Eigen::Triplet<double>> t;
    for (int c = 0; c < D.cols(); ++c)
      for (int r = 0; r < D.rows(); ++r) t.emplace_back(r, c, D(r, c));
    J.setFromTriplets(t.begin(), t.end());
    J.makeCompressed();
    return J;
  }
  Eigen::VectorXd l_, u_;
  Fn f_;
};

// Kojima-Shindo (MCPLIB kojshin) and Josephy: NCPs in R^4 that differ in two coefficients.
DenseMcp four_variable_ncp(double a23, double a33, double c3) {
  return DenseMcp(Eigen::VectorXd::Zero(4), Eigen::VectorXd::Constant(4, kInf),
                  [a23, a33, c3](const Eigen::VectorXd& z, Eigen::VectorXd& F, Eigen::MatrixXd* J) {
                    F.resize(4);
                    F << 3 * z(0) * z(0) + 2 * z(0) * z(1) + 2 * z(1) * z(1) + z(2) + 3 * z(3) - 6,
                        2 * z(0) * z(0) + z(0) + z(1) * z(1) + a23 * z(2) + 2 * z(3) - 2,
                        3 * z(0) * z(0) + z(0) * z(1) + 2 * z(1) * z(1) + 2 * z(2) + a33 * z(3) -
                            c3,
                        z(0) * z(0) + 3 * z(1) * z(1) + 2 * z(2) + 3 * z(3) - 3;
                    if (!J) return;
                    J->resize(4, 4);
                    *J << 6 * z(0) + 2 * z(1), 2 * z(0) + 4 * z(1), 1, 3,  //
                        4 * z(0) + 1, 2 * z(1), a23, 2,                    //
                        6 * z(0) + z(1), z(0) + 4 * z(1), 2, a33,          //
                        2 * z(0), 6 * z(1), 2, 3;
                  });
}

bool near(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double tol = 1e-8) {
  return (a - b).lpNorm<Eigen::Infinity>() < tol;
}

}  // namespace

TEST(SemismoothNewton, DefaultSettingsValidate) {
  EXPECT_EQ(cs::SemismoothNewtonSettings{}.validate(), "");
  cs::SemismoothNewtonSettings s;
  s.backtrack = 1.5;
  EXPECT_NE(s.validate().find("backtrack = 1.5"), std::string::npos) << s.validate();
}

// Bad settings and a start of the wrong size are call errors, not solve outcomes.
TEST(SemismoothNewton, BadSettingsOrStartSizeAreCallErrors) {
  const DenseMcp p = four_variable_ncp(10, 9, 9);
  cs::SemismoothNewtonSettings bad;
  bad.tolerance = -1;
  EXPECT_THROW(cs::solve_semismooth_newton(p, Eigen::VectorXd::Ones(4), bad),
               std::invalid_argument);
  cs::SemismoothNewtonSettings bad_stagnation;
  bad_stagnation.stagnation_decrease = 1.5;
  EXPECT_NE(bad_stagnation.validate().find("stagnation_decrease"), std::string::npos);
  try {
    cs::solve_semismooth_newton(p, Eigen::VectorXd::Ones(3));
    FAIL() << "a start of 3 entries for 4 variables was solved";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("3 entries, the problem has 4"), std::string::npos)
        << e.what();
  }
}

TEST(SemismoothNewton, KojimaShindoBothSolutions) {
  const DenseMcp p = four_variable_ncp(10, 9, 9);  // kojshin: F2 has 10 z3, F3 has 9 z4
  const Eigen::VectorXd s1 = (Eigen::VectorXd(4) << 1, 0, 3, 0).finished();
  const Eigen::VectorXd s2 = (Eigen::VectorXd(4) << std::sqrt(6.0) / 2, 0, 0, 0.5).finished();
  bool found1 = false, found2 = false;
  for (const auto& start :
       {Eigen::VectorXd::Ones(4).eval(), Eigen::VectorXd::Zero(4).eval(),
        (Eigen::VectorXd(4) << 1, 0, 3, 0.1).finished(), Eigen::VectorXd::Constant(4, 2.0).eval(),
        (Eigen::VectorXd(4) << 1.2, 0, 0, 0.6).finished()}) {
    const auto r = cs::solve_semismooth_newton(p, start);
    ASSERT_EQ(r.status, cs::SolveStatus::Solved) << r.message << " from " << start.transpose();
    EXPECT_LE(r.natural_residual, 1e-10);
    found1 |= near(r.z, s1);
    found2 |= near(r.z, s2);
    EXPECT_TRUE(near(r.z, s1) || near(r.z, s2)) << r.z.transpose();
  }
  EXPECT_TRUE(found1);
  EXPECT_TRUE(found2);
}

TEST(SemismoothNewton, JosephyFromItsStandardStart) {
  const DenseMcp p = four_variable_ncp(3, 3, 1);
  const Eigen::VectorXd solution = (Eigen::VectorXd(4) << std::sqrt(6.0) / 2, 0, 0, 0.5).finished();
  for (const auto& start : {Eigen::VectorXd::Zero(4).eval(), Eigen::VectorXd::Ones(4).eval()}) {
    const auto r = cs::solve_semismooth_newton(p, start);
    ASSERT_EQ(r.status, cs::SolveStatus::Solved) << r.message;
    EXPECT_LE(r.natural_residual, 1e-10);
    EXPECT_TRUE(near(r.z, solution)) << r.z.transpose();
  }
}

TEST(SemismoothNewton, BoxConstrainedWithFiniteUpperBounds) {
  // F_i = z_i^3 + z_i - b_i + 0.2 (z_{i-1} - z_{i+1}) on [-1, 1]^n: several components end on
  // the bounds with F of the sign complementarity demands.
  constexpr int n = 12;
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) b(i) = 4.0 * std::sin(1.3 * i);
  DenseMcp p(Eigen::VectorXd::Constant(n, -1), Eigen::VectorXd::Constant(n, 1),
             [b](const Eigen::VectorXd& z, Eigen::VectorXd& F, Eigen::MatrixXd* J) {
               F.resize(n);
               if (J) J->setZero(n, n);
               for (int i = 0; i < n; ++i) {
                 const double lft = i > 0 ? z(i - 1) : 0.0, rgt = i + 1 < n ? z(i + 1) : 0.0;
                 F(i) = z(i) * z(i) * z(i) + z(i) - b(i) + 0.2 * (lft - rgt);
                 if (!J) continue;
                 (*J)(i, i) = 3 * z(i) * z(i) + 1;
                 if (i > 0) (*J)(i, i - 1) = 0.2;
                 if (i + 1 < n) (*J)(i, i + 1) = -0.2;
               }
             });
  for (const double s : {0.0, 0.9, -0.5}) {
    const auto r = cs::solve_semismooth_newton(p, Eigen::VectorXd::Constant(n, s));
    ASSERT_EQ(r.status, cs::SolveStatus::Solved) << r.message;
    EXPECT_LE(r.natural_residual, 1e-10);
    Eigen::VectorXd F;
    p.evaluate(r.z, F);
    int at_bounds = 0;
    for (int i = 0; i < n; ++i) {  // complementarity checked independently of the solver
      EXPECT_GE(r.z(i), -1 - 1e-12);
      EXPECT_LE(r.z(i), 1 + 1e-12);
      if (r.z(i) <= -1 + 1e-9) {
        EXPECT_GE(F(i), -1e-9);
        ++at_bounds;
      } else if (r.z(i) >= 1 - 1e-9) {
        EXPECT_LE(F(i), 1e-9);
        ++at_bounds;
      } else {
        EXPECT_NEAR(F(i), 0.0, 1e-9);
      }
    }
    EXPECT_GE(at_bounds, 4);
  }
}

TEST(SemismoothNewton, PenalizedAndNonmonotoneOptionsAlsoSolve) {
  const DenseMcp p = four_variable_ncp(3, 3, 1);
  cs::SemismoothNewtonSettings s;
  s.penalized = true;
  s.nonmonotone_memory = 1;
  const auto r = cs::solve_semismooth_newton(p, Eigen::VectorXd::Zero(4), s);
  EXPECT_EQ(r.status, cs::SolveStatus::Solved) << r.message;
  EXPECT_LE(r.natural_residual, 1e-10);
}

TEST(SemismoothNewton, SingularJacobianIsRegularized) {
  // F(z) = (z1^2, z2 - 1) free: J is singular at the start z1 = 0 ... and at the root.
  DenseMcp p(Eigen::VectorXd::Constant(2, -kInf), Eigen::VectorXd::Constant(2, kInf),
             [](const Eigen::VectorXd& z, Eigen::VectorXd& F, Eigen::MatrixXd* J) {
               F = Eigen::Vector2d(z(0) * z(0) * z(0), z(1) - 1);
               if (J) *J = (Eigen::Matrix2d() << 3 * z(0) * z(0), 0, 0, 1).finished();
             });
  cs::SemismoothNewtonSettings s;
  s.tolerance = 1e-6;
  const auto r = cs::solve_semismooth_newton(p, Eigen::Vector2d(0.0, 5.0), s);
  EXPECT_EQ(r.status, cs::SolveStatus::Solved) << r.message;
  EXPECT_GE(r.regularized_steps, 1);
}

TEST(SemismoothNewton, FailureSaysWhy) {
  // F = exp(z) + 1 > 0 everywhere on a free variable: no solution.
  DenseMcp p(Eigen::VectorXd::Constant(1, -kInf), Eigen::VectorXd::Constant(1, kInf),
             [](const Eigen::VectorXd& z, Eigen::VectorXd& F, Eigen::MatrixXd* J) {
               F = Eigen::VectorXd::Constant(1, std::exp(z(0)) + 1);
               if (J) *J = Eigen::MatrixXd::Constant(1, 1, std::exp(z(0)));
             });
  cs::SemismoothNewtonSettings s;
  s.max_iterations = 30;
  const auto r = cs::solve_semismooth_newton(p, Eigen::VectorXd::Zero(1), s);
  EXPECT_NE(r.status, cs::SolveStatus::Solved);
  EXPECT_FALSE(r.message.empty());
  EXPECT_GT(r.natural_residual, 0.5);
}

// F = z^2 + 1 on a free variable has no root; its merit (z^2 + 1)^2 / 2 has a stationary point
// at z = 0 with F = 1, where the Newton matrix 2z is singular.
DenseMcp no_root(double lower) {
  return DenseMcp(Eigen::VectorXd::Constant(1, lower), Eigen::VectorXd::Constant(1, kInf),
                  [lower](const Eigen::VectorXd& z, Eigen::VectorXd& F, Eigen::MatrixXd* J) {
                    const double sign = std::isfinite(lower) ? -1.0 : 1.0;  // bounded: -(z^2+1)
                    F = Eigen::VectorXd::Constant(1, sign * (z(0) * z(0) + 1));
                    if (J) *J = Eigen::MatrixXd::Constant(1, 1, sign * 2 * z(0));
                  });
}

TEST(SemismoothNewton, StagnationStopsEarlyWithItsOwnStatus) {
  const DenseMcp p = no_root(-kInf);
  cs::SemismoothNewtonSettings s;
  // The test watches monotone steps (here from the start; by default after the watchdog, which
  // this chaotic Newton map -- new best merits by ever smaller margins -- never triggers).
  s.nonmonotone_memory = 1;
  const auto r = cs::solve_semismooth_newton(p, Eigen::VectorXd::Constant(1, 2.0), s);
  EXPECT_EQ(r.status, cs::SolveStatus::Stagnated) << r.message;
  EXPECT_NE(r.message.find("monotone steps"), std::string::npos) << r.message;
  EXPECT_LT(r.iterations, s.max_iterations / 4);
  EXPECT_LT(std::abs(r.z(0)), 0.1);  // stopped near the stationary point of the merit
  EXPECT_GT(r.natural_residual, 0.5);
  // Without the step test the iterates reach z = 0 (to rounding), where H' Phi = 0.
  s.stagnation_iterations = 0;
  const auto stationary = cs::solve_semismooth_newton(p, Eigen::VectorXd::Constant(1, 2.0), s);
  EXPECT_EQ(stationary.status, cs::SolveStatus::Stagnated) << stationary.message;
  EXPECT_NE(stationary.message.find("stationary point"), std::string::npos) << stationary.message;
  EXPECT_LT(std::abs(stationary.z(0)), 1e-12);
  EXPECT_LT(stationary.iterations, 20);
  // Without either test the same solve runs to the iteration limit (or stalls in the line search).
  s.stagnation_gradient = 0;
  const auto slow = cs::solve_semismooth_newton(p, Eigen::VectorXd::Constant(1, 2.0), s);
  EXPECT_NE(slow.status, cs::SolveStatus::Stagnated);
  EXPECT_NE(slow.status, cs::SolveStatus::Solved);
  EXPECT_GT(slow.iterations, r.iterations);
}

TEST(SemismoothNewton, PenalizedRestartOnlyWhenSomethingIsBounded) {
  // Free components: Phi = -F under either function, so only the monotone restart is run (then
  // the proximal perturbation, an attempt of its own).
  cs::SemismoothNewtonSettings s;
  s.proximal_stages = 0;
  const DenseMcp free_problem = no_root(-kInf);
  const auto a = cs::RestartingSolver(free_problem, s).solve(Eigen::VectorXd::Constant(1, 2.0));
  EXPECT_NE(a.status, cs::SolveStatus::Solved);
  EXPECT_EQ(a.attempts, 2);
  EXPECT_EQ(
      cs::RestartingSolver(free_problem, {}).solve(Eigen::VectorXd::Constant(1, 2.0)).attempts, 3);
  // z >= 0 with F = -(z^2 + 1) < 0: no solution either, and all three attempts are run.
  const DenseMcp bounded = no_root(0.0);
  const auto b = cs::RestartingSolver(bounded, s).solve(Eigen::VectorXd::Constant(1, 2.0));
  EXPECT_NE(b.status, cs::SolveStatus::Solved);
  EXPECT_EQ(b.attempts, 3);
}

TEST(SemismoothNewton, NonFiniteJacobianIsANumericalFailure) {
  // F = (z - 1)^3 + (z - 1), finite everywhere; its Jacobian is NaN away from the start z = 5.
  DenseMcp p(Eigen::VectorXd::Constant(1, -kInf), Eigen::VectorXd::Constant(1, kInf),
             [](const Eigen::VectorXd& z, Eigen::VectorXd& F, Eigen::MatrixXd* J) {
               const double e = z(0) - 1;
               F = Eigen::VectorXd::Constant(1, e * e * e + e);
               if (J)
                 *J = Eigen::MatrixXd::Constant(1, 1, z(0) == 5.0 ? 3 * e * e + 1 : std::nan(""));
             });
  const auto r = cs::solve_semismooth_newton(p, Eigen::VectorXd::Constant(1, 5.0));
  EXPECT_EQ(r.status, cs::SolveStatus::NumericalFailure);
  EXPECT_NE(r.message.find("Jacobian is not finite"), std::string::npos) << r.message;
  EXPECT_EQ(r.iterations, 2);  // the first step used the finite Jacobian at the start
}

TEST(SemismoothNewton, DenseAndKluGiveTheSameSolution) {
  const cp::CompiledGame g =
      cp::compile(cp::load_game(coordkit::test::data_path("paper/dynamic_T10.yaml")));
  cs::GameMcp mcp(g);
  cs::SemismoothNewtonSettings dense, klu;
  dense.linear_solver = cs::LinearSolverChoice::DenseLu;
  klu.linear_solver = cs::LinearSolverChoice::Klu;
  // The first of a few seeded starts from which the dense solve converges (not all do).
  cs::SemismoothNewtonResult a;
  Eigen::VectorXd z0;
  for (unsigned seed = 1; seed < 20 && a.status != cs::SolveStatus::Solved; ++seed) {
    const auto x0 = coordkit::test::random_point(g.num_variables(), seed, 0.8);
    z0 = Eigen::Map<const Eigen::VectorXd>(x0.data(), static_cast<long>(x0.size()));
    a = cs::solve_semismooth_newton(mcp, z0, dense);
  }
  ASSERT_EQ(a.status, cs::SolveStatus::Solved);
  const auto b = cs::solve_semismooth_newton(mcp, z0, klu);
  ASSERT_EQ(b.status, cs::SolveStatus::Solved);
  EXPECT_EQ(a.linear_solver, cs::LinearSolverKind::DenseLu);
  EXPECT_EQ(b.linear_solver, cs::LinearSolverKind::Klu);
  EXPECT_LT((a.z - b.z).lpNorm<Eigen::Infinity>(), 1e-9);
}

TEST(GameMcp, TeamGameWithoutConstraintsIsGradF) {
  const cp::CompiledGame g =
      cp::compile(cp::load_game(coordkit::test::data_path("paper/dynamic_T6.yaml")));
  cs::GameMcp mcp(g);
  ASSERT_EQ(mcp.dimension(), 12);
  const auto x = coordkit::test::random_point(12, 3);
  const Eigen::VectorXd z = Eigen::Map<const Eigen::VectorXd>(x.data(), 12);
  Eigen::VectorXd F;
  mcp.evaluate(z, F);
  auto ws = g.make_workspace();
  std::vector<double> gv(g.gradient_pattern().nnz()), none;
  g.first_derivatives(x, gv, none, ws);
  const Eigen::VectorXd grad = cp::to_dense(g.gradient_pattern(), gv).row(0).transpose();
  EXPECT_LT((F - grad).norm(), 1e-15);
  Eigen::SparseMatrix<double> J = mcp.jacobian_pattern();
  mcp.jacobian(z, J);
  std::vector<double> hv(g.hessian_pattern().nnz());
  g.lagrangian_hessian(0, x, {}, hv, ws);
  EXPECT_LT((Eigen::MatrixXd(J) - cp::to_dense(g.hessian_pattern(), hv, true)).norm(), 1e-14);
}

TEST(GameMcp, JacobianMatchesFiniteDifferencesWithConstraints) {
  const cp::CompiledGame g =
      cp::compile(cp::load_game(coordkit::test::data_path("robots/swap_2d.yaml")));
  cs::GameMcp mcp(g);
  const auto zv = coordkit::test::random_point(static_cast<size_t>(mcp.dimension()), 9);
  const Eigen::VectorXd z = Eigen::Map<const Eigen::VectorXd>(zv.data(), mcp.dimension());
  coordkit::test::expect_jacobian_matches_differences(mcp, z);
}

// A KLU refactorisation keeps the pivot order of the first factorisation. When that order has
// become poor (a tiny pivot first, growth 1e6 in U) the solve's residual shows it, and a step of
// iterative refinement makes the answer as accurate as a fresh factorisation's.
TEST(LinearSolver, KluRefactorisationWithPoorPivotsIsRefined) {
  auto matrix = [](double a00, double off) {
    Eigen::SparseMatrix<double> A(2, 2);
    A.insert(0, 0) = a00;
    A.insert(0, 1) = 1.0;
    A.insert(1, 0) = off;
    A.insert(1, 1) = 1.0;
    A.makeCompressed();
    return A;
  };
  auto klu = cs::make_linear_solver(cs::LinearSolverKind::Klu);
  const Eigen::SparseMatrix<double> first = matrix(1.0, 1e-3);  // pivots on the diagonal
  ASSERT_TRUE(klu->factor(first));
  const Eigen::SparseMatrix<double> second = matrix(1e-6, 1.0);  // the diagonal pivot is poor now
  ASSERT_TRUE(klu->factor(second)) << klu->last_error();
  EXPECT_EQ(klu->stats().refactorizations, 1);
  const Eigen::Vector2d b(1.0, 2.0);
  Eigen::VectorXd x;
  ASSERT_TRUE(klu->solve(b, x));
  EXPECT_EQ(klu->stats().refinements, 1);
  EXPECT_EQ(klu->stats().residual_refactorizations, 0);  // the refinement sufficed
  EXPECT_LT((second * x - b).lpNorm<Eigen::Infinity>(), 1e-14);
  // A well-pivoted refactorisation is used as it is.
  ASSERT_TRUE(klu->factor(matrix(1.0, 0.5)));
  ASSERT_TRUE(klu->solve(b, x));
  EXPECT_EQ(klu->stats().refinements, 1);
}

TEST(SemismoothNewton, ProximalPerturbationLeavesALocalMinimiserOfTheMerit) {
  // Billups' example: 0 <= x _|_ (x - 1)^2 - 1.01 >= 0, solution 1 + sqrt(1.01). From x = 0 the
  // FB merit leads every Newton variant to a local minimiser near x = -0.005, outside the box.
  const DenseMcp p(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, kInf),
                   [](const Eigen::VectorXd& z, Eigen::VectorXd& F, Eigen::MatrixXd* J) {
                     F = Eigen::VectorXd::Constant(1, (z(0) - 1) * (z(0) - 1) - 1.01);
                     if (J) *J = Eigen::MatrixXd::Constant(1, 1, 2 * (z(0) - 1));
                   });
  cs::SemismoothNewtonSettings s;
  s.proximal_stages = 0;
  const auto stuck = cs::RestartingSolver(p, s).solve(Eigen::VectorXd::Zero(1));
  EXPECT_NE(stuck.status, cs::SolveStatus::Solved);
  EXPECT_GT(stuck.natural_residual, 1e-3);
  const auto r = cs::RestartingSolver(p, {}).solve(Eigen::VectorXd::Zero(1));
  ASSERT_EQ(r.status, cs::SolveStatus::Solved) << r.message;
  EXPECT_NEAR(r.z(0), 1 + std::sqrt(1.01), 1e-12);
  // First solve, penalised and monotone restarts, the smoothing restart from the near miss (the
  // local minimiser's residual is below near_miss_residual; it does not solve it), proximal stages.
  EXPECT_EQ(r.attempts, 5);
  EXPECT_NE(r.message.find("proximal stages"), std::string::npos) << r.message;
  EXPECT_GT(r.total_iterations, r.iterations);
}

TEST(SemismoothNewton, SingularSolutionsArePolishedToTheirRoot) {
  // F = (1 - z)^4, z >= 0, root z = 1 where F' = 0: Newton converges linearly (rate 3/4), and
  // a natural residual of 1e-10 still leaves |z - 1| = 3e-3. The polish keeps going.
  const DenseMcp quartic(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, kInf),
                         [](const Eigen::VectorXd& z, Eigen::VectorXd& F, Eigen::MatrixXd* J) {
                           const double e = 1 - z(0);
                           F = Eigen::VectorXd::Constant(1, e * e * e * e);
                           if (J) *J = Eigen::MatrixXd::Constant(1, 1, -4 * e * e * e);
                         });
  const auto r = cs::solve_semismooth_newton(quartic, Eigen::VectorXd::Constant(1, 0.9));
  ASSERT_EQ(r.status, cs::SolveStatus::Solved) << r.message;
  EXPECT_LT(std::abs(r.z(0) - 1), 1e-9);
  EXPECT_NE(r.message.find("polished"), std::string::npos) << r.message;
  // quarquad (Oberlin and Wright): F1 = -(1 - z1)^4 + z2, F2 = 1 - z2^2 from (0.9, 0.1) to (1, 0).
  // z2 goes to its bound with F2 = 1; FB's sqrt(a^2 + b^2) - a - b at a = 1e-17, b = 1 rounds to
  // 0, which would hold z1 at 1 - 1e-17^(1/4) = 1 - 6e-5.
  const DenseMcp quarquad(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Constant(2, kInf),
                          [](const Eigen::VectorXd& z, Eigen::VectorXd& F, Eigen::MatrixXd* J) {
                            const double e = 1 - z(0);
                            F = Eigen::Vector2d(-e * e * e * e + z(1), 1 - z(1) * z(1));
                            if (J) {
                              J->resize(2, 2);
                              *J << 4 * e * e * e, 1, 0, -2 * z(1);
                            }
                          });
  const auto q = cs::solve_semismooth_newton(quarquad, Eigen::Vector2d(0.9, 0.1));
  ASSERT_EQ(q.status, cs::SolveStatus::Solved) << q.message;
  EXPECT_LT((q.z - Eigen::Vector2d(1, 0)).lpNorm<Eigen::Infinity>(), 1e-6);
  // A nonsingular root converges quadratically and is not polished.
  const DenseMcp simple(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, kInf),
                        [](const Eigen::VectorXd& z, Eigen::VectorXd& F, Eigen::MatrixXd* J) {
                          F = Eigen::VectorXd::Constant(1, z(0) * z(0) - 2);
                          if (J) *J = Eigen::MatrixXd::Constant(1, 1, 2 * z(0));
                        });
  const auto n = cs::solve_semismooth_newton(simple, Eigen::VectorXd::Constant(1, 1.0));
  ASSERT_EQ(n.status, cs::SolveStatus::Solved);
  EXPECT_EQ(n.message.find("polished"), std::string::npos) << n.message;
  EXPECT_NEAR(n.z(0), std::sqrt(2.0), 1e-12);
}

TEST(SemismoothNewton, OneTimeBudgetForAllAttemptsOfAStart) {
  // No root, no fail fast and no iteration limit to speak of: every attempt would run until its
  // time limit. The restarts and the proximal stages (up to 33 solves) share max_seconds.
  const DenseMcp p = no_root(0.0);
  cs::SemismoothNewtonSettings s;
  s.max_iterations = 100000000;
  cs::set_fail_fast(s, 0);
  s.max_seconds = 0.05;
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = cs::RestartingSolver(p, s).solve(Eigen::VectorXd::Constant(1, 2.0));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(r.status, cs::SolveStatus::Solved);
  // Generous against a loaded machine; without the shared budget it takes 33 x 0.05 s or more.
  EXPECT_LT(wall, 0.6);
  EXPECT_GE(r.attempts, 2);
}
