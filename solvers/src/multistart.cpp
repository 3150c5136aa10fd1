#include "coordkit/solvers/multistart.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>

#include "coordkit/solvers/exchange.hpp"
#include "coordkit/solvers/game_mcp.hpp"
#include "coordkit/solvers/infeasibility.hpp"
#include "coordkit/solvers/interior_point_rescue.hpp"
#include "coordkit/solvers/mersenne_twister.hpp"
#include "coordkit/solvers/parallel_for.hpp"
#include "coordkit/solvers/result_codec.hpp"
#include "coordkit/solvers/seed_sequence.hpp"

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

// The seeds of start i's numbers: std::mt19937_64's from std::seed_seq's words of these.
SeedSequence seeds(std::uint64_t seed, int i) {
  return {static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
          static_cast<std::uint32_t>(i), 0x636f6f72u};
}

MersenneTwister64 stream(std::uint64_t seed, int i) {
  SeedSequence seq = seeds(seed, i);
  return MersenneTwister64(seq);
}

// Starts seeded this many at a time (SeedSequence::generate_lanes).
constexpr std::size_t kSeedLanes = 16;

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
// Variables correspond by (name, stage) when the two agents have the same variable names, and
// in order otherwise (the paper's static game: a.x <-> b.y); kind and bounds must agree.
std::vector<int> swap_permutation(const problems::CompiledGame& g, int i, int j) {
  const auto& vi = g.agent_variables(i);
  const auto& vj = g.agent_variables(j);
  if (vi.size() != vj.size()) return {};
  std::map<std::pair<std::string, int>, int> by_name;
  for (int v : vj) {
    const auto& b = g.variables()[static_cast<size_t>(v)];
    by_name[{b.name, b.stage}] = v;
  }
  bool same_names = true;
  for (int v : vi) {
    const auto& a = g.variables()[static_cast<size_t>(v)];
    same_names = same_names && by_name.count({a.name, a.stage});
  }
  std::vector<int> p(g.num_variables());
  for (size_t k = 0; k < p.size(); ++k) p[k] = static_cast<int>(k);
  for (size_t k = 0; k < vi.size(); ++k) {
    const auto& a = g.variables()[static_cast<size_t>(vi[k])];
    const int partner = same_names ? by_name.at({a.name, a.stage}) : vj[k];
    const auto& b = g.variables()[static_cast<size_t>(partner)];
    if (a.stage != b.stage || a.kind != b.kind || a.bounds.lower != b.bounds.lower ||
        a.bounds.upper != b.bounds.upper)
      return {};
    p[static_cast<size_t>(vi[k])] = partner;
    p[static_cast<size_t>(partner)] = vi[k];
  }
  return p;
}

std::vector<double> permuted(const std::vector<double>& x, const std::vector<int>& p) {
  std::vector<double> y(x.size());
  for (size_t k = 0; k < x.size(); ++k) y[static_cast<size_t>(p[k])] = x[k];
  return y;
}

// Constraint permutation that goes with the variable permutation p swapping agents i and j:
// c(P x) is c(x) reordered, q[j] the index of constraint j's image. Matched by value at a random
// point (generic values are distinct), one to one, between constraints of the same kind whose
// owners correspond (private to i <-> private to j, shared <-> shared). Empty when none exists.
std::vector<int> constraint_permutation(const problems::CompiledGame& g, const std::vector<int>& p,
                                        int i, int j) {
  const size_t m = g.num_constraints();
  std::vector<int> q(m, -1);
  if (m == 0) return q;
  auto ws = g.make_workspace();
  std::mt19937_64 rng(4242);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::vector<double> x(g.num_variables());
  for (auto& v : x) v = nd(rng);
  const auto y = permuted(x, p);
  std::vector<double> f(g.num_objectives()), cx(m), cy(m);
  g.evaluate(x, f, cx, ws);
  g.evaluate(y, f, cy, ws);
  auto image_owner = [&](int o) { return o == i ? j : o == j ? i : o; };
  std::vector<char> used(m, 0);
  for (size_t r = 0; r < m; ++r) {
    const auto& cr = g.constraints()[r];
    for (size_t k = 0; k < m && q[r] < 0; ++k) {
      const auto& ck = g.constraints()[k];
      if (!used[k] && ck.kind == cr.kind && ck.owner == image_owner(cr.owner) &&
          std::abs(cy[r] - cx[k]) <= 1e-10 * std::max(1.0, std::abs(cx[k]))) {
        q[r] = static_cast<int>(k);
        used[k] = 1;
      }
    }
    if (q[r] < 0) return {};
  }
  return q;
}

}  // namespace

void follow_dynamics(const problems::CompiledGame& g, std::span<double> x) {
  if (g.formulation() != problems::Formulation::Constrained) return;
  // One pass of the compiled roll-out: O(T) (a constraint evaluation per stage was O(T^2)).
  auto ws = g.make_workspace();
  const std::vector<double> drawn(x.begin(), x.end());
  g.follow_dynamics(x, ws);
  // Dynamics that blow up from these controls: keep the drawn states instead.
  if (!std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); }))
    std::copy(drawn.begin(), drawn.end(), x.begin());
}

Eigen::VectorXd start_point(const problems::CompiledGame& g, const MultistartSettings& s, int i) {
  return StartSampler(g, s).point(i);
}

StartSampler::StartSampler(const problems::CompiledGame& game, const MultistartSettings& s)
    : game_(game), settings_(s), scales_(scales(game, s.distribution)) {}

Eigen::VectorXd StartSampler::point(int i) const {
  MersenneTwister64 rng = stream(settings_.seed, i);
  return draw(rng, i);
}

std::vector<Eigen::VectorXd> StartSampler::points(std::span<const int> indices) const {
  std::vector<Eigen::VectorXd> z(indices.size());
  std::vector<std::uint32_t> words(MersenneTwister64::kSeedWords * kSeedLanes);
  for (size_t first = 0; first < indices.size(); first += kSeedLanes) {
    const size_t count = std::min(kSeedLanes, indices.size() - first);
    std::vector<SeedSequence> seq;  // a short batch repeats its last start
    for (size_t l = 0; l < kSeedLanes; ++l)
      seq.push_back(seeds(settings_.seed, indices[first + std::min(l, count - 1)]));
    std::array<const SeedSequence*, kSeedLanes> lanes;
    for (size_t l = 0; l < kSeedLanes; ++l) lanes[l] = &seq[l];
    SeedSequence::generate_lanes<kSeedLanes>(lanes.data(), words.data(),
                                             MersenneTwister64::kSeedWords);
    for (size_t l = 0; l < count; ++l) {
      MersenneTwister64 rng(words.data() + l, kSeedLanes);
      z[first + l] = draw(rng, indices[first + l]);
    }
  }
  return z;
}

Eigen::VectorXd StartSampler::draw(MersenneTwister64& rng, int i) const {
  const problems::CompiledGame& g = game_;
  const MultistartSettings& s = settings_;
  const auto& sc = scales_;
  const int n = static_cast<int>(g.num_variables());
  Eigen::VectorXd z = Eigen::VectorXd::Zero(n + static_cast<int>(g.num_constraints()));
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const auto& centres = s.distribution.centres;
  const Eigen::VectorXd* centre =
      centres.empty() ? nullptr : &centres[static_cast<size_t>(i) % centres.size()];
  if (centre && centre->size() != z.size())
    throw std::invalid_argument("start centre of size " + std::to_string(centre->size()) +
                                ", the problem has " + std::to_string(z.size()) + " unknowns");
  for (int v = 0; v < n; ++v) {
    const double r =
        s.distribution.kind == StartDistribution::Kind::Normal ? normal(rng) : uniform(rng);
    const auto& b = g.variables()[static_cast<size_t>(v)].bounds;
    z(v) = std::clamp((centre ? (*centre)(v) : 0.0) + sc[static_cast<size_t>(v)] * r, b.lower,
                      b.upper);
  }
  if (s.distribution.states_follow_dynamics) follow_dynamics(g, std::span<double>(z.data(), n));
  for (size_t j = 0; j < g.num_constraints(); ++j) {
    const long k = n + static_cast<long>(j);
    const bool inequality = g.constraints()[j].kind == problems::ConstraintKind::Inequality;
    const double r =
        s.distribution.multiplier_scale > 0 ? s.distribution.multiplier_scale * normal(rng) : 0.0;
    if (centre)
      z(k) = inequality ? std::max(0.0, (*centre)(k) + r) : (*centre)(k) + r;
    else
      z(k) = inequality ? std::abs(r) : r;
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
      }
      // The constraints must map onto each other one to one, kind and owner included.
      if (same && (g.num_constraints() == 0 || !constraint_permutation(g, p, i, j).empty()))
        pairs.emplace_back(i, j);
    }
  }
  return pairs;
}

namespace {

// Why a start failed, in the words of failures_by_status: the solver's status, or what the end
// point shows: "diverging" (the iterate left every sensible scale) or "locally infeasible" (the
// constraints' violation is at a positive local minimum there: infeasibility.hpp).
std::string failure_of(const problems::CompiledGame& g, const SemismoothNewtonResult& r,
                       InfeasibilityTest& test) {
  const auto n = static_cast<Eigen::Index>(g.num_variables());
  if (r.z.size() < n) return to_string(r.status);
  const Eigen::VectorXd x = r.z.head(n);
  if (!x.allFinite() || x.lpNorm<Eigen::Infinity>() > kDivergedScale) return kDiverging;
  test = local_infeasibility(g, x);
  return test.locally_infeasible ? kLocallyInfeasible : to_string(r.status);
}

std::vector<SemismoothNewtonResult> solve_starts(const problems::CompiledGame& g,
                                                 const MultistartSettings& s, int begin, int end,
                                                 int& threads,
                                                 const std::function<void(int, int)>& progress,
                                                 int total, std::vector<std::string>& failures,
                                                 std::vector<InfeasibilityTest>& tests) {
  std::vector<SemismoothNewtonResult> results(static_cast<size_t>(end - begin));
  failures.assign(results.size(), "");
  tests.assign(results.size(), {});
  const ProcessGroup* d = s.processes;
  const std::vector<size_t> share = my_share(d, static_cast<size_t>(begin), results.size());
  // Progress counts this process's starts as if every process kept the same pace.
  const int processes = process_count(d);
  int done = begin;
  std::mutex progress_mutex;
  // Per thread: the MCP (it owns the evaluation workspace) and the solvers, set up once.
  struct Solvers {
    explicit Solvers(const problems::CompiledGame& g, const SemismoothNewtonSettings& s)
        : mcp(g), restarting(mcp, s), plain(mcp, s) {}
    GameMcp mcp;
    RestartingSolver restarting;
    SemismoothNewtonSolver plain;
  };
  // The starts first, seeded several at a time (StartSampler::points) on the threads.
  const StartSampler sampler(g, s);
  std::vector<int> indices(share.size());
  for (size_t j = 0; j < share.size(); ++j) indices[j] = begin + static_cast<int>(share[j]);
  std::vector<Eigen::VectorXd> starts(share.size());
  const size_t batches = (share.size() + kSeedLanes - 1) / kSeedLanes;
  parallel_for(
      batches, std::min(threads, std::max<int>(1, static_cast<int>(batches))), [] { return 0; },
      [&](int, size_t b) {
        const size_t first = b * kSeedLanes, count = std::min(kSeedLanes, share.size() - first);
        auto z = sampler.points(std::span<const int>(indices).subspan(first, count));
        for (size_t l = 0; l < count; ++l) starts[first + l] = std::move(z[l]);
      });
  threads = parallel_for(
      share.size(), std::min(threads, std::max<int>(1, static_cast<int>(share.size()))),
      [&] { return std::make_unique<Solvers>(g, random_start_settings(s.newton)); },
      [&](const std::unique_ptr<Solvers>& t, size_t j) {
        const size_t k = share[j];
        if (s.cancelled()) {
          failures[k] = to_string(SolveStatus::NotRun);
          return;
        }
        const Eigen::VectorXd& z0 = starts[j];
        results[k] = s.restart_on_failure ? t->restarting.solve(z0) : t->plain.solve(z0);
        if (results[k].status != SolveStatus::Solved && s.interior_point_rescue)
          results[k] = interior_point_rescue(g, t->plain, z0, std::move(results[k]));
        if (results[k].status != SolveStatus::Solved)
          failures[k] = failure_of(g, results[k], tests[k]);
        if (progress) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          done += processes;
          progress(std::min(done, end), total);
        }
      });
  exchange(
      d, static_cast<size_t>(begin), results.size(),
      [&](ByteWriter& w, size_t k) {
        w.put(results[k]);
        w.put(failures[k]);
        w.put(tests[k]);
      },
      [&](ByteReader& r, size_t k) {
        results[k] = r.get_result();
        failures[k] = r.get_string();
        tests[k] = r.get_test();
      });
  return results;
}

}  // namespace

int add_solution(const problems::CompiledGame& g, const MultistartSettings& s,
                 MultistartResult& out, SemismoothNewtonResult&& r, const std::string& origin,
                 int start) {
  const int n = static_cast<int>(g.num_variables());
  for (size_t k = 0; k < out.solutions.size(); ++k) {
    const auto& sol = out.solutions[k];
    if (distance(r.z, sol.z, n) <=
        s.duplicate_tolerance * std::max(1.0, sol.z.head(n).lpNorm<Eigen::Infinity>()))
      return static_cast<int>(k);
  }
  DistinctSolution sol;
  sol.z = r.z;
  sol.first_start = start;
  sol.origin = origin;
  auto ws = g.make_workspace();
  std::vector<double> x(r.z.data(), r.z.data() + n), f(g.num_objectives()), c(g.num_constraints());
  g.evaluate(x, f, c, ws);
  for (size_t a = 0; a < g.num_agents(); ++a)
    sol.agent_costs.push_back(f[static_cast<size_t>(g.objective_of(static_cast<int>(a)))]);
  sol.team_cost = g.team_cost(f);
  // A root of F where a cost is not finite (log of a negative number whose derivative is finite,
  // say) is no solution: its cost would poison fbar and the coordination problem.
  if (!std::isfinite(sol.team_cost) || !std::all_of(sol.agent_costs.begin(), sol.agent_costs.end(),
                                                    [](double v) { return std::isfinite(v); }))
    return -1;
  sol.solve = std::move(r);
  out.solutions.push_back(std::move(sol));
  return static_cast<int>(out.solutions.size()) - 1;
}

std::pair<SemismoothNewtonResult, int> add_given_start(const problems::CompiledGame& g,
                                                       const MultistartSettings& s,
                                                       RestartingSolver& solver,
                                                       const Eigen::VectorXd& z0,
                                                       MultistartResult& out) {
  const auto n = static_cast<Eigen::Index>(g.num_variables() + g.num_constraints());
  if (z0.size() != n)
    throw std::invalid_argument("a given start has " + std::to_string(z0.size()) +
                                " entries, the MCP has " + std::to_string(n));
  SemismoothNewtonResult r = solver.solve(z0);
  if (r.status != SolveStatus::Solved && s.interior_point_rescue) {
    const GameMcp mcp(g);
    SemismoothNewtonSolver newton(mcp, s.newton);
    r = interior_point_rescue(g, newton, z0, std::move(r));
  }
  if (r.status != SolveStatus::Solved) return {std::move(r), -1};
  const int id = add_solution(g, s, out, SemismoothNewtonResult(r), "given start", -1);
  if (id >= 0) ++out.solutions[static_cast<size_t>(id)].hits;
  return {std::move(r), id};
}

// Starts solved between two merges (a chunk's results, z included, are held at once).
constexpr int kStartsPerChunk = 4096;

void merge_starts(const problems::CompiledGame& g, const MultistartSettings& s, int begin,
                  std::vector<SemismoothNewtonResult>& results,
                  const std::vector<std::string>& failures, MultistartResult& out);

void add_starts(const problems::CompiledGame& g, const MultistartSettings& s, int end,
                MultistartResult& out, const std::function<void(int, int)>& progress, int total) {
  const int begin = static_cast<int>(out.solution_of_start.size());
  if (end <= begin) return;
  const int wanted = usable_threads(s.threads);
  // Chunks of starts, each merged before the next is solved: the results held at once (each
  // with its z) stay bounded for any number of starts; the merge order, and so the outcome, is
  // that of one pass.
  for (int chunk = begin, chunk_end; chunk < end; chunk = chunk_end) {
    chunk_end = chunk + std::min(kStartsPerChunk, end - chunk);
    // The threads that ran (fewer when the system could not create them all).
    int threads = std::max(out.threads_used, std::min(wanted, chunk_end - chunk));
    std::vector<std::string> failures;
    std::vector<InfeasibilityTest> tests;
    auto results = solve_starts(g, s, chunk, chunk_end, threads, progress, total, failures, tests);
    out.threads_used = std::max(out.threads_used, threads);
    for (size_t k = 0; k < tests.size(); ++k)
      if (tests[k].locally_infeasible && out.first_infeasible_start < 0) {
        out.first_infeasible_start = chunk + static_cast<int>(k);
        out.first_infeasible = tests[k];
      }
    merge_starts(g, s, chunk, results, failures, out);
    if (s.on_progress) s.on_progress(out);
  }
}

void merge_starts(const problems::CompiledGame& g, const MultistartSettings& s, int begin,
                  std::vector<SemismoothNewtonResult>& results,
                  const std::vector<std::string>& failures, MultistartResult& out) {
  // Merge in start order: deterministic whatever the scheduling was.
  const int end = begin + static_cast<int>(results.size());
  for (int i = begin; i < end; ++i) {
    SemismoothNewtonResult& r = results[static_cast<size_t>(i - begin)];
    if (r.status != SolveStatus::Solved) {
      ++out.failures_by_status[failures[static_cast<size_t>(i - begin)]];
      out.solution_of_start.push_back(-1);
      continue;
    }
    const bool restarted = r.restarted;
    const size_t before = out.solutions.size();
    const int id = add_solution(g, s, out, std::move(r), "multistart", i);
    if (id < 0) {
      ++out.failures_by_status[kNonFiniteCost];
      out.solution_of_start.push_back(-1);
      continue;
    }
    ++out.converged;
    if (restarted) ++out.rescued_by_restart;
    ++out.solutions[static_cast<size_t>(id)].hits;
    out.solution_of_start.push_back(id);
    if (out.solutions.size() != before)
      out.discovery.emplace_back(i + 1, static_cast<int>(out.solutions.size()));
  }
}

void link_mirrors(const problems::CompiledGame& g, const MultistartSettings& s,
                  MultistartResult& out) {
  const int n = static_cast<int>(g.num_variables());
  out.interchangeable_agents = interchangeable_agents(g);
  for (auto& sol : out.solutions) sol.mirrors.clear();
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
}

int complete_symmetry(const problems::CompiledGame& g, const MultistartSettings& s,
                      MultistartResult& out) {
  const int n = static_cast<int>(g.num_variables());
  int added = 0;
  GameMcp mcp(g);
  for (const auto& [a, b] : interchangeable_agents(g)) {
    const auto p = swap_permutation(g, a, b);
    const auto q = constraint_permutation(g, p, a, b);
    if (g.num_constraints() > 0 && q.empty()) continue;
    const size_t known = out.solutions.size();
    for (size_t k = 0; k < known; ++k) {
      const Eigen::VectorXd& z = out.solutions[k].z;
      Eigen::VectorXd w = Eigen::VectorXd::Zero(z.size());
      for (int v = 0; v < n; ++v) w(p[static_cast<size_t>(v)]) = z(v);
      for (size_t j = 0; j < q.size(); ++j) w(n + q[j]) = z(n + static_cast<long>(j));
      auto r = solve_semismooth_newton(mcp, w, s.newton);  // a polish: w is a root up to rounding
      ++out.symmetry_solves;
      if (r.status != SolveStatus::Solved) continue;
      const size_t before = out.solutions.size();
      add_solution(g, s, out, std::move(r), "mirror", -1);
      added += out.solutions.size() != before ? 1 : 0;
    }
  }
  return added;
}

MultistartResult run_multistart(const problems::CompiledGame& g, const MultistartSettings& s,
                                const std::function<void(int, int)>& progress) {
  const auto start_time = std::chrono::steady_clock::now();
  MultistartResult out;
  if (s.resume_from) {
    out = *s.resume_from;
    out.threads_used = 1;  // this run's threads, not those of the run that stopped
  } else {
    out.discovery.emplace_back(0, 0);
  }
  out.ranks = process_count(s.processes);
  const int cap = s.until_stable ? std::max(s.starts, s.max_starts) : s.starts;
  add_starts(g, s, s.starts, out, progress, cap);
  // --until-stable: further rounds of the same size until one finds nothing new. Round k covers
  // starts [k starts, (k + 1) starts); a resumed search may be inside one.
  while (s.until_stable && !out.stable) {
    const int done = static_cast<int>(out.solution_of_start.size());
    const bool under_way = out.round_begin_solutions >= 0;
    if (done >= cap && !under_way) break;
    if (!under_way) out.round_begin_solutions = static_cast<int>(out.solutions.size());
    const int end = under_way && done % s.starts == 0 ? done : (done / s.starts + 1) * s.starts;
    add_starts(g, s, std::min(cap, end), out, progress, cap);
    ++out.rounds;
    out.stable = static_cast<int>(out.solutions.size()) == out.round_begin_solutions;
    out.round_begin_solutions = -1;
    if (s.on_progress) s.on_progress(out);
  }
  if (s.symmetry_completion) out.mirror_solutions_added = complete_symmetry(g, s, out);
  link_mirrors(g, s, out);
  std::vector<int> hits;
  for (const auto& sol : out.solutions) hits.push_back(sol.hits);
  out.good_turing = good_turing(hits, out.converged);
  out.discovery.emplace_back(static_cast<int>(out.solution_of_start.size()),
                             static_cast<int>(out.solutions.size()));
  out.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return out;
}

double good_turing(const std::vector<int>& hits, int converged) {
  if (converged <= 0) return 1.0;
  const auto singletons = std::count(hits.begin(), hits.end(), 1);
  return static_cast<double>(singletons) / converged;
}

std::string DeflationSettings::validate() const {
  if (starts < 0) return "deflation starts must be >= 0";
  if (!(power > 0)) return "deflation power must be > 0";
  if (!(shift >= 0)) return "deflation shift must be >= 0";
  if (max_deflations < 1) return "max_deflations must be >= 1";
  if (round < 1) return "deflation round must be >= 1";
  return {};
}

DeflationStats run_deflation(const problems::CompiledGame& g, const MultistartSettings& s,
                             const DeflationSettings& d, MultistartResult& out) {
  std::vector<int> indices(static_cast<size_t>(std::max(0, d.starts)));
  for (size_t i = 0; i < indices.size(); ++i) indices[i] = static_cast<int>(i);
  return run_deflation_from(g, s, d, StartSampler(g, s).points(indices), out);
}

namespace {

// One step of a deflated search: a deflated solve from z0 with `roots` deflated, then the
// undeflated polish of what it found.
struct DeflatedStep {
  SemismoothNewtonResult root;  // the polished root when `found`
  int solves = 0;
  bool found = false, polish_failed = false;
};

DeflatedStep deflated_step(const problems::CompiledGame& g, const Mcp& mcp,
                           const MultistartSettings& s, const DeflationSettings& d,
                           const Eigen::VectorXd& z0, const std::vector<Eigen::VectorXd>& roots) {
  DeflatedStep out;
  Deflation deflation;
  deflation.power = d.power;
  deflation.shift = d.shift;
  deflation.dimensions = d.all_variables ? -1 : static_cast<int>(g.num_variables());
  deflation.roots = roots;
  auto r = solve_semismooth_newton(mcp, z0, s.newton, &deflation);
  ++out.solves;
  if (r.status != SolveStatus::Solved && d.fallback && roots.size() <= 1) {
    // A second try with a milder deflation (p = 1) and the monotone line search while only
    // one root is known: Kojima-Shindo needs it from its standard start; later on it costs
    // more solves than it finds roots (measured on the closed-form 27-root system).
    Deflation mild = deflation;
    mild.power = 1.0;
    SemismoothNewtonSettings monotone = s.newton;
    monotone.nonmonotone_memory = 1;
    r = solve_semismooth_newton(mcp, z0, monotone, &mild);
    ++out.solves;
  }
  if (r.status != SolveStatus::Solved) return out;
  // Confirm with the undeflated solver from the deflated root.
  out.root = solve_semismooth_newton(mcp, r.z, s.newton);
  ++out.solves;
  out.polish_failed = out.root.status != SolveStatus::Solved;
  out.found = !out.polish_failed;
  return out;
}

}  // namespace

DeflationStats run_deflation_from(const problems::CompiledGame& g, const MultistartSettings& s,
                                  const DeflationSettings& d,
                                  const std::vector<Eigen::VectorXd>& starts,
                                  MultistartResult& out) {
  // Each start runs a deflated search: step after step, each deflating every root known, until
  // a step fails or returns to a known root, or max_deflations. The searches of the first
  // `round` starts still running take one step each in parallel (threads, processes) with the
  // roots known when the round began; the steps are merged in start order, and a search whose
  // step found nothing new ends. round = 1 is one search after the other.
  DeflationStats st;
  const ProcessGroup* group = s.processes;
  const size_t round = static_cast<size_t>(std::max(1, d.round));
  std::vector<size_t> running;  // start indices, in order
  std::vector<int> steps(starts.size(), 0);
  size_t next = 0;
  while (!s.cancelled()) {
    while (running.size() < round && next < starts.size()) {
      running.push_back(next++);
      ++st.starts;
    }
    if (running.empty()) break;
    std::vector<Eigen::VectorXd> known;
    for (const auto& sol : out.solutions) known.push_back(sol.z);
    std::vector<DeflatedStep> step(running.size());
    const std::vector<size_t> share = my_share(group, 0, running.size());
    parallel_for(
        share.size(), usable_threads(s.threads), [&] { return std::make_unique<GameMcp>(g); },
        [&](const std::unique_ptr<GameMcp>& mcp, size_t j) {
          const size_t k = share[j];
          step[k] = deflated_step(g, *mcp, s, d, starts[running[k]], known);
        });
    exchange(
        group, 0, running.size(),
        [&](ByteWriter& w, size_t k) {
          w.put(step[k].solves);
          w.put(step[k].found);
          w.put(step[k].polish_failed);
          if (step[k].found) w.put(step[k].root);
        },
        [&](ByteReader& r, size_t k) {
          step[k].solves = r.get<int>();
          step[k].found = r.get<bool>();
          step[k].polish_failed = r.get<bool>();
          if (step[k].found) step[k].root = r.get_result();
        });
    std::vector<size_t> still;
    for (size_t k = 0; k < running.size(); ++k) {
      st.solves += step[k].solves;
      st.polish_failed += step[k].polish_failed ? 1 : 0;
      if (!step[k].found) continue;
      const size_t before = out.solutions.size();
      const int id = add_solution(g, s, out, std::move(step[k].root), "deflation", -1);
      // Back at a root it deflated (or a cost that is not finite): this search ends. A root
      // that an earlier search of the same round found first is new to it: it goes on.
      if (id < 0 || static_cast<size_t>(id) < known.size()) continue;
      if (out.solutions.size() != before) {
        ++st.found;
        st.discovery.emplace_back(st.solves, static_cast<int>(out.solutions.size()));
      }
      if (++steps[running[k]] < d.max_deflations) still.push_back(running[k]);
    }
    running = std::move(still);
  }
  return st;
}

}  // namespace coordkit::solvers
