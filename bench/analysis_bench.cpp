// The whole analysis of the paper's T = 6 and T = 10 games (1000 starts) with one thread and with
// all threads, in one process: wall time, time per start and the speed-up. Each file's own
// analysis settings (what `coordkit analyze FILE` runs: the paper's files turn off the Ipopt
// rescue of failed starts, which the library's defaults keep), with the number of starts and
// threads set here. One and all threads run alternately for a number of rounds (`--rounds R`,
// default 3; `--starts N`, default 1000): the medians and the median of the rounds' ratios.
//   analysis_bench [--starts N] [--rounds R]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "coordkit/interval/analysis.hpp"
#include "coordkit/interval/settings.hpp"
#include "coordkit/problems/loader.hpp"

#ifndef COORDKIT_DATA_DIR
#error "COORDKIT_DATA_DIR must be defined"
#endif

namespace {
// Seconds of one run_analysis.
double seconds(const coordkit::problems::CompiledGame& g, coordkit::interval::AnalysisSettings s,
               int starts, int threads, int& solutions) {
  s.multistart.starts = starts;
  s.multistart.threads = threads;
  const auto t0 = std::chrono::steady_clock::now();
  const auto a = coordkit::interval::run_analysis(g, s);
  solutions = static_cast<int>(a.multistart.solutions.size());
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}
}  // namespace

int main(int argc, char** argv) {
  int starts = 1000, rounds = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--starts") starts = std::max(1, std::atoi(argv[i + 1]));
    if (a == "--rounds") rounds = std::max(1, std::atoi(argv[i + 1]));
  }
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::printf(
      "analysis benchmark, %d hardware threads, %d rounds of 1 and %d threads alternately "
      "(medians; the machine is shared)\n",
      hw, rounds, hw);
  for (const char* file : {"paper/dynamic_T6.yaml", "paper/dynamic_T10.yaml"}) {
    const auto game = coordkit::problems::load_game(std::string(COORDKIT_DATA_DIR) + "/" + file);
    const auto g = coordkit::problems::compile(game);
    const auto settings = coordkit::interval::file_settings(game).analysis;
    int n1 = 0, nk = 0;
    std::vector<double> t1, tk, ratio;
    for (int r = 0; r < rounds; ++r) {
      t1.push_back(seconds(g, settings, starts, 1, n1));
      tk.push_back(seconds(g, settings, starts, hw, nk));
      ratio.push_back(t1.back() / tk.back());
    }
    std::printf(
        "  %-24s %d starts: 1 thread %.3f s (%.1f us/start), %d threads %.3f s (%.1f us/start), "
        "speed-up %.2f (median of the rounds' ratios); %d distinct solutions (%s)\n",
        file, starts, median(t1), 1e6 * median(t1) / starts, hw, median(tk),
        1e6 * median(tk) / starts, median(ratio), n1, n1 == nk ? "same" : "DIFFERENT");
  }
  // Finding every solution of the T = 10 game: multistart alone, deflation, and both.
  const auto game =
      coordkit::problems::load_game(std::string(COORDKIT_DATA_DIR) + "/paper/dynamic_T10.yaml");
  const auto g = coordkit::problems::compile(game);
  const auto file_analysis = coordkit::interval::file_settings(game).analysis;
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
    coordkit::interval::AnalysisSettings s = file_analysis;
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
