#include "coordkit/solvers/multistart.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <random>
#include <thread>

#include "coordkit/solvers/game_mcp.hpp"

namespace coordkit::solvers {

const char* to_string(StartDistribution::Kind k) {
  return k == StartDistribution::Kind::Normal ? "normal" : "uniform";
}

std::string MultistartSettings::validate() const {
  if (starts < 1) return "starts = " + std::to_string(starts) + " must be >= 1";
  if (threads < 0) return "threads = " + std::to_string(threads) + " must be >= 0";
  if (!(distribution.scale > 0))
    return "scale = " + std::to_string(distribution.scale) + " must be > 0";
  for (const auto& [name, v] : distribution.overrides)
    if (!(v >= 0)) return "scale of " + name + " = " + std::to_string(v) + " must be >= 0";
  if (!(duplicate_tolerance > 0)) return "duplicate_tolerance must be > 0";
  if (!(distribution.multiplier_scale >= 0)) return "multiplier_scale must be >= 0";
  return newton.validate();
}

namespace {

std::mt19937_64 stream(std::uint64_t seed, int i) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(i), 0x636f6f72u};
  return std::mt19937_64(seq);
}

std::vector<double> scales(const problems::CompiledGame& g, const StartDistribution& d) {
  std::vector<double> s(g.num_variables(), d.scale);
  for (size_t v = 0; v < s.size(); ++v) {
    const auto& info = g.variables()[v];
    const std::string base = g.agents()[static_cast<size_t>(info.agent)] + "." + info.name;
    if (auto it = d.overrides.find(base); it != d.overrides.end()) s[v] = it->second;
    if (auto it = d.overrides.find(info.label); it != d.overrides.end()) s[v] = it->second;
  }
  return s;
}

double distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b, int n) {
  return (a.head(n) - b.head(n)).lpNorm<Eigen::Infinity>();
}

// Variable permutation that swaps agents i and j (identity elsewhere); empty if they differ.
std::vector<int> swap_permutation(const problems::CompiledGame& g, int i, int j) {
  const auto& vi = g.agent_variables(i);
  const auto& vj = g.agent_variables(j);
  if (vi.size() != vj.size()) return {};
  std::vector<int> p(g.num_variables());
  for (size_t k = 0; k < p.size(); ++k) p[k] = static_cast<int>(k);
  for (size_t k = 0; k < vi.size(); ++k) {
    const auto& a = g.variables()[static_cast<size_t>(vi[k])];
    const auto& b = g.variables()[static_cast<size_t>(vj[k])];
    if (a.stage != b.stage || a.kind != b.kind || a.bounds.lower != b.bounds.lower ||
        a.bounds.upper != b.bounds.upper)
      return {};
    p[static_cast<size_t>(vi[k])] = vj[k];
    p[static_cast<size_t>(vj[k])] = vi[k];
  }
  return p;
}

std::vector<double> permuted(const std::vector<double>& x, const std::vector<int>& p) {
  std::vector<double> y(x.size());
  for (size_t k = 0; k < x.size(); ++k) y[static_cast<size_t>(p[k])] = x[k];
  return y;
}

}  // namespace

Eigen::VectorXd start_point(const problems::CompiledGame& g, const MultistartSettings& s, int i) {
  auto rng = stream(s.seed, i);
  const auto sc = scales(g, s.distribution);
  const int n = static_cast<int>(g.num_variables());
  Eigen::VectorXd z = Eigen::VectorXd::Zero(n + static_cast<int>(g.num_constraints()));
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int v = 0; v < n; ++v) {
    const double r =
        s.distribution.kind == StartDistribution::Kind::Normal ? normal(rng) : uniform(rng);
    const auto& b = g.variables()[static_cast<size_t>(v)].bounds;
    z(v) = std::clamp(sc[static_cast<size_t>(v)] * r, b.lower, b.upper);
  }
  if (s.distribution.multiplier_scale > 0)
    for (size_t j = 0; j < g.num_constraints(); ++j) {
      const double r = s.distribution.multiplier_scale * normal(rng);
      z(n + static_cast<long>(j)) =
          g.constraints()[j].kind == problems::ConstraintKind::Inequality ? std::abs(r) : r;
    }
  return z;
}

std::vector<std::pair<int, int>> interchangeable_agents(const problems::CompiledGame& g) {
  std::vector<std::pair<int, int>> pairs;
  auto ws = g.make_workspace();
  const int N = static_cast<int>(g.num_agents());
  for (int i = 0; i < N; ++i) {
    for (int j = i + 1; j < N; ++j) {
      const auto p = swap_permutation(g, i, j);
      if (p.empty()) continue;
      bool same = true;
      std::mt19937_64 rng(12345);
      std::normal_distribution<double> nd(0.0, 1.0);
      for (int trial = 0; trial < 3 && same; ++trial) {
        std::vector<double> x(g.num_variables());
        for (auto& v : x) v = nd(rng);
        const auto y = permuted(x, p);
        std::vector<double> fx(g.num_objectives()), fy(fx.size()), cx(g.num_constraints()),
            cy(cx.size());
        g.evaluate(x, fx, cx, ws);
        g.evaluate(y, fy, cy, ws);
        auto close = [](double a, double b) {
          return std::abs(a - b) <= 1e-10 * std::max(1.0, std::abs(a));
        };
        if (g.is_team_game()) {
          same = close(fx[0], fy[0]);
        } else {
          std::swap(fy[static_cast<size_t>(i)], fy[static_cast<size_t>(j)]);
          for (size_t k = 0; k < fx.size(); ++k) same = same && close(fx[k], fy[k]);
        }
        std::sort(cx.begin(), cx.end());
        std::sort(cy.begin(), cy.end());
        for (size_t k = 0; k < cx.size(); ++k) same = same && close(cx[k], cy[k]);
      }
      if (same) pairs.emplace_back(i, j);
    }
  }
  return pairs;
}

MultistartResult run_multistart(const problems::CompiledGame& g, const MultistartSettings& s,
                                const std::function<void(int, int)>& progress) {
  const auto start_time = std::chrono::steady_clock::now();
  MultistartResult out;
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  out.threads_used = std::min(s.threads > 0 ? s.threads : hw, s.starts);
  std::vector<SemismoothNewtonResult> results(static_cast<size_t>(s.starts));
  std::atomic<int> next{0};
  int done = 0;
  std::mutex progress_mutex;
  auto worker = [&] {
    GameMcp mcp(g);  // one per thread: it owns the evaluation workspace
    for (int i; (i = next.fetch_add(1)) < s.starts;) {
      results[static_cast<size_t>(i)] =
          solve_semismooth_newton(mcp, start_point(g, s, i), s.newton);
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(++done, s.starts);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < out.threads_used; ++t) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();

  // Merge in start order: deterministic whatever the scheduling was.
  const int n = static_cast<int>(g.num_variables());
  auto ws = g.make_workspace();
  out.solution_of_start.assign(static_cast<size_t>(s.starts), -1);
  for (int i = 0; i < s.starts; ++i) {
    SemismoothNewtonResult& r = results[static_cast<size_t>(i)];
    if (r.status != SolveStatus::Solved) {
      ++out.failures_by_status[to_string(r.status)];
      continue;
    }
    ++out.converged;
    int id = -1;
    for (size_t k = 0; k < out.solutions.size() && id < 0; ++k) {
      const auto& sol = out.solutions[k];
      if (distance(r.z, sol.z, n) <=
          s.duplicate_tolerance * std::max(1.0, sol.z.head(n).lpNorm<Eigen::Infinity>()))
        id = static_cast<int>(k);
    }
    if (id < 0) {
      DistinctSolution sol;
      sol.z = r.z;
      sol.first_start = i;
      std::vector<double> x(r.z.data(), r.z.data() + n), f(g.num_objectives()),
          c(g.num_constraints());
      g.evaluate(x, f, c, ws);
      for (size_t a = 0; a < g.num_agents(); ++a)
        sol.agent_costs.push_back(f[static_cast<size_t>(g.objective_of(static_cast<int>(a)))]);
      sol.team_cost = 0.0;
      for (double v : f) sol.team_cost += v;
      sol.solve = std::move(r);
      id = static_cast<int>(out.solutions.size());
      out.solutions.push_back(std::move(sol));
    }
    ++out.solutions[static_cast<size_t>(id)].hits;
    out.solution_of_start[static_cast<size_t>(i)] = id;
  }

  out.interchangeable_agents = interchangeable_agents(g);
  for (const auto& [a, b] : out.interchangeable_agents) {
    const auto p = swap_permutation(g, a, b);
    for (auto& sol : out.solutions) {
      std::vector<double> x(sol.z.data(), sol.z.data() + n);
      const auto y = permuted(x, p);
      const Eigen::VectorXd ye = Eigen::Map<const Eigen::VectorXd>(y.data(), n);
      for (size_t k = 0; k < out.solutions.size(); ++k) {
        const auto& other = out.solutions[k];
        if ((ye - other.z.head(n)).lpNorm<Eigen::Infinity>() <=
                s.duplicate_tolerance * std::max(1.0, other.z.head(n).lpNorm<Eigen::Infinity>()) &&
            std::find(sol.mirrors.begin(), sol.mirrors.end(), static_cast<int>(k)) ==
                sol.mirrors.end())
          sol.mirrors.push_back(static_cast<int>(k));
      }
    }
  }
  out.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return out;
}

}  // namespace coordkit::solvers
