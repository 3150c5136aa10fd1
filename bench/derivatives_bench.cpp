// Gradient + Hessian from the compiled tapes against hand-written derivatives of the same
// functions, in one process: the paper's proximity cost in the substituted form (T = 10, 100)
// and the Lagrangian of the constrained form (T = 1000). Prints each ratio tape / hand-written.
// Every iteration evaluates at the other of two points, as a Newton iteration does at a new
// iterate: the tapes keep the values of the last point and would only copy them at the same one.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>

#include "coordkit/problems/builder.hpp"
#include "coordkit/problems/compiled_game.hpp"

namespace cp = coordkit::problems;

namespace {

constexpr double kTau = 0.5, kGamma = 1.0, kRho = 1.5;

cp::Game paper_game(int T, cp::Formulation f) {
  using namespace cp::dsl;
  cp::Game g;
  g.horizon = T;
  g.formulation = f;
  g.set_parameter("tau", kTau).set_parameter("gamma", kGamma).set_parameter("rho", kRho);
  for (const char* a : {"a", "b"})
    g.add_agent(a).add_control("u").add_state("z", param("z") + param("u"), c(0));
  g.add_team_term(param("tau") * (sq(var("a", "u")) + sq(var("b", "u"))));
  g.add_team_term(param("gamma") * exp(-sq((var("a", "z") - var("b", "z")) / param("rho"))),
                  cp::StageSet::states());
  return g;
}

inline void phi_derivatives(double d, double& p1, double& p2) {
  const double r2 = kRho * kRho, e = kGamma * std::exp(-d * d / r2);
  p1 = e * (-2 * d / r2);
  p2 = e * (4 * d * d / (r2 * r2) - 2 / r2);
}

// Substituted form, variables (a.u[1..T], b.u[1..T]); Hessian as the dense lower triangle in
// row order, which is the tape's pattern.
struct HandSubstituted {
  int T;
  std::vector<double> P, S;  // suffix sums of phi' and phi'' over stages after k
  void run(const std::vector<double>& x, std::vector<double>& grad, std::vector<double>& hess) {
    P.assign(static_cast<size_t>(T) + 1, 0.0);
    S.assign(static_cast<size_t>(T) + 1, 0.0);
    std::vector<double> d(static_cast<size_t>(T) + 2, 0.0);
    for (int t = 1; t <= T; ++t)
      d[static_cast<size_t>(t) + 1] = d[static_cast<size_t>(t)] + x[static_cast<size_t>(t - 1)] -
                                      x[static_cast<size_t>(T + t - 1)];
    double p = 0, s = 0;
    for (int t = T + 1; t >= 2; --t) {
      double p1, p2;
      phi_derivatives(d[static_cast<size_t>(t)], p1, p2);
      p += p1;
      s += p2;
      P[static_cast<size_t>(t) - 2] = p;  // affects u at stages < t, i.e. index t-2 and below
      S[static_cast<size_t>(t) - 2] = s;
    }
    for (int k = 0; k < T; ++k) {
      grad[static_cast<size_t>(k)] =
          2 * kTau * x[static_cast<size_t>(k)] + P[static_cast<size_t>(k)];
      grad[static_cast<size_t>(T + k)] =
          2 * kTau * x[static_cast<size_t>(T + k)] - P[static_cast<size_t>(k)];
    }
    // Row a.u[i] (i < T): every entry is S[i]; row b.u[i]: -S[max(i, c)] against a.u[c], then
    // S[i] against b.u[0..i]; 2 tau on the diagonal.
    size_t e = 0;
    for (int i = 0; i < T; ++i) {
      const double v = S[static_cast<size_t>(i)];
      for (int c = 0; c <= i; ++c) hess[e++] = v;
      hess[e - 1] += 2 * kTau;
    }
    for (int i = 0; i < T; ++i) {
      const double v = S[static_cast<size_t>(i)];
      for (int c = 0; c <= i; ++c) hess[e++] = -v;
      for (int c = i + 1; c < T; ++c) hess[e++] = -S[static_cast<size_t>(c)];
      for (int c = 0; c <= i; ++c) hess[e++] = v;
      hess[e - 1] += 2 * kTau;
    }
  }
};

// Constrained form: L = f - sum mu (z[t+1] - z[t] - u[t]); gradient of f, Jacobian values of the
// dynamics, Hessian of L (2 tau on the controls, 2x2 proximity blocks on the states).
struct HandConstrained {
  int T;
  void run(const std::vector<double>& za, const std::vector<double>& zb,
           const std::vector<double>& ua, const std::vector<double>& ub, std::vector<double>& grad,
           std::vector<double>& jac, std::vector<double>& hess) const {
    size_t g = 0, h = 0, j = 0;
    for (int t = 0; t < T; ++t) {
      grad[g++] = 2 * kTau * ua[static_cast<size_t>(t)];
      grad[g++] = 2 * kTau * ub[static_cast<size_t>(t)];
      hess[h++] = 2 * kTau;
      hess[h++] = 2 * kTau;
    }
    for (int t = 1; t <= T; ++t) {  // states 2..T+1 (index t)
      double p1, p2;
      phi_derivatives(za[static_cast<size_t>(t)] - zb[static_cast<size_t>(t)], p1, p2);
      grad[g++] = p1;
      grad[g++] = -p1;
      hess[h++] = p2;
      hess[h++] = -p2;
      hess[h++] = p2;
    }
    for (int t = 0; t < 2 * T; ++t) {
      jac[j++] = 1.0;               // z[t+1]
      if (t >= 2) jac[j++] = -1.0;  // z[t] (a variable from stage 2 on)
      jac[j++] = -1.0;              // u[t]
    }
  }
};

// The point of iteration k: x at even k, the other point at odd k.
std::vector<double> other_point(const std::vector<double>& x) {
  std::vector<double> o(x);
  for (double& v : o) v = 1.01 * v + 1e-3;
  return o;
}

struct Fixture {
  cp::CompiledGame game;
  std::vector<double> x, x_other, y, grad, jac, hess;
  cp::CompiledGame::Workspace ws;
  bool other = false;
  explicit Fixture(cp::CompiledGame g) : game(std::move(g)), ws(game.make_workspace()) {
    x.resize(game.num_variables());
    for (size_t i = 0; i < x.size(); ++i) x[i] = 0.3 * std::sin(1.7 * static_cast<double>(i) + 0.2);
    x_other = other_point(x);
    y.resize(game.num_constraints());
    for (size_t j = 0; j < y.size(); ++j) y[j] = std::cos(0.9 * static_cast<double>(j));
    grad.resize(game.gradient_pattern().nnz());
    jac.resize(game.jacobian_pattern().nnz());
    hess.resize(game.hessian_pattern().nnz());
  }
  const std::vector<double>& next_point() {
    other = !other;
    return other ? x_other : x;
  }
  // Gradient and Hessian at the next point; at x itself with `at_x`.
  void tape(bool at_x = false) {
    const std::vector<double>& p = at_x ? x : next_point();
    game.first_derivatives(p, grad, jac, ws);
    game.lagrangian_hessian(0, p, y, hess, ws);
  }
};

void BM_TapeSubstituted(benchmark::State& state) {
  Fixture f(
      cp::compile(paper_game(static_cast<int>(state.range(0)), cp::Formulation::Substituted)));
  for (auto _ : state) {
    f.tape();
    benchmark::DoNotOptimize(f.hess.data());
  }
}

void BM_HandSubstituted(benchmark::State& state) {
  const int T = static_cast<int>(state.range(0));
  Fixture f(cp::compile(paper_game(T, cp::Formulation::Substituted)));
  HandSubstituted hand{T, {}, {}};
  std::vector<double> grad(f.grad.size()), hess(f.hess.size());
  // The hand-written code must compute the same numbers as the tape.
  f.tape(true);
  hand.run(f.x, grad, hess);
  for (size_t k = 0; k < hess.size(); ++k)
    if (std::abs(hess[k] - f.hess[k]) > 1e-12)
      throw std::logic_error("hand-written Hessian differs");
  for (size_t k = 0; k < grad.size(); ++k)
    if (std::abs(grad[k] - f.grad[k]) > 1e-12)
      throw std::logic_error("hand-written gradient differs");
  bool other = false;
  for (auto _ : state) {
    other = !other;
    hand.run(other ? f.x_other : f.x, grad, hess);
    benchmark::DoNotOptimize(hess.data());
  }
}

void BM_TapeConstrained(benchmark::State& state) {
  Fixture f(
      cp::compile(paper_game(static_cast<int>(state.range(0)), cp::Formulation::Constrained)));
  const std::vector<double> w{1.0};
  for (auto _ : state) {
    const std::vector<double>& p = f.next_point();
    f.game.first_derivatives(p, f.grad, f.jac, f.ws);
    f.game.weighted_hessian(p, w, f.y, f.hess, f.ws);
    benchmark::DoNotOptimize(f.hess.data());
  }
}

void BM_HandConstrained(benchmark::State& state) {
  const int T = static_cast<int>(state.range(0));
  Fixture f(cp::compile(paper_game(T, cp::Formulation::Constrained)));
  // The hand-written code's arrays at each of the two points.
  struct Split {
    std::vector<double> za, zb, ua, ub;
  };
  auto split = [&](const std::vector<double>& x) {
    Split s{std::vector<double>(static_cast<size_t>(T) + 2),
            {},
            std::vector<double>(static_cast<size_t>(T)),
            {}};
    s.zb = s.za;
    s.ub = s.ua;
    for (size_t i = 0; i < x.size(); ++i) {
      const auto& v = f.game.variables()[i];
      auto& target = v.kind == cp::VariableInfo::Kind::Control ? (v.agent ? s.ub : s.ua)
                                                               : (v.agent ? s.zb : s.za);
      target[static_cast<size_t>(v.stage - 1)] = x[i];
    }
    return s;
  };
  const Split at_x = split(f.x), at_other = split(f.x_other);
  const auto& [za, zb, ua, ub] = at_x;
  HandConstrained hand{T};
  std::vector<double> grad(f.grad.size()), jac(f.jac.size()), hess(f.hess.size());
  f.game.first_derivatives(f.x, f.grad, f.jac, f.ws);
  f.game.weighted_hessian(f.x, std::vector<double>{1.0}, f.y, f.hess, f.ws);
  hand.run(za, zb, ua, ub, grad, jac, hess);
  // Same numbers up to ordering: compare sums.
  auto sum = [](const std::vector<double>& v) {
    double s = 0;
    for (double e : v) s += e;
    return s;
  };
  if (std::abs(sum(hess) - sum(f.hess)) > 1e-9 || std::abs(sum(grad) - sum(f.grad)) > 1e-9 ||
      std::abs(sum(jac) - sum(f.jac)) > 1e-9 || hess.size() != f.hess.size())
    throw std::logic_error("hand-written constrained derivatives differ from the tape");
  bool other = false;
  for (auto _ : state) {
    other = !other;
    const Split& p = other ? at_other : at_x;
    hand.run(p.za, p.zb, p.ua, p.ub, grad, jac, hess);
    benchmark::DoNotOptimize(hess.data());
  }
}

// What the Newton solver evaluates per iteration: the compiled MCP's F(z) (here the gradient, with
// the multipliers' terms in the constrained form) and its Jacobian (the Hessian and the
// constraint Jacobian), from one tape in two groups.
struct McpFixture {
  cp::CompiledGame game;
  std::vector<double> z, z_other, F, J;
  bool other = false;
  cp::CompiledGame::Workspace ws;
  explicit McpFixture(cp::CompiledGame g) : game(std::move(g)), ws(game.make_workspace()) {
    Fixture f(game);  // the same point as the other benchmarks
    z = f.x;
    z.insert(z.end(), f.y.begin(), f.y.end());
    z_other = other_point(z);
    F.resize(game.mcp_dimension());
    J.resize(game.mcp_jacobian_pattern().nnz());
  }
  // F and its Jacobian at the next point; at z itself with `at_z`.
  void run(bool at_z = false) {
    other = !other && !at_z;
    const std::vector<double>& p = other ? z_other : z;
    game.mcp_function(p, F, ws);
    game.mcp_jacobian(p, J, ws);
  }
};

void BM_McpSubstituted(benchmark::State& state) {
  McpFixture m(
      cp::compile(paper_game(static_cast<int>(state.range(0)), cp::Formulation::Substituted)));
  // F is the gradient of the team objective: the same numbers as the separate tapes.
  Fixture f(m.game);
  f.tape(true);
  m.run(true);
  for (size_t k = 0; k < f.grad.size(); ++k)
    if (std::abs(m.F[k] - f.grad[k]) > 1e-12) throw std::logic_error("MCP F differs");
  for (auto _ : state) {
    m.run();
    benchmark::DoNotOptimize(m.J.data());
  }
}

void BM_McpConstrained(benchmark::State& state) {
  McpFixture m(
      cp::compile(paper_game(static_cast<int>(state.range(0)), cp::Formulation::Constrained)));
  for (auto _ : state) {
    m.run();
    benchmark::DoNotOptimize(m.J.data());
  }
}

BENCHMARK(BM_McpSubstituted)->Arg(10)->Arg(100);
BENCHMARK(BM_McpConstrained)->Arg(1000);
BENCHMARK(BM_TapeSubstituted)->Arg(10)->Arg(100);
BENCHMARK(BM_HandSubstituted)->Arg(10)->Arg(100);
BENCHMARK(BM_TapeConstrained)->Arg(1000);
BENCHMARK(BM_HandConstrained)->Arg(1000);

// Collects the times so that main() can print tape / hand-written ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> ns;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) ns[r.benchmark_name()] = r.GetAdjustedCPUTime();
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf(
      "\nratio tape / hand-written (gradient + Hessian, same process); Mcp: the compiled MCP's F "
      "and J in one tape (what the solver evaluates), Tape: the separate gradient and Hessian "
      "tapes:\n");
  for (const char* kind : {"Mcp", "Tape"})
    for (const char* form : {"Substituted", "Constrained"}) {
      for (const auto& [name, t] : reporter.ns) {
        const std::string prefix = std::string("BM_") + kind + form + "/";
        if (name.rfind(prefix, 0) != 0) continue;
        const std::string arg = name.substr(prefix.size());
        const auto hand = reporter.ns.find(std::string("BM_Hand") + form + "/" + arg);
        if (hand == reporter.ns.end()) continue;
        std::printf("  %-4s %-12s T = %-5s  tape %10.1f ns  hand %10.1f ns  ratio %.2f\n", kind,
                    form, arg.c_str(), t, hand->second, t / hand->second);
      }
    }
  return 0;
}
