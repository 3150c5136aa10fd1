// The expression graph: common-subexpression elimination, simplification, and exact first and
// second derivatives of every operator against central finite differences.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <vector>

#include "coordkit/problems/graph.hpp"
#include "coordkit/problems/tape.hpp"
#include "test_support.hpp"

namespace cp = coordkit::problems;

TEST(Graph, HashConsingSharesEqualSubexpressions) {
  cp::Graph g;
  const auto x = g.input(0), y = g.input(1);
  const auto a = g.mul(x, y), b = g.mul(y, x);
  EXPECT_EQ(a, b);  // commutative canonical form
  EXPECT_EQ(g.unary(cp::Op::Exp, a), g.unary(cp::Op::Exp, b));
  const size_t before = g.size();
  g.add(g.unary(cp::Op::Exp, a), x);
  g.add(g.unary(cp::Op::Exp, b), x);
  EXPECT_EQ(g.size(), before + 1);
}

TEST(Graph, IdentitiesWithConstantsAreApplied) {
  cp::Graph g;
  const auto x = g.input(0);
  EXPECT_EQ(g.mul(g.one(), x), x);
  EXPECT_EQ(g.add(x, g.zero()), x);
  EXPECT_EQ(g.mul(x, g.zero()), g.zero());
  EXPECT_EQ(g.sub(x, x), g.zero());
  EXPECT_EQ(g.neg(g.neg(x)), x);
  EXPECT_TRUE(g.is_constant(g.add(g.constant(2), g.constant(3)), 5.0));
  EXPECT_EQ(g.node(g.binary(cp::Op::Pow, x, g.constant(2))).op, cp::Op::Sq);
}

namespace {

struct Case {
  const char* name;
  std::function<cp::NodeId(cp::Graph&, cp::NodeId, cp::NodeId)> build;
  double lo, hi;  // sampling box for both inputs (inside the function's smooth domain)
};

// Evaluates f, its gradient and its Hessian (all 2x2 entries) through tapes.
struct Compiled {
  cp::Tape f, grad, hess;
  std::vector<std::pair<int, int>> hess_index;
};

Compiled compile_case(const Case& c) {
  cp::Graph g;
  const auto x = g.input(0), y = g.input(1);
  const auto root = c.build(g, x, y);
  cp::Differentiator d(g);
  std::vector<cp::NodeId> grad(2, g.zero());
  for (auto [slot, node] : d.gradient(root)) grad[static_cast<size_t>(slot)] = node;
  Compiled out;
  std::vector<cp::NodeId> hess;
  for (int i = 0; i < 2; ++i)
    for (auto [slot, node] : d.gradient(grad[static_cast<size_t>(i)])) {
      out.hess_index.emplace_back(i, slot);
      hess.push_back(node);
    }
  out.f = cp::Tape(g, {root});
  out.grad = cp::Tape(g, grad);
  out.hess = cp::Tape(g, hess);
  return out;
}

}  // namespace

TEST(Graph, EveryOperatorMatchesFiniteDifferences) {
  const std::vector<Case> cases = {
      {"add", [](cp::Graph& g, auto x, auto y) { return g.add(g.mul(x, x), g.mul(x, y)); }, -2, 2},
      {"sub",
       [](cp::Graph& g, auto x, auto y) { return g.sub(g.mul(x, y), g.unary(cp::Op::Sq, y)); }, -2,
       2},
      {"div", [](cp::Graph& g, auto x, auto y) { return g.div(x, y); }, 0.5, 2},
      {"pow const",
       [](cp::Graph& g, auto x, auto) { return g.binary(cp::Op::Pow, x, g.constant(3.5)); }, 0.5,
       2},
      {"pow var", [](cp::Graph& g, auto x, auto y) { return g.binary(cp::Op::Pow, x, y); }, 0.5, 2},
      {"neg", [](cp::Graph& g, auto x, auto y) { return g.neg(g.mul(x, y)); }, -2, 2},
      {"exp", [](cp::Graph& g, auto x, auto y) { return g.unary(cp::Op::Exp, g.mul(x, y)); }, -1,
       1},
      {"log", [](cp::Graph& g, auto x, auto y) { return g.unary(cp::Op::Log, g.mul(x, y)); }, 0.5,
       2},
      {"sqrt", [](cp::Graph& g, auto x, auto y) { return g.unary(cp::Op::Sqrt, g.add(x, y)); }, 0.5,
       2},
      {"sin", [](cp::Graph& g, auto x, auto y) { return g.unary(cp::Op::Sin, g.mul(x, y)); }, -2,
       2},
      {"cos", [](cp::Graph& g, auto x, auto y) { return g.unary(cp::Op::Cos, g.mul(x, y)); }, -2,
       2},
      {"tan", [](cp::Graph& g, auto x, auto y) { return g.unary(cp::Op::Tan, g.mul(x, y)); }, -0.7,
       0.7},
      {"tanh", [](cp::Graph& g, auto x, auto y) { return g.unary(cp::Op::Tanh, g.mul(x, y)); }, -2,
       2},
      {"atan", [](cp::Graph& g, auto x, auto y) { return g.unary(cp::Op::Atan, g.mul(x, y)); }, -2,
       2},
      {"atan2", [](cp::Graph& g, auto x, auto y) { return g.binary(cp::Op::Atan2, x, y); }, 0.5, 2},
      {"sinh", [](cp::Graph& g, auto x, auto y) { return g.unary(cp::Op::Sinh, g.mul(x, y)); }, -1,
       1},
      {"cosh", [](cp::Graph& g, auto x, auto y) { return g.unary(cp::Op::Cosh, g.mul(x, y)); }, -1,
       1},
      {"sq", [](cp::Graph& g, auto x, auto y) { return g.unary(cp::Op::Sq, g.sub(x, y)); }, -2, 2},
      {"hypot", [](cp::Graph& g, auto x, auto y) { return g.binary(cp::Op::Hypot, x, y); }, 0.5, 2},
      {"abs", [](cp::Graph& g, auto x, auto y) { return g.mul(g.unary(cp::Op::Abs, x), y); }, 0.5,
       2},
      {"min",
       [](cp::Graph& g, auto x, auto y) {
         return g.binary(cp::Op::Min, g.mul(x, x), g.add(y, g.constant(5)));
       },
       -2, 2},
      {"max",
       [](cp::Graph& g, auto x, auto y) {
         return g.binary(cp::Op::Max, g.mul(x, y), g.constant(-10));
       },
       -2, 2},
  };
  const double h = 1e-5;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    Compiled k = compile_case(c);
    auto wf = k.f.make_workspace(), wg = k.grad.make_workspace(), wh = k.hess.make_workspace();
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(c.lo, c.hi);
    for (int trial = 0; trial < 20; ++trial) {
      std::array<double, 2> p{u(rng), u(rng)};
      auto f_at = [&](std::array<double, 2> q) {
        double v;
        k.f.evaluate(q, std::span<double>(&v, 1), wf);
        return v;
      };
      std::array<double, 2> grad;
      k.grad.evaluate(p, grad, wg);
      std::vector<double> hess(k.hess_index.size());
      k.hess.evaluate(p, hess, wh);
      for (int i = 0; i < 2; ++i) {
        auto plus = p, minus = p;
        plus[i] += h;
        minus[i] -= h;
        const double fd = (f_at(plus) - f_at(minus)) / (2 * h);
        EXPECT_NEAR(grad[i], fd, coordkit::test::fd_tolerance(h, std::abs(f_at(p)))) << "d/dx" << i;
        std::array<double, 2> gp, gm;
        k.grad.evaluate(plus, gp, wg);
        k.grad.evaluate(minus, gm, wg);
        for (int r = 0; r < 2; ++r) {
          const double fd2 = (gp[r] - gm[r]) / (2 * h);
          double exact = 0.0;
          for (size_t e = 0; e < k.hess_index.size(); ++e)
            if (k.hess_index[e] == std::make_pair(r, i)) exact = hess[e];
          EXPECT_NEAR(exact, fd2, coordkit::test::fd_tolerance(h, std::abs(grad[r])))
              << "d2/dx" << r << "dx" << i;
        }
      }
    }
  }
}

TEST(Graph, StructuralZerosAreDropped) {
  cp::Graph g;
  const auto x = g.input(0), y = g.input(1), z = g.input(2);
  // f = x*y + z: the Hessian has only the (x, y) entry; z enters linearly.
  const auto f = g.add(g.mul(x, y), z);
  cp::Differentiator d(g);
  const auto grad = d.gradient(f);
  ASSERT_EQ(grad.size(), 3u);
  EXPECT_EQ(d.gradient(grad[2].second).size(), 0u);  // d/dz is the constant 1
  const auto row_x = d.gradient(grad[0].second);     // d/dx = y
  ASSERT_EQ(row_x.size(), 1u);
  EXPECT_EQ(row_x[0].first, 1);
}

TEST(Tape, GroupsContinueFromTheRegistersOfTheGroupsBefore) {
  cp::Graph g;
  const auto x = g.input(0), y = g.input(1);
  // F = (exp(x y), x + y); the second group's outputs share exp(x y) with the first.
  const auto e = g.unary(cp::Op::Exp, g.mul(x, y));
  const auto F0 = e, F1 = g.add(x, y);
  const auto J00 = g.mul(e, y), J01 = g.mul(e, x);
  const cp::Tape whole(g, {F0, F1, J00, J01});
  const cp::Tape grouped = cp::Tape::grouped(g, {{F0, F1}, {J00, J01}});
  EXPECT_EQ(grouped.num_groups(), 2u);
  EXPECT_EQ(grouped.num_instructions(), whole.num_instructions());
  EXPECT_EQ(grouped.num_instructions(1), 2u);  // only the two products: exp(x y) is group 0's
  auto ws = grouped.make_workspace();
  std::array<double, 2> F, J;
  // Group 1 before group 0 would read stale registers: an error, not a wrong answer.
  EXPECT_THROW(grouped.evaluate_group(1, {}, J, ws), std::logic_error);
  for (const auto& in : {std::array<double, 2>{0.3, -1.2}, std::array<double, 2>{2.0, 0.5}}) {
    grouped.evaluate_group(0, in, F, ws);
    grouped.evaluate_group(1, {}, J, ws);
    std::array<double, 4> all;
    auto ws_whole = whole.make_workspace();
    whole.evaluate(in, all, ws_whole);
    const double ex = std::exp(in[0] * in[1]);
    EXPECT_EQ(F[0], all[0]);
    EXPECT_EQ(F[1], all[1]);
    EXPECT_EQ(J[0], all[2]);
    EXPECT_EQ(J[1], all[3]);
    EXPECT_DOUBLE_EQ(F[0], ex);
    EXPECT_DOUBLE_EQ(J[0], ex * in[1]);
    EXPECT_DOUBLE_EQ(J[1], ex * in[0]);
  }
}

// A stage-structured program, as compile() makes them: a chain (a run that reads its own
// results), per-stage terms built forwards and backwards (positive and negative register
// strides), constants, and outputs that repeat a register or read a stretch backwards. The tape
// must give the numbers of the same operations done one by one, to the bit, and run most of it
// in strided runs.
TEST(Tape, StridedRunsGiveTheValuesOfOneOperationAtATime) {
  constexpr int T = 40;
  cp::Graph g;
  std::vector<cp::NodeId> x, y;
  for (int t = 0; t < T; ++t) x.push_back(g.input(2 * t));
  for (int t = 0; t < T; ++t) y.push_back(g.input(2 * t + 1));
  const auto rho = g.constant(1.5), two = g.constant(2.0);
  std::vector<cp::NodeId> chain, term(T), back(T);
  cp::NodeId s = g.zero();
  for (int t = 0; t < T; ++t) chain.push_back(s = g.add(s, g.mul(two, x[t])));
  for (int t = 0; t < T; ++t)
    term[t] = g.unary(cp::Op::Exp, g.neg(g.unary(cp::Op::Sq, g.div(g.sub(x[t], y[t]), rho))));
  for (int t = T - 1; t >= 0; --t) back[t] = g.mul(term[t], g.sub(chain[t], y[t]));
  std::vector<cp::NodeId> out;
  for (int t = 0; t < T; ++t) out.push_back(back[t]);
  for (int t = T - 1; t >= 0; --t) out.push_back(term[t]);
  for (int t = 0; t < T; ++t) out.push_back(chain[T / 2]);
  for (int t = 0; t < T; t += 3) out.push_back(chain[t]);
  const cp::Tape tape(g, out);
  EXPECT_GT(tape.num_strided_instructions(), tape.num_instructions() / 2);

  std::vector<double> in(2 * T);
  for (int k = 0; k < 2 * T; ++k) in[k] = std::sin(0.7 * k + 0.3) * (k % 5 == 0 ? 1e-3 : 2.0);
  std::vector<double> got(out.size());
  auto ws = tape.make_workspace();
  tape.evaluate(in, got, ws);

  std::vector<double> c(T), e(T), b(T);
  double run = 0.0;
  for (int t = 0; t < T; ++t) c[t] = run = run + 2.0 * in[2 * t];
  for (int t = 0; t < T; ++t) {
    const double q = (in[2 * t] - in[2 * t + 1]) / 1.5;
    e[t] = std::exp(-(q * q));
    b[t] = e[t] * (c[t] - in[2 * t + 1]);
  }
  std::vector<double> want;
  for (int t = 0; t < T; ++t) want.push_back(b[t]);
  for (int t = T - 1; t >= 0; --t) want.push_back(e[t]);
  for (int t = 0; t < T; ++t) want.push_back(c[T / 2]);
  for (int t = 0; t < T; t += 3) want.push_back(c[t]);
  ASSERT_EQ(got.size(), want.size());
  for (size_t k = 0; k < got.size(); ++k) EXPECT_EQ(got[k], want[k]) << "output " << k;
}

// Chains as the derivatives of a stage-structured game make them: two running sums side by side
// (the chain in operand a), a suffix sum in operand b (x - s), a running product, each read by
// other instructions of its operator along the way, and pairs too short to chain. Each chain
// keeps its value in a register; the numbers must be those of the operations one by one, to
// the bit, and the chains must be found (most of the work here).
TEST(Tape, ChainsGiveTheValuesOfOneOperationAtATime) {
  constexpr int T = 12;
  cp::Graph g;
  std::vector<cp::NodeId> x, y;
  for (int t = 0; t < T; ++t) x.push_back(g.input(t));
  for (int t = 0; t < T; ++t) y.push_back(g.input(T + t));
  std::vector<cp::NodeId> sx, sy, back(T), prod, pair;
  cp::NodeId a = x[0], b = y[0], p = g.constant(1.25);
  for (int t = 1; t < T; ++t) {
    sx.push_back(a = g.add(a, x[t]));
    sy.push_back(b = g.add(b, y[t]));
  }
  cp::NodeId s = g.zero();
  for (int t = T - 1; t >= 0; --t) back[t] = s = g.sub(x[t], s);
  for (int t = 0; t < T; ++t) prod.push_back(p = g.mul(p, g.add(y[t], g.constant(0.5))));
  for (int t = 0; t < T; ++t) pair.push_back(g.mul(g.constant(3.0), g.mul(x[t], back[t])));
  std::vector<cp::NodeId> out;
  for (const auto* part : {&sx, &sy, &back, &prod, &pair})
    for (const cp::NodeId n : *part) out.push_back(n);
  for (int t = 1; t < T - 1; ++t) out.push_back(g.add(sx[t], y[t]));  // read along the way
  const cp::Tape tape(g, out);
  EXPECT_GE(tape.num_chained_instructions(), static_cast<size_t>(4 * (T - 1)));

  std::vector<double> in(2 * T);
  for (int k = 0; k < 2 * T; ++k) in[k] = std::sin(0.9 * k + 0.1) * (k % 4 == 0 ? 1e-3 : 3.0);
  std::vector<double> got(out.size());
  auto ws = tape.make_workspace();
  tape.evaluate(in, got, ws);

  std::vector<double> want, vx, vback(T);
  double ra = in[0], rb = in[T], rs = 0.0, rp = 1.25;
  for (int t = 1; t < T; ++t) vx.push_back(ra = ra + in[t]);
  want = vx;
  for (int t = 1; t < T; ++t) want.push_back(rb = rb + in[T + t]);
  for (int t = T - 1; t >= 0; --t) vback[t] = rs = in[t] - rs;
  want.insert(want.end(), vback.begin(), vback.end());
  for (int t = 0; t < T; ++t) want.push_back(rp = rp * (in[T + t] + 0.5));
  for (int t = 0; t < T; ++t) want.push_back(3.0 * (in[t] * vback[t]));
  for (int t = 1; t < T - 1; ++t) want.push_back(vx[t] + in[T + t]);
  ASSERT_EQ(got.size(), want.size());
  for (size_t k = 0; k < got.size(); ++k) EXPECT_EQ(got[k], want[k]) << "output " << k;
}

TEST(Graph, AnExpressionAndItsNegativeShareTheirNodes) {
  cp::Graph g;
  const auto a = g.input(0), b = g.input(1);
  EXPECT_EQ(g.sub(b, a), g.neg(g.sub(a, b)));
  EXPECT_EQ(g.mul(g.constant(-2), a), g.neg(g.mul(g.constant(2), a)));
  EXPECT_EQ(g.div(a, g.constant(-3)), g.neg(g.div(a, g.constant(3))));
  EXPECT_EQ(g.sub(g.neg(a), b), g.neg(g.add(a, b)));
  EXPECT_EQ(g.unary(cp::Op::Sq, g.neg(a)), g.unary(cp::Op::Sq, a));
  // The Hessian of phi(a - b): the (b, b) entry is the (a, a) node and (b, a) its negative, so
  // the second row costs one negation, not a second derivative chain.
  const auto d = g.sub(a, b);
  const auto phi = g.unary(cp::Op::Exp, g.neg(g.unary(cp::Op::Sq, g.div(d, g.constant(1.5)))));
  cp::Differentiator diff(g);
  const auto grad = diff.gradient(phi);
  ASSERT_EQ(grad.size(), 2u);
  EXPECT_EQ(grad[1].second, g.neg(grad[0].second));
  const auto row_a = diff.gradient(grad[0].second), row_b = diff.gradient(grad[1].second);
  ASSERT_EQ(row_a.size(), 2u);
  ASSERT_EQ(row_b.size(), 2u);
  EXPECT_EQ(row_b[1].second, row_a[0].second);
  EXPECT_EQ(row_b[0].second, g.neg(row_a[0].second));
}

TEST(Tape, SharedSubexpressionsAreComputedOncePerPointAndChangedInputsRecompute) {
  cp::Graph g;
  const auto x = g.input(0), y = g.input(1), w = g.input(2);
  // Set 0: the gradient of exp(x y); set 1: w times a Hessian entry; exp(x y) is both sets'.
  const auto e = g.unary(cp::Op::Exp, g.mul(x, y));
  const std::vector<cp::NodeId> gradient{g.mul(e, y), g.mul(e, x)};
  const std::vector<cp::NodeId> hessian{g.mul(w, g.mul(e, g.unary(cp::Op::Sq, y))),
                                        g.div(g.one(), x)};
  const cp::Tape tape = cp::Tape::sharing(g, {gradient, hessian});
  ASSERT_EQ(tape.num_groups(), 3u);
  EXPECT_EQ(tape.num_outputs(0), 0u);
  EXPECT_EQ(tape.num_instructions(0), 2u);  // x y and its exp, once for both sets
  const cp::Tape alone_gradient(g, gradient), alone_hessian(g, hessian);
  EXPECT_EQ(tape.num_instructions(), alone_gradient.num_instructions() +
                                         alone_hessian.num_instructions() -
                                         tape.num_instructions(0));
  auto ws = tape.make_workspace();
  auto ws_g = alone_gradient.make_workspace(), ws_h = alone_hessian.make_workspace();
  std::array<double, 2> G, H, G_alone, H_alone;
  // Each point after the last: a new x, then only the weight, then x = -0 after +0 (1 / x
  // tells them apart: inputs are compared bit for bit).
  for (const auto& in :
       {std::array<double, 3>{0.3, -1.2, 1.0}, std::array<double, 3>{2.0, 0.5, 1.0},
        std::array<double, 3>{2.0, 0.5, -4.0}, std::array<double, 3>{0.0, 0.5, 2.0},
        std::array<double, 3>{-0.0, 0.5, 2.0}}) {
    tape.set_inputs(0, std::span<const double>(in).first(2), ws);
    tape.run(1, G, ws);
    tape.set_inputs(2, std::span<const double>(in).last(1), ws);
    tape.run(2, H, ws);
    tape.run(1, G, ws);  // asked again at the same point: the same values
    alone_gradient.evaluate(in, G_alone, ws_g);
    alone_hessian.evaluate(in, H_alone, ws_h);
    for (size_t k = 0; k < 2; ++k) {
      EXPECT_EQ(G[k], G_alone[k]) << "gradient " << k << " at x = " << in[0];
      EXPECT_EQ(H[k], H_alone[k]) << "Hessian " << k << " at x = " << in[0];
    }
    EXPECT_EQ(H[0], in[2] * (std::exp(in[0] * in[1]) * (in[1] * in[1])));
    EXPECT_EQ(H[1], 1.0 / in[0]);
  }
}
