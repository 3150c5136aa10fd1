// The coordination problem's exact solver against Ipopt on random instances.
#include <IpStdCInterface.h>
#include <gtest/gtest.h>

#include <random>

#include "coordkit/interval/coordination.hpp"

namespace ci = coordkit::interval;

namespace {

struct Qp {
  std::vector<double> c, q, f;
};

// Ipopt callbacks for min sum c (p - q)^2 + p f  s.t. sum p = 1, p >= 0.
Bool eval_f(Index n, Number* x, Bool, Number* obj, UserDataPtr d) {
  const Qp& p = *static_cast<Qp*>(d);
  *obj = 0;
  for (Index i = 0; i < n; ++i) *obj += p.c[i] * (x[i] - p.q[i]) * (x[i] - p.q[i]) + x[i] * p.f[i];
  return TRUE;
}
Bool eval_grad_f(Index n, Number* x, Bool, Number* g, UserDataPtr d) {
  const Qp& p = *static_cast<Qp*>(d);
  for (Index i = 0; i < n; ++i) g[i] = 2 * p.c[i] * (x[i] - p.q[i]) + p.f[i];
  return TRUE;
}
Bool eval_g(Index n, Number* x, Bool, Index, Number* g, UserDataPtr) {
  g[0] = 0;
  for (Index i = 0; i < n; ++i) g[0] += x[i];
  return TRUE;
}
Bool eval_jac_g(Index n, Number*, Bool, Index, Index, Index* r, Index* c, Number* v, UserDataPtr) {
  for (Index i = 0; i < n; ++i) {
    if (v) {
      v[i] = 1;
    } else {
      r[i] = 0;
      c[i] = i;
    }
  }
  return TRUE;
}
Bool eval_h(Index n, Number*, Bool, Number sigma, Index, Number*, Bool, Index, Index* r, Index* c,
            Number* v, UserDataPtr d) {
  const Qp& p = *static_cast<Qp*>(d);
  for (Index i = 0; i < n; ++i) {
    if (v) {
      v[i] = 2 * sigma * p.c[i];
    } else {
      r[i] = i;
      c[i] = i;
    }
  }
  return TRUE;
}

std::vector<double> ipopt_solve(Qp& qp) {
  const Index n = static_cast<Index>(qp.c.size());
  std::vector<Number> xl(static_cast<size_t>(n), 0.0), xu(static_cast<size_t>(n), 1e19), gl{1.0},
      gu{1.0};
  IpoptProblem p = CreateIpoptProblem(n, xl.data(), xu.data(), 1, gl.data(), gu.data(), n, n, 0,
                                      eval_f, eval_g, eval_grad_f, eval_jac_g, eval_h);
  AddIpoptNumOption(p, const_cast<char*>("tol"), 1e-13);
  AddIpoptNumOption(p, const_cast<char*>("bound_relax_factor"), 0.0);  // exact bounds
  AddIpoptIntOption(p, const_cast<char*>("print_level"), 0);
  AddIpoptStrOption(p, const_cast<char*>("sb"), const_cast<char*>("yes"));
  std::vector<Number> x(static_cast<size_t>(n), 1.0 / n);
  Number obj;
  const auto status = IpoptSolve(p, x.data(), nullptr, &obj, nullptr, nullptr, nullptr, &qp);
  FreeIpoptProblem(p);
  EXPECT_EQ(status, Solve_Succeeded);
  return x;
}

}  // namespace

TEST(Coordination, ExactSolverMatchesIpoptOnRandomInstances) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(0, 1);
  for (int instance = 0; instance < 30; ++instance) {
    const int k = 2 + instance % 20;
    Qp qp;
    for (int i = 0; i < k; ++i) {
      qp.c.push_back(1 + static_cast<double>(rng() % 10));  // like |S|
      qp.q.push_back(1.0 / k);
      qp.f.push_back(2 + 6 * u(rng));
    }
    const auto exact = ci::solve_coordination(qp.c, qp.q, qp.f);
    EXPECT_LE(exact.kkt_residual, 1e-12);
    const auto ref = ipopt_solve(qp);
    for (int i = 0; i < k; ++i)
      EXPECT_NEAR(exact.p[static_cast<size_t>(i)], ref[static_cast<size_t>(i)], 1e-8)
          << "instance " << instance;
  }
}

TEST(Coordination, ClosedFormWhenNothingIsAtTheBound) {
  // Equal costs: p = q exactly.
  const auto s = ci::solve_coordination({1, 2, 3}, {0.2, 0.3, 0.5}, {4, 4, 4});
  EXPECT_NEAR(s.p[0], 0.2, 1e-15);
  EXPECT_NEAR(s.p[2], 0.5, 1e-15);
  // One much better interval takes all the mass: p = (1, 0).
  const auto t = ci::solve_coordination({1, 1}, {0.5, 0.5}, {0, 100});
  EXPECT_DOUBLE_EQ(t.p[0], 1.0);
  EXPECT_DOUBLE_EQ(t.p[1], 0.0);
  EXPECT_LE(t.kkt_residual, 1e-12);
  EXPECT_THROW(ci::solve_coordination({0}, {1}, {1}), std::invalid_argument);
}
