// The whole analysis of the paper's T = 10 game (1000 starts) with one thread and with all
// threads, in one process: wall time, time per start and the speed-up. Fixed seed; the best of
// three runs is reported for each.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "coordkit/interval/analysis.hpp"
#include "coordkit/problems/loader.hpp"

#ifndef COORDKIT_DATA_DIR
#error "COORDKIT_DATA_DIR must be defined"
#endif

namespace {
double best_of_three(const coordkit::problems::CompiledGame& g, int starts, int threads,
                     int& solutions) {
  double best = 1e300;
  for (int rep = 0; rep < 3; ++rep) {
    coordkit::interval::AnalysisSettings s;
    s.multistart.starts = starts;
    s.multistart.threads = threads;
    const auto t0 = std::chrono::steady_clock::now();
    const auto a = coordkit::interval::run_analysis(g, s);
    best = std::min(best,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    solutions = static_cast<int>(a.multistart.solutions.size());
  }
  return best;
}
}  // namespace

int main() {
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::printf("analysis benchmark, %d hardware threads, best of 3 runs\n", hw);
  for (const char* file : {"paper/dynamic_T6.yaml", "paper/dynamic_T10.yaml"}) {
    const auto g = coordkit::problems::compile(
        coordkit::problems::load_game(std::string(COORDKIT_DATA_DIR) + "/" + file));
    const int starts = 1000;
    int n1 = 0, nk = 0;
    const double t1 = best_of_three(g, starts, 1, n1), tk = best_of_three(g, starts, hw, nk);
    std::printf(
        "  %-24s %d starts: 1 thread %.3f s (%.1f us/start), %d threads %.3f s (%.1f us/start), "
        "speed-up %.2f; %d distinct solutions (%s)\n",
        file, starts, t1, 1e6 * t1 / starts, hw, tk, 1e6 * tk / starts, t1 / tk, n1,
        n1 == nk ? "same" : "DIFFERENT");
  }
  // Finding every solution of the T = 10 game: multistart alone, deflation, and both.
  const auto g = coordkit::problems::compile(
      coordkit::problems::load_game(std::string(COORDKIT_DATA_DIR) + "/paper/dynamic_T10.yaml"));
  std::printf("\nT = 10, distinct solutions and Newton solves by search:\n");
  struct Config {
    const char* name;
    coordkit::interval::Search search;
    int starts, deflation_starts;
    bool symmetry;
  };
  for (const Config& c :
       {Config{"multistart 2000", coordkit::interval::Search::Multistart, 2000, 0, false},
        Config{"multistart 1000 + symmetry", coordkit::interval::Search::Multistart, 1000, 0, true},
        Config{"deflation 60 starts", coordkit::interval::Search::Deflation, 0, 60, false},
        Config{"deflation 60 + symmetry", coordkit::interval::Search::Deflation, 0, 60, true},
        Config{"both 400 + 60 + symmetry", coordkit::interval::Search::Both, 400, 60, true}}) {
    coordkit::interval::AnalysisSettings s;
    s.search = c.search;
    s.multistart.starts = std::max(1, c.starts);
    s.multistart.symmetry_completion = c.symmetry;
    s.deflation.starts = c.deflation_starts;
    const auto t0 = std::chrono::steady_clock::now();
    const auto a = coordkit::interval::run_analysis(g, s);
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int solves = (c.search == coordkit::interval::Search::Deflation ? 0 : c.starts) +
                       a.deflation.solves + a.multistart.symmetry_solves;
    std::printf("  %-28s %3zu solutions, %5d Newton solves, %.3f s\n", c.name,
                a.multistart.solutions.size(), solves, t);
  }
  return 0;
}
