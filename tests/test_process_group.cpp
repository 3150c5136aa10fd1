// Searches shared between processes (solvers/process_group.hpp): K processes simulated by K
// threads of this test, whose all_gather meets at a rendezvous. Every process must end with
// exactly the outcome of one process alone: the same solutions (bit for bit), hits, solver
// records (sent between the processes as bytes) and classes.
#include <gtest/gtest.h>

#include <condition_variable>
#include <mutex>
#include <thread>

#include "coordkit/interval/analysis.hpp"
#include "coordkit/solvers/model_mcp.hpp"
#include "coordkit/solvers/problem_file.hpp"
#include "test_support.hpp"

namespace cs = coordkit::solvers;
namespace ci = coordkit::interval;

namespace {

// The meeting point of K simulated processes: each all_gather waits until all K have brought
// their block, then every one takes all of them.
class Rendezvous {
 public:
  explicit Rendezvous(int size) : size_(size), blocks_(static_cast<size_t>(size)) {}
  std::vector<std::string> exchange(int rank, const std::string& block) {
    std::unique_lock<std::mutex> lock(mutex_);
    const long generation = generation_;
    blocks_[static_cast<size_t>(rank)] = block;
    if (++arrived_ == size_) {
      result_ = blocks_;
      arrived_ = 0;
      ++generation_;
      changed_.notify_all();
    } else {
      changed_.wait(lock, [&] { return generation_ != generation; });
    }
    ++exchanges_;
    return result_;
  }
  long exchanges() const { return exchanges_; }

 private:
  int size_, arrived_ = 0;
  long generation_ = 0, exchanges_ = 0;
  std::vector<std::string> blocks_, result_;
  std::mutex mutex_;
  std::condition_variable changed_;
};

class SimulatedProcess : public cs::ProcessGroup {
 public:
  SimulatedProcess(Rendezvous& r, int rank, int size) : r_(r), rank_(rank), size_(size) {}
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  std::vector<std::string> all_gather(const std::string& block) const override {
    return r_.exchange(rank_, block);
  }

 private:
  Rendezvous& r_;
  int rank_, size_;
};

// run(group) on K simulated processes at once; the outcome of each.
template <class Result, class Run>
std::vector<Result> on_processes(int K, const Run& run) {
  Rendezvous rendezvous(K);
  std::vector<Result> out(static_cast<size_t>(K));
  std::vector<std::thread> processes;
  for (int rank = 0; rank < K; ++rank)
    processes.emplace_back([&, rank] {
      SimulatedProcess group(rendezvous, rank, K);
      out[static_cast<size_t>(rank)] = run(&group);
    });
  for (auto& p : processes) p.join();
  EXPECT_GT(rendezvous.exchanges(), 0);
  return out;
}

void expect_same_solve(const cs::SemismoothNewtonResult& a, const cs::SemismoothNewtonResult& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.z, b.z);  // bit for bit
  EXPECT_EQ(a.natural_residual, b.natural_residual);
  EXPECT_EQ(a.condition_names, b.condition_names);
  EXPECT_EQ(a.residual_per_condition, b.residual_per_condition);
  EXPECT_EQ(a.merit, b.merit);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.total_iterations, b.total_iterations);
  EXPECT_EQ(a.newton_steps, b.newton_steps);
  EXPECT_EQ(a.gradient_steps, b.gradient_steps);
  EXPECT_EQ(a.function_evaluations, b.function_evaluations);
  EXPECT_EQ(a.jacobian_evaluations, b.jacobian_evaluations);
  EXPECT_EQ(a.attempts, b.attempts);
  EXPECT_EQ(a.restarted, b.restarted);
  EXPECT_EQ(a.linear_solver, b.linear_solver);
  EXPECT_EQ(a.message, b.message);
}

void expect_same_analysis(const ci::Analysis& a, const ci::Analysis& b) {
  ASSERT_EQ(a.multistart.solutions.size(), b.multistart.solutions.size());
  for (size_t k = 0; k < a.multistart.solutions.size(); ++k) {
    const auto& s = a.multistart.solutions[k];
    const auto& t = b.multistart.solutions[k];
    EXPECT_EQ(s.hits, t.hits);
    EXPECT_EQ(s.origin, t.origin);
    EXPECT_EQ(s.first_start, t.first_start);
    EXPECT_EQ(s.team_cost, t.team_cost);
    expect_same_solve(s.solve, t.solve);
    EXPECT_EQ(a.classified[k].verdict.solution_class, b.classified[k].verdict.solution_class);
    EXPECT_EQ(a.classified[k].maximal_sets, b.classified[k].maximal_sets);
  }
  EXPECT_EQ(a.multistart.solution_of_start, b.multistart.solution_of_start);
  EXPECT_EQ(a.multistart.failures_by_status, b.multistart.failures_by_status);
  EXPECT_EQ(a.multistart.discovery, b.multistart.discovery);
  EXPECT_EQ(a.deflation.solves, b.deflation.solves);
  EXPECT_EQ(a.deflation.discovery, b.deflation.discovery);
  ASSERT_EQ(a.intervals.size(), b.intervals.size());
  for (size_t k = 0; k < a.intervals.size(); ++k) EXPECT_EQ(a.intervals[k].p, b.intervals[k].p);
}

}  // namespace

// The paper's T = 6 game, random starts and rounds of deflated searches, on 1, 2 and 3
// processes: each process's analysis is the single process's. Starts are more than a chunk
// (4096), so that the deal goes on across chunks (4096 % 3 = 1).
TEST(ProcessGroup, EveryProcessEndsWithTheOneProcessAnalysis) {
  const auto g = coordkit::test::compile_data("paper/dynamic_T6.yaml");
  ci::AnalysisSettings s;
  s.search = ci::Search::Both;
  s.multistart.starts = 4100;
  s.multistart.threads = 1;
  s.deflation.starts = 12;
  const ci::Analysis alone = ci::run_analysis(g, s);
  EXPECT_EQ(alone.multistart.ranks, 1);
  EXPECT_GE(alone.multistart.solutions.size(), 10u);
#ifdef COORDKIT_SANITIZED
  const std::vector<int> counts{3};  // 42 s under ASan with 2 and 3
#else
  const std::vector<int> counts{2, 3};
#endif
  for (int K : counts) {
    const auto outcomes = on_processes<ci::Analysis>(K, [&](const cs::ProcessGroup* group) {
      ci::AnalysisSettings mine = s;
      mine.multistart.processes = group;
      return ci::run_analysis(g, mine);
    });
    for (const auto& a : outcomes) {
      EXPECT_EQ(a.multistart.ranks, K);
      expect_same_analysis(alone, a);
    }
  }
}

// A kind: mcp file's search (coordkit solve) likewise.
TEST(ProcessGroup, AnMcpSearchIsTheSameOnThreeProcesses) {
  const cs::ProblemFile p = cs::load_problem_file(coordkit::test::data_path("mcp/mathiesen.yaml"));
  cs::McpSearchSettings s;
  s.starts = 60;
  const cs::McpSearch alone = cs::search_mcp(*p.mcp, s);
  const auto outcomes = on_processes<cs::McpSearch>(3, [&](const cs::ProcessGroup* group) {
    // Its own copy, as a process has (an MCP keeps its evaluation scratch).
    const cs::ProblemFile own = cs::load_problem_file(p.file);
    cs::McpSearchSettings mine = s;
    mine.processes = group;
    return cs::search_mcp(*own.mcp, mine);
  });
  for (const auto& r : outcomes) {
    ASSERT_EQ(r.solutions.size(), alone.solutions.size());
    for (size_t k = 0; k < r.solutions.size(); ++k) {
      EXPECT_EQ(r.solutions[k].hits, alone.solutions[k].hits);
      expect_same_solve(r.solutions[k].solve, alone.solutions[k].solve);
    }
    EXPECT_EQ(r.converged, alone.converged);
    EXPECT_EQ(r.solves, alone.solves);
    EXPECT_EQ(r.failures_by_status, alone.failures_by_status);
  }
}

// The partially coordinated games (coalitions, deflated searches per set) shared between 3
// processes: every process ends with the single process's sets, bit for bit (4 coalitions of
// the one-stage bystander game: the deal wraps around).
TEST(ProcessGroup, CoordinatedEquilibriaAreTheSameOnThreeProcesses) {
  const auto g = coordkit::test::compile_data("beyond/bystander.yaml");
  ci::AnalysisSettings s;
  s.search = ci::Search::Both;
  s.multistart.starts = 20;
  s.multistart.threads = 1;
  s.deflation.starts = 2;
  s.equilibria.coalitions = ci::Coalitions::Pairs;  // 4 sets on 3 processes
  s.equilibria.starts = 10;
  const ci::Analysis alone = ci::run_analysis(g, s);
  ASSERT_TRUE(alone.equilibria);
  const auto outcomes = on_processes<ci::Analysis>(3, [&](const cs::ProcessGroup* group) {
    ci::AnalysisSettings mine = s;
    mine.multistart.processes = group;
    return ci::run_analysis(g, mine);
  });
  for (const auto& a : outcomes) {
    ASSERT_TRUE(a.equilibria);
    ASSERT_EQ(a.equilibria->sets.size(), alone.equilibria->sets.size());
    for (size_t k = 0; k < a.equilibria->sets.size(); ++k) {
      const auto& x = a.equilibria->sets[k];
      const auto& y = alone.equilibria->sets[k];
      EXPECT_EQ(x.stages, y.stages);
      EXPECT_EQ(x.coalition, y.coalition);
      EXPECT_EQ(x.members, y.members);
      EXPECT_EQ(x.solves, y.solves);
      EXPECT_EQ(x.p, y.p);
      ASSERT_EQ(x.equilibria.size(), y.equilibria.size());
      for (size_t j = 0; j < x.equilibria.size(); ++j) {
        EXPECT_EQ(x.equilibria[j].z, y.equilibria[j].z);
        EXPECT_EQ(x.equilibria[j].hits, y.equilibria[j].hits);
        EXPECT_EQ(x.equilibria[j].verdict.coalition.min_eigenvalue,
                  y.equilibria[j].verdict.coalition.min_eigenvalue);
      }
    }
  }
}
