// One compiled game evaluated from many threads gives bit-identical results.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "coordkit/interval/analysis.hpp"
#include "coordkit/problems/compiled_game.hpp"
#include "coordkit/problems/loader.hpp"
#include "coordkit/solvers/game_mcp.hpp"
#include "coordkit/solvers/multistart.hpp"
#include "coordkit/solvers/parallel_for.hpp"
#include "test_support.hpp"

namespace cp = coordkit::problems;

namespace {
std::vector<double> everything(const cp::CompiledGame& g, const std::vector<double>& x,
                               const std::vector<double>& y, cp::CompiledGame::Workspace& ws) {
  std::vector<double> f(g.num_objectives()), c(g.num_constraints()), gv(g.gradient_pattern().nnz()),
      jv(g.jacobian_pattern().nnz()), hv(g.hessian_pattern().nnz());
  g.evaluate(x, f, c, ws);
  g.first_derivatives(x, gv, jv, ws);
  g.lagrangian_hessian(0, x, y, hv, ws);
  std::vector<double> z(x), F(g.mcp_dimension()), J(g.mcp_jacobian_pattern().nnz());
  z.insert(z.end(), y.begin(), y.end());
  g.mcp_function(z, F, ws);
  g.mcp_jacobian(z, J, ws);
  std::vector<double> out = f;
  for (const auto* v : {&c, &gv, &jv, &hv, &F, &J}) out.insert(out.end(), v->begin(), v->end());
  return out;
}
}  // namespace

TEST(ThreadSafety, ManyThreadsGiveBitIdenticalResults) {
  for (const char* file : {"paper/dynamic_T10.yaml", "robots/swap_2d.yaml"}) {
    SCOPED_TRACE(file);
    const cp::CompiledGame g = cp::compile(cp::load_game(coordkit::test::data_path(file)));
    std::vector<std::vector<double>> points, mults, expected;
    for (unsigned s = 0; s < 16; ++s) {
      points.push_back(coordkit::test::random_point(g.num_variables(), s));
      mults.push_back(coordkit::test::random_point(g.num_constraints(), s + 50));
      auto ws = g.make_workspace();
      expected.push_back(everything(g, points.back(), mults.back(), ws));
    }
    std::vector<int> mismatches(8, 0);
    std::vector<std::thread> threads;
    for (int t = 0; t < 8; ++t) {
      threads.emplace_back([&, t] {
        auto ws = g.make_workspace();
        for (int rep = 0; rep < 200; ++rep) {
          const size_t k = static_cast<size_t>((rep * 7 + t) % 16);
          const auto got = everything(g, points[k], mults[k], ws);
          if (got.size() != expected[k].size() ||
              std::memcmp(got.data(), expected[k].data(), got.size() * sizeof(double)) != 0)
            ++mismatches[static_cast<size_t>(t)];
        }
      });
    }
    for (auto& th : threads) th.join();
    for (int m : mismatches) EXPECT_EQ(m, 0);
  }
}

// The analysis classifies its solutions on the multistart's threads: the verdicts, their evidence
// and p* are bit-identical for 1 and 4 threads.
TEST(ThreadSafety, ClassificationDoesNotDependOnTheThreadCount) {
  const cp::CompiledGame g =
      cp::compile(cp::load_game(coordkit::test::data_path("robots/merge_general_sum.yaml")));
  coordkit::interval::AnalysisSettings one, four;
  one.multistart.starts = four.multistart.starts = 40;
  one.multistart.threads = 1;
  four.multistart.threads = 4;
  const auto a = coordkit::interval::run_analysis(g, one);
  const auto b = coordkit::interval::run_analysis(g, four);
  ASSERT_GE(a.classified.size(), 2u);
  ASSERT_EQ(a.classified.size(), b.classified.size());
  for (size_t k = 0; k < a.classified.size(); ++k) {
    const auto &x = a.classified[k], &y = b.classified[k];
    EXPECT_EQ(x.verdict.solution_class, y.verdict.solution_class) << "solution " << k;
    EXPECT_EQ(x.verdict.full.min_eigenvalue, y.verdict.full.min_eigenvalue) << "solution " << k;
    EXPECT_EQ(x.maximal_sets, y.maximal_sets) << "solution " << k;
    EXPECT_EQ(x.maximal_min_eigenvalues, y.maximal_min_eigenvalues) << "solution " << k;
  }
  ASSERT_EQ(a.intervals.size(), b.intervals.size());
  for (size_t k = 0; k < a.intervals.size(); ++k) EXPECT_EQ(a.intervals[k].p, b.intervals[k].p);
}

// The thread pool: every index once, each thread's own state, and an exception from a worker
// thread rethrown on the caller (the first in index order) instead of terminating the program.
TEST(ThreadSafety, ParallelForRethrowsAWorkersException) {
  std::vector<int> seen(100, 0);
  std::atomic<int> states{0};
  coordkit::solvers::parallel_for(
      seen.size(), 4, [&] { return ++states; }, [&](int, size_t i) { ++seen[i]; });
  for (int v : seen) EXPECT_EQ(v, 1);
  EXPECT_GE(states.load(), 1);
  EXPECT_LE(states.load(), 4);
  try {
    coordkit::solvers::parallel_for(
        seen.size(), 4, [] { return 0; },
        [&](int, size_t i) {
          if (i == 7 || i == 60) throw std::runtime_error("index " + std::to_string(i));
        });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "index 7");
  }
}

// Starts are solved in chunks (4 096) and merged in start order: past a chunk boundary every
// start still lands on the solution that start reaches when solved on its own, the hits add up,
// and two thread counts agree start by start.
TEST(ThreadSafety, ChunkedStartsKeepEveryStartInOrder) {
  namespace cs = coordkit::solvers;
  const cp::CompiledGame g =
      cp::compile(cp::load_game(coordkit::test::data_path("paper/dynamic_T6.yaml")));
  cs::MultistartSettings s;
  s.starts = 4096 + 600;
  s.symmetry_completion = false;
  s.interior_point_rescue = false;
  s.threads = 2;
  const auto two = cs::run_multistart(g, s);
  s.threads = 1;
  const auto one = cs::run_multistart(g, s);
  ASSERT_EQ(two.solution_of_start.size(), static_cast<size_t>(s.starts));
  EXPECT_EQ(two.solution_of_start, one.solution_of_start);
  int hits = 0, converged = 0;
  for (const auto& sol : two.solutions) hits += sol.hits;
  for (int id : two.solution_of_start) converged += id >= 0 ? 1 : 0;
  EXPECT_EQ(hits, two.converged);
  EXPECT_EQ(converged, two.converged);
  const cs::GameMcp mcp(g);
  cs::RestartingSolver solver(mcp, cs::random_start_settings(s.newton));
  for (int i = 4086; i < 4106; ++i) {
    const auto r = solver.solve(cs::start_point(g, s, i));
    const int id = two.solution_of_start[static_cast<size_t>(i)];
    ASSERT_EQ(r.status == cs::SolveStatus::Solved, id >= 0) << "start " << i;
    if (id < 0) continue;
    const auto& z = two.solutions[static_cast<size_t>(id)].z;
    EXPECT_LT((r.z - z).lpNorm<Eigen::Infinity>(), 1e-6) << "start " << i;
  }
}

// The pool under an address-space limit that leaves room for a few thread stacks only: the
// threads the system cannot create are not used and every index is still done once (in a child
// process, so that the limit stays there).
TEST(ThreadSafety, ThreadsThatCannotBeCreatedAreNotUsed) {
#ifdef COORDKIT_SANITIZED
  GTEST_SKIP() << "a sanitizer's shadow memory alone exceeds the address-space limit";
#endif
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    rlimit limit{};
    getrlimit(RLIMIT_AS, &limit);
    limit.rlim_cur = 400ul << 20;
    setrlimit(RLIMIT_AS, &limit);
    std::vector<int> done(1000, 0);
    const int ran = coordkit::solvers::parallel_for(
        done.size(), 1000, [] { return 0; }, [&](int, size_t i) { ++done[i]; });
    const bool once = std::all_of(done.begin(), done.end(), [](int d) { return d == 1; });
    std::_Exit(once && ran > 1 && ran < 1000 ? 0 : 1);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}
