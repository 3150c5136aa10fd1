// Scale of the constrained formulation: the two-robot swap (data/robots/swap_2d.yaml) at
// T = 100, 300, 1000 with the total time fixed (dt = 5 / T). For each T, in a child process of
// its own so that its peak memory is its own: one semismooth Newton solve from a path guess (see
// run()) and the full classification (joint, per agent and
// every contiguous interval of stages) on the critical cone. Prints times, time per Newton
// iteration and peak memory, and their ratios to the smallest T run in the same process.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "coordkit/interval/analysis.hpp"
#include "coordkit/problems/loader.hpp"
#include "coordkit/solvers/game_mcp.hpp"
#include "coordkit/solvers/semismooth_newton.hpp"

#ifndef COORDKIT_DATA_DIR
#error "COORDKIT_DATA_DIR must be defined"
#endif

namespace {

struct Row {
  int T = 0, variables = 0, unknowns = 0, iterations = 0, status_solved = 0, maximal_sets = 0;
  double compile_s = 0, solve_s = 0, per_iteration_ms = 0, classify_s = 0, cost = 0;
  char solution_class[16] = {};
  char message[160] = {};
  bool restarted = false, same = false;
  int tests = 0, sweep_tests = 0, staged_tests = 0;
  double sweep_s = 0, sparse_sweep_s = 0;
  bool sparse_same = false;
  long peak_kb = 0;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Row run(int T) {
  namespace cp = coordkit::problems;
  namespace cs = coordkit::solvers;
  Row row;
  row.T = T;
  cp::Game game = cp::load_game(std::string(COORDKIT_DATA_DIR) + "/robots/swap_2d.yaml");
  game.horizon = T;
  cp::CompileOptions o;
  o.formulation = cp::Formulation::Constrained;
  o.parameters.emplace_back("dt", 5.0 / T);
  auto t0 = std::chrono::steady_clock::now();
  const cp::CompiledGame g = cp::compile(game, o);
  row.compile_s = seconds_since(t0);
  row.variables = static_cast<int>(g.num_variables());
  cs::GameMcp mcp(g);
  row.unknowns = mcp.dimension();
  // A path planner's guess: each robot on an arc to its goal, a passing on the left (y up) and b
  // on the right, states on the arc with finite-difference velocities, controls and
  // multipliers 0 (the dynamics do not hold there; Newton makes them hold).
  Eigen::VectorXd z0 = Eigen::VectorXd::Zero(mcp.dimension());
  const double pi = 3.14159265358979323846;
  for (size_t v = 0; v < g.num_variables(); ++v) {
    const auto& info = g.variables()[v];
    if (info.kind != cp::VariableInfo::Kind::State) continue;
    const double sgn = info.agent == 0 ? 1.0 : -1.0;  // a: from (-2, 0.1); b: from (2, -0.1)
    const double s = static_cast<double>(info.stage - 1) / T, span = 5.0;
    double value = 0;
    if (info.name == "px") value = sgn * (-2.0 + 4.0 * s);
    if (info.name == "py") value = sgn * (0.1 + 0.8 * std::sin(pi * s));
    if (info.name == "vx") value = sgn * 4.0 / span;
    if (info.name == "vy") value = sgn * 0.8 * pi / span * std::cos(pi * s);
    z0(static_cast<long>(v)) = value;
  }
  cs::SemismoothNewtonSettings ns;
  ns.max_iterations = 500;
  t0 = std::chrono::steady_clock::now();
  const auto r = cs::solve_with_restarts(mcp, z0, ns);
  row.restarted = r.restarted;
  std::snprintf(row.message, sizeof row.message, "%s", r.message.c_str());
  row.solve_s = seconds_since(t0);
  row.iterations = r.iterations;
  row.per_iteration_ms = 1e3 * row.solve_s / std::max(1, r.iterations);
  row.status_solved = r.status == cs::SolveStatus::Solved;
  auto ws = g.make_workspace();
  std::vector<double> f(g.num_objectives()), c(g.num_constraints());
  std::vector<double> xs(r.z.data(), r.z.data() + g.num_variables());
  g.evaluate(xs, f, c, ws);
  for (double v : f) row.cost += v;
  coordkit::interval::AnalysisSettings s;
  t0 = std::chrono::steady_clock::now();
  const auto cl = coordkit::interval::classify_solution(g, r.z, s);
  row.classify_s = seconds_since(t0);
  row.tests = cl.cone_tests;
  // The sweep itself, as for a solution that is not coordinated on the whole horizon.
  s.whole_horizon_first = false;
  t0 = std::chrono::steady_clock::now();
  const auto swept = coordkit::interval::classify_solution(g, r.z, s);
  row.sweep_s = seconds_since(t0);
  row.sweep_tests = swept.cone_tests;
  row.staged_tests = swept.staged_tests;
  row.same = swept.contiguous_end == cl.contiguous_end;
  // The same sweep on the generic sparse route (one KKT factorisation over all states per test):
  // the baseline of the stage recursion, and a check that both give the same intervals.
  s.cone.route = coordkit::classify::ConeRoute::Sparse;
  t0 = std::chrono::steady_clock::now();
  const auto sparse = coordkit::interval::classify_solution(g, r.z, s);
  row.sparse_sweep_s = seconds_since(t0);
  row.sparse_same = sparse.contiguous_end == swept.contiguous_end;
  std::snprintf(row.solution_class, sizeof row.solution_class, "%s",
                coordkit::classify::to_string(cl.verdict.solution_class));
  row.maximal_sets = static_cast<int>(cl.maximal_sets.size());
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> horizons = {100, 300, 1000};
  if (argc > 1) {
    horizons.clear();
    for (int i = 1; i < argc; ++i) horizons.push_back(std::stoi(argv[i]));
  }
  std::printf("two-robot swap, constrained formulation, dt = 5 / T; one child process per T\n");
  std::printf("%6s %8s %8s %9s %5s %8s %8s %10s %6s %9s %6s %9s %-12s %4s %8s\n", "T", "vars",
              "unknowns", "compile s", "iter", "solve s", "ms/iter", "classify s", "tests",
              "sweep s", "tests", "sparse s", "class", "sets", "peak MB");
  std::vector<Row> rows;
  for (int T : horizons) {
    int fd[2];
    if (pipe(fd) != 0) return 1;
    const pid_t pid = fork();
    if (pid == 0) {
      close(fd[0]);
      const Row row = run(T);
      const ssize_t w = write(fd[1], &row, sizeof row);
      _exit(w == static_cast<ssize_t>(sizeof row) ? 0 : 1);
    }
    close(fd[1]);
    Row row;
    const ssize_t got = read(fd[0], &row, sizeof row);
    close(fd[0]);
    int status = 0;
    rusage usage{};
    wait4(pid, &status, 0, &usage);
    if (got != static_cast<ssize_t>(sizeof row) || !WIFEXITED(status) || WEXITSTATUS(status)) {
      std::printf("%6d failed\n", T);
      continue;
    }
    row.peak_kb = usage.ru_maxrss;
    rows.push_back(row);
    std::printf(
        "%6d %8d %8d %9.3f %5d %8.3f %8.3f %10.3f %6d %9.3f %6d %9.3f %-12s %4d %8.1f%s%s%s%s\n",
        row.T, row.variables, row.unknowns, row.compile_s, row.iterations, row.solve_s,
        row.per_iteration_ms, row.classify_s, row.tests, row.sweep_s, row.sweep_tests,
        row.sparse_sweep_s, row.solution_class, row.maximal_sets, row.peak_kb / 1024.0,
        row.status_solved ? "" : "  (solve FAILED)", row.same ? "" : "  (sweep DISAGREES)",
        row.sparse_same ? "" : "  (sparse route DISAGREES)",
        row.staged_tests + row.tests == row.sweep_tests ? "" : "  (not all tests staged)");
    if (!row.status_solved || row.restarted) std::printf("       solver: %s\n", row.message);
  }
  if (rows.size() < 2) return 0;
  const Row& b = rows.front();
  std::printf(
      "\nratios to T = %d (T; ms per Newton iteration; classification; full sweep; the sparse "
      "route's sweep; peak memory):\n",
      b.T);
  for (size_t k = 1; k < rows.size(); ++k)
    std::printf(
        "  T = %5d: %5.1fx T, %6.2fx ms/iter, %7.2fx classify, %7.2fx sweep, %7.2fx sparse sweep, "
        "%5.2fx memory\n",
        rows[k].T, static_cast<double>(rows[k].T) / b.T,
        rows[k].per_iteration_ms / b.per_iteration_ms, rows[k].classify_s / b.classify_s,
        rows[k].sweep_s / b.sweep_s, rows[k].sparse_sweep_s / b.sparse_sweep_s,
        static_cast<double>(rows[k].peak_kb) / static_cast<double>(b.peak_kb));
  std::printf("staged sweep / sparse sweep, per T:");
  for (const Row& r : rows) std::printf(" %d: %.4f", r.T, r.sweep_s / r.sparse_sweep_s);
  std::printf("\n");
  return 0;
}
