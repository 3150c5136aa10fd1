// What a start costs: every problem given on the command line solved from its first N seeded
// starts, or from all of the file's own starts when it asks for fewer (one thread, the
// multistart's restart policy and solver set-up), with the time and iterations of each start,
// split into the starts that converged and those that failed. Prints one JSON object per problem
// and line (scripts/bench.sh reads them, compares them with bench/baseline.json and pairs two
// builds). The iterations are those of the attempt that gave the result;
// attempt_iterations_per_start counts every attempt (the restarts' failed ones too).
//   start_costs [--starts N] FILE...          (N defaults to 200)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "coordkit/interval/settings.hpp"
#include "coordkit/problems/loader.hpp"
#include "coordkit/solvers/game_mcp.hpp"
#include "coordkit/solvers/multistart.hpp"

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

double sum(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int starts = 200;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--starts" && i + 1 < argc) {
      starts = std::atoi(argv[++i]);
    } else {
      files.push_back(a);
    }
  }
  if (files.empty() || starts < 1) {
    std::fprintf(stderr, "usage: start_costs [--starts N] FILE...\n");
    return 2;
  }
  for (const auto& file : files) try {
      const auto game = coordkit::problems::load_game(file);
      const auto g = coordkit::problems::compile(game);
      // The file's seed and start distribution; the solver's defaults otherwise.
      const auto file_multistart = coordkit::interval::file_settings(game).analysis.multistart;
      coordkit::solvers::MultistartSettings s;
      // At most the file's own count: ten drones asks for 20 starts at about 4 s each.
      const int count = std::min(starts, file_multistart.starts);
      s.seed = file_multistart.seed;
      s.distribution = file_multistart.distribution;
      coordkit::solvers::GameMcp mcp(g);
      // As each multistart thread: the settings of random starts (no proximal perturbation).
      coordkit::solvers::RestartingSolver solver(
          mcp, coordkit::solvers::random_start_settings(s.newton));
      std::vector<double> ok_time, failed_time, ok_iterations, failed_iterations;
      double all_iterations = 0;  // of every attempt (a restarted start's failed ones too)
      for (int i = 0; i < count; ++i) {
        const auto z0 = coordkit::solvers::start_point(g, s, i);
        const auto t0 = std::chrono::steady_clock::now();
        const auto r = solver.solve(z0);
        const double t =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const bool ok = r.status == coordkit::solvers::SolveStatus::Solved;
        (ok ? ok_time : failed_time).push_back(t);
        (ok ? ok_iterations : failed_iterations).push_back(r.iterations);
        all_iterations += r.total_iterations;
      }
      const double total = sum(ok_time) + sum(failed_time);
      std::printf(
          "{\"problem\": \"%s\", \"variables\": %zu, \"starts\": %d, \"converged\": %zu, "
          "\"seconds_per_start\": %.6g, \"median_seconds_converged\": %.6g, "
          "\"median_seconds_failed\": %.6g, \"iterations_per_start\": %.4g, "
          "\"median_iterations_converged\": %.4g, \"median_iterations_failed\": %.4g, "
          "\"attempt_iterations_per_start\": %.4g, \"share_of_time_in_failures\": %.4f}\n",
          file.substr(file.rfind('/') + 1).c_str(), g.num_variables(), count, ok_time.size(),
          total / count, median(ok_time), median(failed_time),
          (sum(ok_iterations) + sum(failed_iterations)) / count, median(ok_iterations),
          median(failed_iterations), all_iterations / count,
          total > 0 ? sum(failed_time) / total : 0.0);
      std::fflush(stdout);
    } catch (const std::exception& e) {  // a file that does not load or solve: said, not a crash
      std::fprintf(stderr, "start_costs: %s\n", e.what());
      return 1;
    }
  return 0;
}
