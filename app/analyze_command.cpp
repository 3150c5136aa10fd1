// coordkit analyze FILE: Algorithm 1 end to end, report.json and a summary table.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <optional>

#include "cli.hpp"
#include "command_failure.hpp"
#include "coordkit/interval/analysis.hpp"
#include "coordkit/problems/loader.hpp"
#include "coordkit/solvers/game_mcp.hpp"
#include "coordkit/solvers/parallel_for.hpp"
#include "figures.hpp"
#include "mpi_process_group.hpp"
#include "report.hpp"
#include "settings_options.hpp"
#include "start_option.hpp"

namespace coordkit::app {

namespace {

// The problem file's analysis section, then the command line, over the documented defaults
// (one table: interval/settings.hpp).
interval::AnalysisSettings settings_from(const problems::Game& game,
                                         const problems::CompiledGame& cg,
                                         const po::variables_map& vm) {
  interval::RunSettings s = interval::file_settings(game);
  apply_setting_options(vm, s);
  if (const std::string e = s.analysis.validate(cg.horizon()); !e.empty())
    throw UsageError("settings: " + e);
  check_nominal_names(game, cg, vm, s);
  return s.analysis;
}

}  // namespace

int run_analyze(const std::vector<std::string>& args) {
  po::options_description d("coordkit analyze options");
  d.add_options()("file", po::value<std::string>()->required(), "problem file")(
      "out,o", po::value<std::string>()->default_value("out"), "output directory for report.json")(
      "quiet,q", "no progress bar and no summary")(
      "plots", "also draw the figures into DIR (coordkit plot)")(
      "checks", "cross-check with Ipopt (joint problem) and NLopt (best responses); see README")(
      "checkpoint",
      "write the search's state to DIR/checkpoint.bin after every 4096 starts (and every "
      "--until-stable round), so that --resume can finish a killed analysis")(
      "resume", "go on from DIR/checkpoint.bin (same file, parameters and settings)")(
      "start", po::value<std::string>(),
      "initial guesses solved after the random starts: standard (the file's start: or "
      "starts:), none (default), a start's name, NAME=V,... (the rest 0) or REPORT.json[:K]");
  add_setting_options(d);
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
  const problems::Game game = problems::load_game(file, load_options(vm));
  const problems::CompiledGame cg = problems::compile(game, compile_options(vm));
  interval::AnalysisSettings settings = settings_from(game, cg, vm);
  if (vm.count("start")) {
    const solvers::GameMcp mcp(cg);
    settings.given_starts =
        points_of(given_starts(vm["start"].as<std::string>(), true, game.starts,
                               mcp.component_labels(), mcp, file, cg.horizon()));
  }
  if (settings.multistart.distribution.around_given && settings.given_starts.empty())
    throw UsageError("start_centre: given perturbs initial guesses: give them with --start");
  // Under mpirun the processes share the starts; rank 0 alone reports.
  settings.multistart.processes = process_group();
  const bool quiet = vm.count("quiet") > 0 || !is_writer();
  if (!quiet && settings.multistart.threads > solvers::hardware_threads())
    std::cerr << "note: " << settings.multistart.threads << " threads asked for, "
              << solvers::hardware_threads() << " used (the machine has "
              << solvers::hardware_threads() << "; the results do not depend on the count)\n";
  const bool bar = !quiet && isatty(STDERR_FILENO);
  auto progress = [bar](int done, int total) {
    if (!bar || (done % std::max(1, total / 100) != 0 && done != total)) return;
    const int width = 40, filled = width * done / total;
    std::cerr << "\r[" << std::string(static_cast<size_t>(filled), '#')
              << std::string(static_cast<size_t>(width - filled), ' ') << "] " << done << '/'
              << total << (done == total ? "\n" : "") << std::flush;
  };
  const std::filesystem::path dir(vm["out"].as<std::string>());
  const std::filesystem::path checkpoint = dir / "checkpoint.bin";
  // What a checkpoint belongs to: the file as it reads now, its parameters and every setting
  // (read only when a checkpoint is written or resumed).
  const bool checkpointing = vm.count("checkpoint") || vm.count("resume");
  const std::string fingerprint = !checkpointing ? std::string() : [&] {
    std::ifstream in(file, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    interval::RunSettings rs;
    rs.analysis = settings;
    nlohmann::ordered_json f = {{"file", file},
                                {"content", std::to_string(std::hash<std::string>{}(text))},
                                {"parameters", cg.parameters()},
                                {"horizon", cg.horizon()},
                                {"formulation", problems::to_string(cg.formulation())},
                                {"given_starts", settings.given_starts.size()},
                                {"settings", settings_json(rs)}};
    return f.dump();
  }();
  std::optional<solvers::MultistartResult> resumed;
  if (vm.count("resume")) {
    std::string held;
    if (is_writer()) {
      std::ifstream in(checkpoint, std::ios::binary);
      held.assign((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    }
    held = from_rank_zero(held);
    const auto eol = held.find('\n');
    if (held.empty()) {
      if (!quiet) std::cerr << "note: no " << checkpoint.string() << ": starting afresh\n";
    } else if (eol == std::string::npos || held.substr(0, eol) != fingerprint) {
      throw UsageError("--resume: " + checkpoint.string() +
                       " is from another analysis (another file, parameter or setting)");
    } else {
      try {
        resumed = solvers::decode_checkpoint(held.substr(eol + 1));
      } catch (const std::runtime_error& e) {
        throw problems::InputError(checkpoint.string(), 0, 0, "", e.what());
      }
      settings.multistart.resume_from = &*resumed;
      if (!quiet)
        std::cerr << "resuming after " << resumed->solution_of_start.size() << " starts ("
                  << resumed->solutions.size() << " solutions)\n";
    }
  }
  if (vm.count("checkpoint")) {
    ensure_directory(dir.string());
    settings.multistart.on_progress = [&](const solvers::MultistartResult& state) {
      write_output(checkpoint.string(), fingerprint + "\n" + solvers::encode_checkpoint(state));
    };
  }
  if (bar)
    settings.equilibria.progress = [](int done, int total) {
      std::cerr << "\rcoordinated equilibria: " << done << '/' << total << " sets"
                << (done == total ? "\n" : "") << std::flush;
    };
  const interval::Analysis analysis = interval::run_analysis(cg, settings, progress);
  if (const std::string note = traffic_note(); !note.empty() && !vm.count("quiet") && is_writer())
    std::cerr << note << '\n';
  ensure_directory(dir.string());
  std::optional<interval::CrossChecks> checks;
  if (vm.count("checks") && is_writer()) checks = interval::run_cross_checks(cg, analysis);
  write_json((dir / "report.json").string(), [&] {
    auto report = make_report(cg, file, analysis, checks ? &*checks : nullptr);
    // verify recompiles the file with the same horizon only when it was overridden.
    report["problem"]["horizon_overridden"] = game.horizon_overridden;
    return report;
  }());
  // The report holds everything now: the checkpoint has served.
  if (vm.count("checkpoint") && is_writer()) {
    std::error_code ignored;
    std::filesystem::remove(checkpoint, ignored);
  }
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
  if (vm.count("plots") && is_writer()) {
    // Everything printed so far goes out before gnuplot writes its own lines to stderr (a
    // piped stdout is flushed in blocks, which split the summary's lines between them).
    std::cout << std::flush;
    const auto files = plot_report((dir / "report.json").string(), dir.string());
    if (!quiet) std::cout << "figures: " << files.size() / 3 << " in " << dir.string() << '\n';
  }
  // The report is written either way; no solution or a failed cross-check is a failed
  // computation (exit 3).
  if (analysis.multistart.solutions.empty())
    throw CommandFailure(no_solution_message(analysis.multistart));
  if (checks && !checks->all_passed) return kFailure;
  return kOk;
}

}  // namespace coordkit::app
