// coordkit sweep FILE --param NAME=FROM:TO:POINTS [...]: the analysis at every point of the grid
// into DIR/points/NNNN/report.json, then DIR/summary.json (per point: solutions by class, the
// leading intervals and their p*, the completeness estimate) and its figures. Under mpirun the
// processes share each point's starts. Each point's report is written whole or not at all, so a
// killed sweep resumes (--resume DIR) from the points it finished and never recomputes one.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>

#include "cli.hpp"
#include "command_failure.hpp"
#include "coordkit/interval/analysis.hpp"
#include "coordkit/problems/loader.hpp"
#include "mpi_process_group.hpp"
#include "report.hpp"
#include "report_reader.hpp"
#include "settings_options.hpp"
#include "sweep.hpp"

namespace coordkit::app {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

std::string exact(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

// What the sweep is: on --resume the directory's must be the same.
json manifest(const std::string& file, const SweepGrid& grid,
              const std::vector<std::pair<std::string, std::string>>& fixed, const json& settings,
              const po::variables_map& vm, bool continuation) {
  json axes = json::array();
  for (const auto& a : grid.axes())
    axes.push_back({{"name", a.name}, {"from", a.from}, {"to", a.to}, {"points", a.points}});
  json parameters = json::object();
  for (const auto& [name, expr] : fixed) parameters[name] = expr;
  return {{"schema", "coordkit.sweep"},
          {"schema_version", 1},
          {"file", file},
          {"axes", axes},
          {"parameters", parameters},
          {"horizon", vm.count("horizon") ? json(vm["horizon"].as<int>()) : json(nullptr)},
          {"formulation",
           vm.count("formulation") ? json(vm["formulation"].as<std::string>()) : json(nullptr)},
          {"continuation", continuation},
          {"settings", settings}};
}

// The first key in which two manifests differ, for the error message.
std::string first_difference(const json& a, const json& b) {
  for (const auto& [key, value] : a.items())
    if (!b.contains(key) || b.at(key) != value) return key;
  return "schema";
}

// Why the sweep cannot run into the manifest's directory ("" when it can): a sweep is there and
// this is no --resume, or --resume of a different sweep.
std::string refusal_to_start(const fs::path& manifest, const json& wanted, bool resume) {
  const std::string dir = manifest.parent_path().string();
  if (!fs::exists(manifest)) return {};
  if (!resume)
    return dir +
           " holds a sweep (sweep.json): --resume finishes it, another --out starts a new one";
  std::ifstream in(manifest);
  json held;
  try {
    held = json::parse(in);
  } catch (const json::exception& e) {
    return manifest.string() + " is no sweep manifest: " + e.what();
  }
  if (held != wanted)
    return "--resume: the sweep in " + dir + " differs in its '" + first_difference(wanted, held) +
           "'; give the same file, ranges and options";
  return {};
}

// A finished point: its report parses and is a coordkit report.
bool finished(const fs::path& report) {
  std::ifstream in(report);
  if (!in) return false;
  try {
    const auto j = nlohmann::json::parse(in);
    return j.value("schema", "") == "coordkit.report" && j.contains("solutions");
  } catch (const nlohmann::json::exception&) {
    return false;
  }
}

// The solutions of a stored report as MCP points (variables, then multipliers).
std::vector<Eigen::VectorXd> stored_solutions(const fs::path& report) {
  const ReportReader r(report.string());
  std::vector<Eigen::VectorXd> out;
  for (size_t k = 0; k < r.document().at("solutions").size(); ++k) {
    std::vector<double> z = r.variables(k);
    const std::vector<double> y = r.multipliers(k);
    z.insert(z.end(), y.begin(), y.end());
    out.push_back(Eigen::Map<const Eigen::VectorXd>(z.data(), static_cast<long>(z.size())));
  }
  return out;
}

std::string encode(const std::vector<Eigen::VectorXd>& points) {
  std::string out;
  for (const auto& z : points) {
    const auto n = static_cast<std::uint64_t>(z.size());
    out.append(reinterpret_cast<const char*>(&n), sizeof n);
    out.append(reinterpret_cast<const char*>(z.data()), z.size() * sizeof(double));
  }
  return out;
}

std::vector<Eigen::VectorXd> decode(const std::string& bytes) {
  std::vector<Eigen::VectorXd> out;
  for (size_t at = 0; at + sizeof(std::uint64_t) <= bytes.size();) {
    std::uint64_t n = 0;
    std::memcpy(&n, bytes.data() + at, sizeof n);
    at += sizeof n;
    Eigen::VectorXd z(static_cast<long>(n));
    std::memcpy(z.data(), bytes.data() + at, n * sizeof(double));
    at += n * sizeof(double);
    out.push_back(std::move(z));
  }
  return out;
}

std::string describe(const json& entry, const std::vector<SweepAxis>& axes) {
  std::string at;
  for (const auto& a : axes) {
    char value[32];
    std::snprintf(value, sizeof value, "%.6g", entry["parameters"][a.name].get<double>());
    at += (at.empty() ? "" : ", ") + a.name + " = " + value;
  }
  const json& c = entry["by_class"];
  std::string line = at + ": " + std::to_string(entry["solutions"].get<int>()) + " solutions (" +
                     std::to_string(c["coordinated"].get<int>()) + " coordinated, " +
                     std::to_string(c["uncoordinated"].get<int>()) + " uncoordinated)";
  const json& top = entry["leading_intervals"];
  if (top.empty()) return line + ", no interval has mass";
  if (!entry["coordination_pays"].get<bool>()) return line + ", p* = q: coordination does not pay";
  char p[64];
  std::snprintf(p, sizeof p, "%.4f", top[0]["p"].get<double>());
  return line + ", leading [" + interval_name(top[0]["stages"].get<std::vector<int>>()) +
         "] p* = " + p;
}

}  // namespace

int run_sweep(const std::vector<std::string>& args) {
  po::options_description d("coordkit sweep options");
  d.add_options()("file", po::value<std::string>()->required(), "problem file")(
      "out,o", po::value<std::string>()->default_value("sweep"),
      "the sweep's directory: points/NNNN/report.json, summary.json, figures")(
      "resume", po::value<std::string>()->implicit_value(""),
      "finish the sweep in DIR (default: --out): the points it finished are kept")(
      "continuation", "start each point also from its neighbour's solutions (warm starts)")(
      "no-plots", "no figures")("quiet,q", "no progress and no table");
  add_setting_options(d);
  add_compile_options(d);
  po::variables_map vm;
  if (!parse_command_line(
          args, d, "file",
          "usage: coordkit sweep FILE --param NAME=FROM:TO:POINTS [--param ...] [--out DIR]\n"
          "                           [--resume [DIR]] [--continuation] [analysis options]\n"
          "The analysis at every point of a grid of parameter values (a --param without a\n"
          "range fixes the parameter); one report per point and a summary with figures.\n"
          "Under mpirun the processes share each point's starts.",
          vm))
    return kOk;
  const std::string file = vm["file"].as<std::string>();
  const problems::LoadOptions base = load_options(vm);
  std::vector<SweepAxis> axes;
  std::vector<std::pair<std::string, std::string>> fixed;
  for (const auto& [name, value] : base.parameters) {
    if (auto axis = parse_axis(name, value))
      axes.push_back(*axis);
    else
      fixed.emplace_back(name, value);
  }
  if (axes.empty())
    throw UsageError("a sweep needs at least one --param NAME=FROM:TO:POINTS (tau=0.4:0.62:30)");
  if (axes.size() > 2) throw UsageError("a sweep has at most two parameter ranges");
  const SweepGrid grid(axes);
  const bool continuation = vm.count("continuation") > 0;
  const bool quiet = vm.count("quiet") > 0 || !is_writer();
  const std::string dir_name = vm.count("resume") && !vm["resume"].as<std::string>().empty()
                                   ? vm["resume"].as<std::string>()
                                   : vm["out"].as<std::string>();
  const fs::path dir(dir_name);

  // Point `index` as the analysis sees it: the file with the fixed and the swept parameters.
  auto load_point = [&](int index) {
    problems::LoadOptions o = base;
    o.parameters = fixed;
    const auto values = grid.values(index);
    for (size_t k = 0; k < axes.size(); ++k)
      o.parameters.emplace_back(axes[k].name, exact(values[k]));
    return problems::load_game(file, o);
  };
  auto settings_of = [&](const problems::Game& game, int horizon) {
    interval::RunSettings s = interval::file_settings(game);
    apply_setting_options(vm, s);
    if (const std::string e = s.analysis.validate(horizon); !e.empty())
      throw UsageError("settings: " + e);
    return s;
  };
  // The first point, loaded before anything is written: a bad file or parameter fails here.
  const problems::Game first = load_point(0);
  const json wanted = manifest(file, grid, fixed, settings_json(settings_of(first, first.horizon)),
                               vm, continuation);
  const fs::path manifest_path = dir / "sweep.json";
  // Rank 0 looks at the directory and every process follows its verdict (a process that looked
  // after rank 0 wrote the manifest would see a sweep there).
  std::string refusal =
      is_writer() ? refusal_to_start(manifest_path, wanted, vm.count("resume") > 0) : std::string();
  refusal = from_rank_zero(refusal);
  if (!refusal.empty()) throw UsageError(refusal);
  ensure_directory(dir.string());
  write_json(manifest_path.string(), wanted);

  // The finished points, as rank 0 sees them, on every process.
  std::string done_flags(static_cast<size_t>(grid.size()), '0');
  if (is_writer())
    for (int i = 0; i < grid.size(); ++i)
      if (finished(dir / point_report(i))) done_flags[static_cast<size_t>(i)] = '1';
  done_flags = from_rank_zero(done_flags);
  const auto done = [&](int i) { return done_flags[static_cast<size_t>(i)] == '1'; };
  const int already = static_cast<int>(std::count(done_flags.begin(), done_flags.end(), '1'));
  if (!quiet && already > 0)
    std::cerr << "resuming: " << already << " of " << grid.size() << " points are done\n";

  std::map<int, json> entries;  // summaries of the points computed now
  std::map<int, std::vector<Eigen::VectorXd>> solutions;
  const auto begin = std::chrono::steady_clock::now();
  int computed = 0;
  long starts_done = 0;  // by this run, over every process
  for (int i = 0; i < grid.size(); ++i) {
    if (done(i)) continue;
    const auto point_begin = std::chrono::steady_clock::now();
    const problems::Game game = i == 0 ? first : load_point(i);
    const problems::CompiledGame cg = problems::compile(game, compile_options(vm));
    interval::RunSettings s = settings_of(game, cg.horizon());
    s.analysis.multistart.processes = process_group();
    if (continuation) {
      const int from = grid.neighbour(i);
      if (from >= 0 && !solutions.count(from))  // finished before: rank 0 reads its report
        solutions[from] = decode(from_rank_zero(
            is_writer() ? encode(stored_solutions(dir / point_report(from))) : std::string()));
      if (from >= 0)
        for (const auto& z : solutions[from])
          if (z.size() == static_cast<long>(cg.num_variables() + cg.num_constraints()))
            s.analysis.given_starts.push_back(z);
    }
    const interval::Analysis a = interval::run_analysis(cg, s.analysis);
    auto report = make_report(cg, file, a);
    report["problem"]["horizon_overridden"] = game.horizon_overridden;
    const fs::path path = dir / point_report(i);
    ensure_directory(path.parent_path().string());
    const std::string text = report.dump(2) + "\n";
    write_output(path.string(), text);
    entries[i] = point_summary(nlohmann::json::parse(text), i, axes);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - point_begin).count();
    for (const auto& sol : a.multistart.solutions) solutions[i].push_back(sol.z);
    // Neighbours are at most a row back: older solutions are no longer needed.
    solutions.erase(solutions.begin(), solutions.lower_bound(i - axes.back().points));
    ++computed;
    if (!quiet) {
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
      const int left = grid.size() - already - computed;
      char time[64];
      std::snprintf(time, sizeof time, " (%.1f s; about %.0f s left)", seconds,
                    elapsed / computed * left);
      starts_done += static_cast<long>(a.multistart.solution_of_start.size());
      std::cerr << "[" << already + computed << "/" << grid.size() << " points, " << starts_done
                << " starts] " << describe(entries[i], axes) << time << '\n';
    }
  }

  if (!is_writer()) return kOk;
  json points = json::array();
  for (int i = 0; i < grid.size(); ++i) {
    if (entries.count(i)) {
      points.push_back(entries[i]);
      continue;
    }
    std::ifstream in(dir / point_report(i));
    points.push_back(point_summary(nlohmann::json::parse(in), i, axes));
  }
  json summary = wanted;
  summary["schema"] = "coordkit.sweep-summary";
  summary["points"] = points;
  const std::string summary_text = summary.dump(2) + "\n";
  write_output((dir / "summary.json").string(), summary_text);
  if (!vm.count("quiet")) {
    for (const auto& p : points) std::cout << describe(p, axes) << '\n';
    std::cout << grid.size() << " points (" << computed
              << " computed now); summary: " << (dir / "summary.json").string() << '\n';
  }
  if (!vm.count("no-plots")) {
    const auto files = plot_sweep(nlohmann::json::parse(summary_text), dir.string());
    if (!vm.count("quiet"))
      std::cout << "figures: " << files.size() / 3 << " in " << dir.string() << '\n';
  }
  return kOk;
}

}  // namespace coordkit::app
