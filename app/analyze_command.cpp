// coordkit analyze FILE: Algorithm 1 end to end, report.json and a summary table.
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <optional>

#include "cli.hpp"
#include "coordkit/interval/analysis.hpp"
#include "coordkit/problems/loader.hpp"
#include "figures.hpp"
#include "report.hpp"

namespace coordkit::app {

namespace {

// The problem file's analysis section, then the command line, over the documented defaults.
interval::AnalysisSettings settings_from(const problems::Game& game, int horizon,
                                         const po::variables_map& vm) {
  interval::AnalysisSettings s;
  const auto& a = game.analysis;
  auto& m = s.multistart;
  if (a.starts) m.starts = *a.starts;
  if (a.seed) m.seed = *a.seed;
  if (a.start_distribution)
    m.distribution.kind = *a.start_distribution == "uniform"
                              ? solvers::StartDistribution::Kind::Uniform
                              : solvers::StartDistribution::Kind::Normal;
  if (a.start_scale) m.distribution.scale = *a.start_scale;
  if (a.multiplier_scale) m.distribution.multiplier_scale = *a.multiplier_scale;
  if (a.start_states) m.distribution.states_follow_dynamics = *a.start_states == "dynamics";
  for (const auto& [name, v] : a.scale_overrides) m.distribution.overrides[name] = v;
  if (a.tolerance) m.newton.tolerance = *a.tolerance;
  if (a.max_iterations) m.newton.max_iterations = *a.max_iterations;
  if (a.stagnation_iterations) solvers::set_fail_fast(m.newton, *a.stagnation_iterations);
  if (a.duplicate_tolerance) m.duplicate_tolerance = *a.duplicate_tolerance;
  if (a.family)
    s.coordination.family =
        *a.family == "all-subsets" ? interval::Family::AllSubsets : interval::Family::Contiguous;
  if (a.coordination_cost)
    s.coordination.cost = *a.coordination_cost == "constant" ? interval::CoordinationCost::Constant
                          : *a.coordination_cost == "squared-length"
                              ? interval::CoordinationCost::SquaredLength
                              : interval::CoordinationCost::Length;
  if (a.cost_scale) s.coordination.cost_scale = *a.cost_scale;
  if (a.weight_by_hits) s.coordination.weight_by_hits = *a.weight_by_hits;

  auto search_from = [](const std::string& v) {
    if (v == "deflation") return interval::Search::Deflation;
    if (v == "both") return interval::Search::Both;
    if (v != "multistart") throw UsageError("--search must be 'multistart', 'deflation' or 'both'");
    return interval::Search::Multistart;
  };
  if (a.search) s.search = search_from(*a.search);
  if (a.deflation_starts) s.deflation.starts = *a.deflation_starts;
  if (a.deflation_power) s.deflation.power = *a.deflation_power;
  if (a.deflation_shift) s.deflation.shift = *a.deflation_shift;
  if (a.max_deflations) s.deflation.max_deflations = *a.max_deflations;
  if (a.deflation_norm) s.deflation.all_variables = *a.deflation_norm == "all";
  if (vm.count("deflation-power")) s.deflation.power = vm["deflation-power"].as<double>();
  if (vm.count("deflation-shift")) s.deflation.shift = vm["deflation-shift"].as<double>();
  if (a.symmetry_completion) m.symmetry_completion = *a.symmetry_completion;
  if (a.until_stable) m.until_stable = *a.until_stable;
  if (vm.count("search")) s.search = search_from(vm["search"].as<std::string>());
  if (vm.count("deflation-starts")) s.deflation.starts = vm["deflation-starts"].as<int>();
  if (vm.count("no-symmetry")) m.symmetry_completion = false;
  if (vm.count("until-stable")) m.until_stable = true;
  if (vm.count("max-starts")) m.max_starts = vm["max-starts"].as<int>();
  if (vm.count("stagnation-iterations")) {
    const int k = vm["stagnation-iterations"].as<int>();
    if (k < 0) throw UsageError("--stagnation-iterations must be 0 (no fail fast) or more");
    solvers::set_fail_fast(m.newton, k);
  }
  if (vm.count("starts")) m.starts = vm["starts"].as<int>();
  if (vm.count("seed")) m.seed = parse_seed(vm["seed"].as<std::string>(), "--seed");
  if (vm.count("threads")) m.threads = vm["threads"].as<int>();
  if (vm.count("scale")) m.distribution.scale = vm["scale"].as<double>();
  if (vm.count("distribution")) {
    const std::string d = vm["distribution"].as<std::string>();
    if (d != "normal" && d != "uniform")
      throw UsageError("--distribution must be 'normal' or 'uniform'");
    m.distribution.kind = d == "uniform" ? solvers::StartDistribution::Kind::Uniform
                                         : solvers::StartDistribution::Kind::Normal;
  }
  if (vm.count("family")) {
    const std::string f = vm["family"].as<std::string>();
    if (f != "contiguous" && f != "all-subsets")
      throw UsageError("--family must be 'contiguous' or 'all-subsets'");
    s.coordination.family =
        f == "all-subsets" ? interval::Family::AllSubsets : interval::Family::Contiguous;
  }
  if (vm.count("weight-by-hits")) s.coordination.weight_by_hits = true;
  auto route_from = [](const std::string& v) {
    if (v == "dense") return classify::ConeRoute::Dense;
    if (v == "sparse") return classify::ConeRoute::Sparse;
    if (v != "auto") throw UsageError("--cone-route must be 'auto', 'dense' or 'sparse'");
    return classify::ConeRoute::Auto;
  };
  if (a.cone_route) s.cone.route = route_from(*a.cone_route);
  if (a.dense_limit) s.cone.dense_limit = *a.dense_limit;
  if (a.max_weak) s.cone.max_weak = *a.max_weak;
  if (vm.count("cone-route")) s.cone.route = route_from(vm["cone-route"].as<std::string>());
  if (a.activity_tolerance) s.activity.activity_tolerance = *a.activity_tolerance;
  if (a.multiplier_tolerance) s.activity.multiplier_tolerance = *a.multiplier_tolerance;
  if (a.team_kkt_tolerance) s.team_kkt.tolerance = *a.team_kkt_tolerance;
  if (vm.count("activity-tolerance"))
    s.activity.activity_tolerance = vm["activity-tolerance"].as<double>();
  if (vm.count("multiplier-tolerance"))
    s.activity.multiplier_tolerance = vm["multiplier-tolerance"].as<double>();
  if (vm.count("team-kkt-tolerance")) s.team_kkt.tolerance = vm["team-kkt-tolerance"].as<double>();
  if (const std::string e = s.validate(horizon); !e.empty()) throw UsageError("settings: " + e);
  return s;
}

}  // namespace

int run_analyze(const std::vector<std::string>& args) {
  po::options_description d("coordkit analyze options");
  d.add_options()("file", po::value<std::string>()->required(), "problem file")(
      "starts", po::value<int>(), "number of random starts (file: analysis.starts; default 1000)")(
      "seed", po::value<std::string>(), "seed of the starts (file: analysis.seed; default 1)")(
      "threads", po::value<int>(),
      "threads (default: all cores); the report does not depend on it")(
      "scale", po::value<double>(), "scale of the start distribution (default 1)")(
      "distribution", po::value<std::string>(), "normal or uniform (default normal)")(
      "family", po::value<std::string>(), "contiguous (default) or all-subsets (T <= 16)")(
      "weight-by-hits",
      "fbar(S) weighted by hit counts instead of uniform over distinct solutions")(
      "out,o", po::value<std::string>()->default_value("out"), "output directory for report.json")(
      "quiet,q", "no progress bar and no summary")(
      "plots", "also draw the figures into DIR (coordkit plot)")(
      "checks", "cross-check with Ipopt (joint problem) and NLopt (best responses); see README")(
      "search", po::value<std::string>(), "multistart (default), deflation or both")(
      "deflation-starts", po::value<int>(), "starts of the deflated search (default 20)")(
      "deflation-power", po::value<double>(), "p of the deflation |z - r|^-p + shift (default 3)")(
      "deflation-shift", po::value<double>(), "shift of the deflation (default 1)")(
      "no-symmetry", "do not add the mirror images of the solutions found")(
      "until-stable", "add rounds of --starts starts until a round finds nothing new")(
      "max-starts", po::value<int>(), "cap of --until-stable (default 20000)")(
      "stagnation-iterations", po::value<int>(),
      "fail fast: stop a solve after this many monotone steps without progress (file: "
      "analysis.stagnation_iterations; default 5; 0: never)")(
      "cone-route", po::value<std::string>(),
      "critical-cone tests: auto (default; dense up to analysis.dense_limit variables), dense "
      "or sparse")(
      "activity-tolerance", po::value<double>(),
      "a constraint is active within this distance of its boundary, relative to max(1, |x|) "
      "(default 1e-8)")(
      "multiplier-tolerance", po::value<double>(),
      "strongly active above this force, relative to the gradients' scale (default 1e-8)")(
      "team-kkt-tolerance", po::value<double>(),
      "residual of the team's first-order conditions, relative to the gradients' scale "
      "(default 1e-6)");
  add_compile_options(d);
  po::variables_map vm;
  if (!parse_command_line(
          args, d, "file",
          "usage: coordkit analyze FILE [--starts N] [--seed S] [--threads K] [--out DIR]\n"
          "Finds first-order solutions from random starts, classifies them by\n"
          "second-order conditions, finds the intervals on which each is coordinated\n"
          "and solves the coordination problem; writes DIR/report.json (docs/report.md).",
          vm))
    return kOk;
  const std::string file = vm["file"].as<std::string>();
  const problems::Game game = problems::load_game(file);
  const problems::CompiledGame cg = problems::compile(game, compile_options(vm));
  const interval::AnalysisSettings settings = settings_from(game, cg.horizon(), vm);
  const bool quiet = vm.count("quiet") > 0;
  const bool bar = !quiet && isatty(STDERR_FILENO);
  auto progress = [bar](int done, int total) {
    if (!bar || (done % std::max(1, total / 100) != 0 && done != total)) return;
    const int width = 40, filled = width * done / total;
    std::cerr << "\r[" << std::string(static_cast<size_t>(filled), '#')
              << std::string(static_cast<size_t>(width - filled), ' ') << "] " << done << '/'
              << total << (done == total ? "\n" : "") << std::flush;
  };
  const interval::Analysis analysis = interval::run_analysis(cg, settings, progress);
  const std::filesystem::path dir(vm["out"].as<std::string>());
  ensure_directory(dir.string());
  std::optional<interval::CrossChecks> checks;
  if (vm.count("checks")) checks = interval::run_cross_checks(cg, analysis);
  write_output((dir / "report.json").string(), [&] {
    auto report = make_report(cg, file, analysis, checks ? &*checks : nullptr);
    // verify recompiles the file with the same horizon only when it was overridden.
    report["problem"]["horizon_overridden"] = cg.horizon() != game.horizon;
    return report.dump(2) + "\n";
  }());
  if (!quiet)
    std::cout << summary_table(cg, analysis) << "report: " << (dir / "report.json").string()
              << '\n';
  if (checks && !quiet)
    std::cout << "cross-checks: "
              << (checks->all_passed ? "all passed" : "SOME FAILED (see checks in the report)")
              << "; Ipopt from " << checks->starts.starts << " starts found "
              << checks->starts.local_minima << " local minima (" << checks->starts.not_equilibria
              << " of them no equilibrium of the game), " << checks->starts.missed.size()
              << " missed by the multistart\n";
  if (vm.count("plots")) {
    const auto files = plot_report((dir / "report.json").string(), dir.string());
    if (!quiet) std::cout << "figures: " << files.size() / 3 << " in " << dir.string() << '\n';
  }
  // The report is written either way; a failed cross-check is a failed computation (exit 3).
  if (checks && !checks->all_passed) return kFailure;
  return kOk;
}

}  // namespace coordkit::app
