// The coordkit command line, run as a user runs it: exit codes, messages, JSON numbers.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include "cli.hpp"
#include "coordkit/problems/input_error.hpp"
#include "test_support.hpp"

namespace {

struct CliRun {
  int exit_code = -1;
  std::string out;  // stdout and stderr
};

// A shell command line's exit code and output.
CliRun run_shell(const std::string& cmd) {
  const auto r = coordkit::test::run_shell(cmd);
  return {r.exit_code, r.out};
}

CliRun run_with_env(const std::string& env, const std::string& args) {
  return run_shell((env.empty() ? "" : "env " + env + " ") + std::string(COORDKIT_CLI) + " " +
                   args + " 2>&1");
}

CliRun run(const std::string& args) { return run_with_env("", args); }

// The CLI under `ulimit -v KB` (the shell's limit on the address space).
CliRun run_with_memory_limit(long kilobytes, const std::string& args) {
  return run_shell("ulimit -v " + std::to_string(kilobytes) + "; " + std::string(COORDKIT_CLI) +
                   " " + args + " 2>&1");
}

std::string temp_file(const std::string& name, const std::string& content) {
  const auto path = std::filesystem::temp_directory_path() / ("coordkit_cli_" + name);
  std::ofstream(path) << content;
  return path.string();
}

}  // namespace

// Ipopt and Open MPI are opened when used (solvers/src/ipopt_c_api.hpp, app/mpi_calls.hpp), not
// loaded with every command: together they were half of the CLI's start-up. The loader's trace
// lists what the executable needs.
TEST(Cli, StartsWithoutLoadingIpoptOrOpenMpi) {
  const CliRun r =
      run_shell("env LD_TRACE_LOADED_OBJECTS=1 " + std::string(COORDKIT_CLI) + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("libstdc++"), std::string::npos) << r.out;  // the trace ran
  for (const char* library : {"libipopt", "libdmumps", "libgfortran", "libmpi", "libopen-pal"})
    EXPECT_EQ(r.out.find(library), std::string::npos) << library << " in\n" << r.out;
}

// Reports are streamed into their file: the bytes must be dump(2)'s and a newline, keys in the
// order they were set (not sorted), and a file that cannot be written leaves nothing behind.
TEST(Cli, StreamedJsonIsTheDumpedText) {
  nlohmann::ordered_json j;
  j["zeta"] = 1.0 / 3.0;
  j["alpha"] = {{"b", {1, 2, 3}}, {"a", nullptr}, {"text", "quote \" and \u00e9"}};
  j["empty"] = nlohmann::ordered_json::object();
  j["big"] = std::vector<double>(5000, -1.25e-300);  // more than one stream buffer
  const auto path = std::filesystem::temp_directory_path() / "coordkit_cli_streamed.json";
  coordkit::app::write_json(path.string(), j);
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, j.dump(2) + "\n");
  EXPECT_LT(text.find("zeta"), text.find("alpha"));
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  const auto missing = std::filesystem::temp_directory_path() / "coordkit_no_such_dir" / "r.json";
  EXPECT_THROW(coordkit::app::write_json(missing.string(), j), coordkit::problems::InputError);
  EXPECT_FALSE(std::filesystem::exists(missing.parent_path()));
}

TEST(Cli, CheckReportsTheStructureOfEveryDataFile) {
  const CliRun r = run("check " + coordkit::test::data_path("paper/dynamic_T6.yaml") + " " +
                       coordkit::test::data_path("robots/swap_2d.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("variables: 12"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Lagrangian Hessian 78 (lower triangle)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("20 shared, 160 private"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("non-smooth functions: none"), std::string::npos) << r.out;
}

TEST(Cli, CheckFlagsNonSmoothFunctions) {
  const std::string f = temp_file("nonsmooth.yaml",
                                  "agents:\n  - {name: a, controls: [u]}\nobjective:\n"
                                  "  - expr: \"abs(a.u) + max(a.u, 0) + hypot(a.u, 1)\"\n");
  const CliRun r = run("check " + f);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("non-smooth functions: abs (at 0) hypot (at (0, 0)) max (where its "
                       "arguments tie)"),
            std::string::npos)
      << r.out;
}

TEST(Cli, BadProblemFileExitsOneWithFileLineColumn) {
  const std::string file = std::string(COORDKIT_TEST_INPUTS) + "/unknown_agent.yaml";
  const CliRun r = run("check " + file);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find(file + ":6:20: error: unknown agent 'c'"), std::string::npos) << r.out;
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run("check").exit_code, 2);
  EXPECT_EQ(run("frobnicate").exit_code, 2);
  EXPECT_EQ(run("check x.yaml --no-such-option").exit_code, 2);
  EXPECT_EQ(
      run("check " + coordkit::test::data_path("paper/static.yaml") + " --param tau").exit_code, 2);
  EXPECT_EQ(run("--help").exit_code, 0);
  EXPECT_EQ(run("eval --help").exit_code, 0);
}

TEST(Cli, EvalAtTheCoordinatedSolutionOfTheStaticGame) {
  const double c = std::sqrt(1.5 * 1.5 / 4 * std::log(2 / (0.5 * 1.5 * 1.5)));
  char point[200];
  std::snprintf(point, sizeof point, "{\"variables\": {\"a.x[1]\": %.17g, \"b.y[1]\": %.17g}}", c,
                -c);
  const std::string pfile = temp_file("point.json", point);
  const auto out = std::filesystem::temp_directory_path() / "coordkit_cli_eval.json";
  std::filesystem::remove(out);
  const CliRun r = run("eval " + coordkit::test::data_path("paper/static.yaml") + " --at " + pfile +
                       " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(std::ifstream(out));
  EXPECT_NEAR(j["objectives"][0]["value"].get<double>(), 0.88614, 1e-5);
  EXPECT_NEAR(j["objectives"][0]["gradient"]["a.x[1]"].get<double>(), 0.0, 1e-14);
  const auto& h = j["lagrangian_hessians"][0];
  EXPECT_EQ(h["structural_nonzeros"].get<int>(), 3);
  // Off-diagonal entry -A with A = phi (4 s^2 - 2) / rho^2 = 0.0753636...
  EXPECT_NEAR(h["lower_triangle"][1][2].get<double>(),
              -0.5625 * (4 * std::log(16.0 / 9.0) - 2) / 2.25, 1e-12);
}

TEST(Cli, EvalRejectsABadPointWithoutWritingOutput) {
  const std::string pfile = temp_file("bad_point.json", "{\"variables\": {\"a.x[1]\": 1.0}}");
  const auto out = std::filesystem::temp_directory_path() / "coordkit_cli_never.json";
  std::filesystem::remove(out);
  const CliRun r = run("eval " + coordkit::test::data_path("paper/static.yaml") + " --at " + pfile +
                       " --out " + out.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("misses 1 of 2 entries, the first is 'b.y[1]'"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));
  const std::string syntax = temp_file("syntax.json", "{\"variables\":\n  [1, 2,, 3]}");
  const CliRun s =
      run("eval " + coordkit::test::data_path("paper/static.yaml") + " --at " + syntax);
  EXPECT_EQ(s.exit_code, 1);
  EXPECT_NE(s.out.find(syntax + ":2:"), std::string::npos) << s.out;
}

namespace {
nlohmann::json report_without_timing(const std::string& path) {
  auto j = nlohmann::json::parse(std::ifstream(path));
  j["starts"].erase("seconds");
  j["starts"].erase("threads");
  return j;
}
}  // namespace

TEST(Cli, AnalyzeWritesTheSameReportForAnyThreadCount) {
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_analyze";
  std::filesystem::remove_all(dir);
  const std::string file = coordkit::test::data_path("paper/dynamic_T6.yaml");
  const CliRun one =
      run("analyze " + file + " --starts 200 --threads 1 --out " + (dir / "one").string());
  ASSERT_EQ(one.exit_code, 0) << one.out;
  EXPECT_NE(one.out.find("coordination problem: objective"), std::string::npos) << one.out;
  const CliRun two =
      run("analyze " + file + " --starts 200 --threads 2 --quiet --out " + (dir / "two").string());
  ASSERT_EQ(two.exit_code, 0) << two.out;
  EXPECT_TRUE(two.out.empty()) << two.out;
  const auto a = report_without_timing((dir / "one" / "report.json").string());
  const auto b = report_without_timing((dir / "two" / "report.json").string());
  EXPECT_EQ(a, b);
  EXPECT_EQ(a["schema_version"].get<int>(), 1);
  EXPECT_EQ(a["settings"]["multistart"]["starts"].get<int>(), 200);
  EXPECT_EQ(a["settings"]["multistart"]["seed"].get<int>(), 1);  // from the file
  EXPECT_LE(a["coordination"]["kkt_residual"].get<double>(), 1e-12);
  double total = 0;
  for (const auto& I : a["intervals"]) total += I["p"].get<double>();
  EXPECT_NEAR(total, 1.0, 1e-12);
  for (const auto& s : a["solutions"]) {
    EXPECT_LE(s["solve"]["natural_residual"].get<double>(), 1e-10);
    EXPECT_LE(s["kkt"]["max"].get<double>(), 1e-9);  // recomputed from the game
    EXPECT_TRUE(s["kkt"]["stationarity"].contains("b"));
  }
}

TEST(Cli, AnalyzeRejectsBadSettings) {
  const std::string file = coordkit::test::data_path("paper/dynamic_T10.yaml");
  const CliRun r =
      run("analyze " + file + " --family all-subsets --starts 0 --quiet --out /tmp/never");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("starts = 0"), std::string::npos) << r.out;
}

namespace {
// Width and height from a PNG's IHDR chunk (bytes 16..23, big-endian).
std::pair<unsigned, unsigned> png_size(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  unsigned char h[24] = {};
  in.read(reinterpret_cast<char*>(h), 24);
  if (!in || h[1] != 'P' || h[2] != 'N' || h[3] != 'G') return {0, 0};
  auto be = [&](int o) {
    return (unsigned(h[o]) << 24) | (unsigned(h[o + 1]) << 16) | (unsigned(h[o + 2]) << 8) |
           h[o + 3];
  };
  return {be(16), be(20)};
}

// A fresh T = 6 report in a directory of the test's own (ctest runs tests in parallel).
std::filesystem::path t6_report(const std::string& test, const std::string& extra = "") {
  const auto dir = std::filesystem::temp_directory_path() / ("coordkit_cli_plot_" + test);
  std::filesystem::remove_all(dir);
  const CliRun r = run("analyze " + coordkit::test::data_path("paper/dynamic_T6.yaml") +
                       " --starts 300 --quiet --out " + dir.string() + extra);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return dir / "report.json";
}

size_t files_in(const std::filesystem::path& dir) {
  size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}
}  // namespace

TEST(CliPlot, T6ReportGivesFiguresOfTheExpectedSize) {
  const auto report = t6_report("sizes");
  const auto out = report.parent_path() / "figures";
  const CliRun r = run("plot " + report.string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const auto& [name, w, h] : {std::tuple{"trajectories", 1400u, 900u},
                                   {"p_heatmap", 900u, 800u},
                                   {"fbar_heatmap", 900u, 800u}}) {
    const auto png = out / (std::string(name) + ".png");
    ASSERT_TRUE(std::filesystem::exists(png)) << png;
    EXPECT_GT(std::filesystem::file_size(png), 5000u) << png;
    EXPECT_EQ(png_size(png), std::make_pair(w, h)) << png;
    EXPECT_GT(std::filesystem::file_size(out / (std::string(name) + ".svg")), 5000u);
  }
  EXPECT_FALSE(std::filesystem::exists(out / "landscape.png"));  // only for two-variable games
  // A relative output directory works too (gnuplot runs in a directory of its own).
  const std::string relative = "coordkit_relative_figures";
  std::filesystem::remove_all(relative);
  const CliRun rel = run("plot " + report.string() + " --out " + relative);
  ASSERT_EQ(rel.exit_code, 0) << rel.out;
  EXPECT_EQ(png_size(std::filesystem::path(relative) / "p_heatmap.png"),
            std::make_pair(900u, 800u));
  std::filesystem::remove_all(relative);
}

TEST(CliPlot, StaticReportHasTheLandscapeFigures) {
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_plot_static";
  std::filesystem::remove_all(dir);
  const CliRun r = run("analyze " + coordkit::test::data_path("paper/static.yaml") +
                       " --quiet --plots --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(png_size(dir / "landscape.png"), std::make_pair(900u, 800u));
  EXPECT_EQ(png_size(dir / "slice.png"), std::make_pair(900u, 500u));
  EXPECT_EQ(png_size(dir / "hessians.png"), std::make_pair(1200u, 900u));
}

TEST(CliPlot, TruncatedReportIsAClearErrorAndWritesNothing) {
  const auto report = t6_report("truncated");
  std::ifstream in(report);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto dir = report.parent_path() / "bad";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "truncated.json") << text.substr(0, text.size() / 2);
  auto j = nlohmann::json::parse(text);
  j["solutions"][0].erase("states");
  std::ofstream(dir / "missing.json") << j.dump();
  for (const char* name : {"truncated.json", "missing.json"}) {
    const CliRun r = run("plot " + (dir / name).string() + " --out " + dir.string());
    EXPECT_EQ(r.exit_code, 1) << r.out;
    EXPECT_NE(r.out.find(name), std::string::npos) << r.out;
    EXPECT_EQ(files_in(dir), 2u) << "nothing but the two bad reports";
  }
  const CliRun missing = run("plot " + (dir / "missing.json").string() + " --out " + dir.string());
  EXPECT_NE(missing.out.find("solutions[0]: missing field 'states'"), std::string::npos)
      << missing.out;
}

TEST(CliPlot, MissingGnuplotNamesThePackage) {
  const auto report = t6_report("no_gnuplot");
  const auto out = report.parent_path() / "no-gnuplot";
  const CliRun r =
      run_with_env("PATH=/nonexistent", "plot " + report.string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 3) << r.out;
  EXPECT_NE(r.out.find("gnuplot-nox"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out / "trajectories.png"));
}

// plot killed while gnuplot runs (a stand-in that sleeps): gnuplot is stopped, the temporary
// directory removed, nothing written, and plot ends by the signal it got (143 = 128 + SIGTERM).
TEST(CliPlot, KilledPlotStopsGnuplotAndLeavesNothingBehind) {
  const auto report = t6_report("killed");
  const auto dir = report.parent_path();
  const auto bin = dir / "bin", out = dir / "figures", pid = dir / "gnuplot.pid";
  std::filesystem::create_directories(bin);
  std::ofstream(bin / "gnuplot") << "#!/bin/sh\necho $$ > " << pid.string() << "\nexec sleep 60\n";
  std::filesystem::permissions(bin / "gnuplot", std::filesystem::perms::owner_all);
  const CliRun r = run_shell(
      "PATH=" + bin.string() + ":$PATH " + std::string(COORDKIT_CLI) + " plot " + report.string() +
      " --out " + out.string() + " >/dev/null 2>&1 & ck=$!; for i in $(seq 200); do [ -s " +
      pid.string() + " ] && break; sleep 0.05; done; kill -TERM $ck; wait $ck; echo \"rc=$?\"; " +
      "kill -0 $(cat " + pid.string() + ") 2>/dev/null && echo gnuplot-running; true");
  EXPECT_NE(r.out.find("rc=143"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("gnuplot-running"), std::string::npos) << r.out;
  ASSERT_TRUE(std::filesystem::exists(pid)) << "the stand-in gnuplot never ran";
  EXPECT_EQ(files_in(out), 0u) << "no temporary directory, no figure";
}

namespace {
std::filesystem::path write_json(const std::filesystem::path& p, const nlohmann::json& j) {
  std::ofstream(p) << j.dump(1);
  return p;
}
}  // namespace

TEST(CliVerify, FreshReportVerifiesAndTamperingIsCaught) {
  const auto report = t6_report("verify");
  const CliRun ok = run("verify " + report.string());
  ASSERT_EQ(ok.exit_code, 0) << ok.out;
  EXPECT_NE(ok.out.find(", 0 failed"), std::string::npos) << ok.out;
  const auto original = nlohmann::json::parse(std::ifstream(report));
  const auto dir = report.parent_path();

  auto moved = original;  // a variable off by 1e-3: stationarity fails
  moved["solutions"][0]["variables"]["a"]["u"][2] =
      moved["solutions"][0]["variables"]["a"]["u"][2].get<double>() + 1e-3;
  const CliRun r1 = run("verify " + write_json(dir / "moved.json", moved).string());
  EXPECT_EQ(r1.exit_code, 3) << r1.out;
  EXPECT_NE(r1.out.find("FAIL: residual"), std::string::npos) << r1.out;

  auto relabelled = original;  // a verdict that the numbers do not support
  for (auto& s : relabelled["solutions"])
    if (s["class"] == "uncoordinated") s["class"] = "coordinated";
  const CliRun r2 = run("verify " + write_json(dir / "relabelled.json", relabelled).string());
  EXPECT_EQ(r2.exit_code, 3) << r2.out;
  EXPECT_NE(r2.out.find("FAIL: class"), std::string::npos) << r2.out;

  auto costly = original;
  costly["solutions"][1]["team_cost"] =
      costly["solutions"][1]["team_cost"].get<double>() * (1 + 1e-6);
  const CliRun r3 = run("verify " + write_json(dir / "costly.json", costly).string());
  EXPECT_EQ(r3.exit_code, 3) << r3.out;
  EXPECT_NE(r3.out.find("FAIL: cost"), std::string::npos) << r3.out;
}

TEST(CliVerify, WrongSchemaMissingFieldOrOtherProblemAreClearErrors) {
  const auto report = t6_report("verify_errors");
  const auto original = nlohmann::json::parse(std::ifstream(report));
  const auto dir = report.parent_path();
  auto v2 = original;
  v2["schema_version"] = 2;
  const CliRun a = run("verify " + write_json(dir / "v2.json", v2).string());
  EXPECT_EQ(a.exit_code, 1);
  EXPECT_NE(a.out.find("version 2 is not supported (expected 1)"), std::string::npos) << a.out;
  auto missing = original;
  missing["solutions"][0].erase("multipliers");
  const CliRun b = run("verify " + write_json(dir / "missing.json", missing).string());
  EXPECT_EQ(b.exit_code, 1);
  EXPECT_NE(b.out.find("solutions[0]: missing field 'multipliers'"), std::string::npos) << b.out;
  const CliRun c = run("verify " + report.string() + " --problem " +
                       coordkit::test::data_path("paper/dynamic_T10.yaml"));
  EXPECT_EQ(c.exit_code, 1);
  EXPECT_NE(c.out.find("does not match the problem"), std::string::npos) << c.out;
}

// Indices and stages beyond what a report declares are errors naming the field, before anything
// loops over them: a horizon of 2e9 (plot drew a 2e9 x 2e9 heatmap until killed), a set
// [1, 2^31 - 1] (verify expanded it stage by stage until killed), a mirror that does not exist.
TEST(CliVerify, OutOfRangeStagesAndIndicesInAReportAreErrors) {
  const auto report = t6_report("verify_ranges");
  const auto original = nlohmann::json::parse(std::ifstream(report));
  const auto dir = report.parent_path();
  size_t k = 0;
  while (original["solutions"][k]["maximal_coordinated_sets"].empty()) ++k;
  const std::string w = "solutions[" + std::to_string(k) + "]";
  // Beyond any horizon: the schema's bound (stages up to 10^6 + 1); beyond this report's
  // horizon only: the readers' check against T.
  for (const auto& [stage, message] :
       {std::pair{2147483647, w + ".maximal_coordinated_sets[0].set[1]: expected at most "
                                  "1000001, got 2147483647"},
        std::pair{7, w + ".maximal_coordinated_sets: stage 7 is outside 1..6"}}) {
    auto huge_set = original;
    huge_set["solutions"][k]["maximal_coordinated_sets"][0]["set"] = {1, stage};
    const auto huge_set_file = write_json(dir / "huge_set.json", huge_set).string();
    for (const std::string& command :
         {"verify " + huge_set_file,
          "plot " + huge_set_file + " --out " + (dir / "plots").string()}) {
      const CliRun r = run(command);
      EXPECT_EQ(r.exit_code, 1) << command << r.out;
      EXPECT_NE(r.out.find(message), std::string::npos) << r.out;
    }
  }
  auto huge_horizon = original;
  huge_horizon["problem"]["horizon"] = 2000000000;
  const CliRun h = run("plot " + write_json(dir / "huge_horizon.json", huge_horizon).string() +
                       " --out " + (dir / "plots").string());
  EXPECT_EQ(h.exit_code, 1) << h.out;
  EXPECT_NE(h.out.find("problem.horizon: expected at most 1000000, got 2000000000"),
            std::string::npos)
      << h.out;
  auto mirror = original;
  mirror["solutions"][0]["mirrors"] = {99};
  const CliRun m = run("plot " + write_json(dir / "mirror.json", mirror).string() + " --out " +
                       (dir / "plots").string());
  EXPECT_EQ(m.exit_code, 1) << m.out;
  EXPECT_NE(m.out.find("solutions[0].mirrors: solution 99 does not exist"), std::string::npos)
      << m.out;
}

// Non-finite numbers never run silently: a NaN or infinite parameter (in the file or on the
// command line), an infinite tolerance, a NaN verify tolerance (which would pass every check).
TEST(Cli, NonFiniteNumbersAreErrors) {
  const std::string nan_param =
      temp_file("nan_param.yaml",
                "parameters: {tau: 1 / 0}\nagents:\n  - {name: a, controls: [x]}\n"
                "objective: [{expr: \"tau * a.x^2\"}]\n");
  const CliRun a = run("check " + nan_param);
  EXPECT_EQ(a.exit_code, 1) << a.out;
  EXPECT_NE(a.out.find("nan_param.yaml:1:19: error: parameter 'tau' is inf"), std::string::npos)
      << a.out;
  const CliRun b =
      run("check " + coordkit::test::data_path("paper/static.yaml") + " --param tau=nan");
  EXPECT_EQ(b.exit_code, 2) << b.out;  // the command line's value
  EXPECT_NE(b.out.find("expected a finite number"), std::string::npos) << b.out;
  const std::string inf_tol =
      temp_file("inf_tol.yaml",
                "agents:\n  - {name: a, controls: [x]}\nobjective: [{expr: \"a.x^2\"}]\n"
                "analysis: {tolerance: .inf}\n");
  const CliRun c = run("check " + inf_tol);
  EXPECT_EQ(c.exit_code, 1) << c.out;
  EXPECT_NE(c.out.find("finite positive number for tolerance"), std::string::npos) << c.out;
  const auto report = t6_report("nan_tol");
  const CliRun d = run("verify " + report.string() + " --tol nan");
  EXPECT_EQ(d.exit_code, 2) << d.out;
  EXPECT_NE(d.out.find("--tol must be a finite number"), std::string::npos) << d.out;
}

// A seed outside [0, 2^64 - 1] ("-1" used to wrap to 2^64 - 1) and a non-finite start are
// command-line errors, not a run with another seed or a start of NaN.
TEST(Cli, SeedsAndStartsAreChecked) {
  const std::string file = coordkit::test::data_path("paper/static.yaml");
  for (const char* seed : {"-1", "18446744073709551616", "12x"}) {
    const CliRun r = run("analyze " + file + " --quiet --seed " + seed + " --out " +
                         (std::filesystem::temp_directory_path() / "coordkit_cli_seed").string());
    EXPECT_EQ(r.exit_code, 2) << seed << ": " << r.out;
    EXPECT_NE(r.out.find("expected an integer from 0 to 18446744073709551615"), std::string::npos)
        << r.out;
  }
  const CliRun nan_start =
      run("solve " + coordkit::test::data_path("mcp/kojima_shindo_mcp.yaml") + " --start z1=nan");
  EXPECT_EQ(nan_start.exit_code, 2) << nan_start.out;
  EXPECT_NE(nan_start.out.find("--start z1=nan: expected a finite number"), std::string::npos)
      << nan_start.out;
}

// Fail fast from the file (analysis.stagnation_iterations) and the command line: 0 turns both
// stagnation tests off, a positive count restores the gradient test; the report echoes both.
TEST(CliAnalyze, FailFastFromTheFileAndTheCommandLine) {
  const std::string file =
      temp_file("fail_fast.yaml",
                "agents:\n  - {name: a, controls: [x]}\nobjective: [{expr: \"a.x^2\"}]\n"
                "analysis: {starts: 3, stagnation_iterations: 0}\n");
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_fail_fast";
  auto newton = [&](const std::string& extra) {
    std::filesystem::remove_all(dir);
    const CliRun r = run("analyze " + file + " --quiet --out " + dir.string() + extra);
    EXPECT_EQ(r.exit_code, 0) << r.out;
    return nlohmann::json::parse(std::ifstream(dir / "report.json"))["settings"]["newton"];
  };
  const auto off = newton("");
  EXPECT_EQ(off["stagnation_iterations"], 0);
  EXPECT_EQ(off["stagnation_gradient"], 0.0);
  const auto on = newton(" --stagnation-iterations 7");
  EXPECT_EQ(on["stagnation_iterations"], 7);
  EXPECT_EQ(on["stagnation_gradient"], 1e-12);
  const std::string bad =
      temp_file("fail_fast_bad.yaml",
                "agents:\n  - {name: a, controls: [x]}\nobjective: [{expr: \"a.x^2\"}]\n"
                "analysis: {stagnation_iterations: -2}\n");
  const CliRun b = run("check " + bad);
  EXPECT_EQ(b.exit_code, 1) << b.out;
  EXPECT_NE(b.out.find("fail_fast_bad.yaml:4:35: error: expected 0 (no fail fast) or more steps"),
            std::string::npos)
      << b.out;
}

TEST(CliRegress, DifferencesFromTheExpectedOutcomeFail) {
  // An expected outcome is only written from a report whose cross-checks passed.
  const auto unchecked = t6_report("regress_unchecked");
  const auto refused_path = (unchecked.parent_path() / "expected.json").string();
  const CliRun refused = run("regress " + unchecked.string() + " " + refused_path + " --update");
  EXPECT_EQ(refused.exit_code, 3) << refused.out;
  EXPECT_NE(refused.out.find("cross-checks passed"), std::string::npos) << refused.out;
  EXPECT_FALSE(std::filesystem::exists(refused_path));

  const auto report = t6_report("regress", " --checks");
  const auto dir = report.parent_path();
  const auto expected = (dir / "expected.json").string();
  const CliRun w = run("regress " + report.string() + " " + expected + " --update");
  ASSERT_EQ(w.exit_code, 0) << w.out;
  EXPECT_NE(w.out.find("written"), std::string::npos) << w.out;
  const CliRun same = run("regress " + report.string() + " " + expected);
  EXPECT_EQ(same.exit_code, 0) << same.out;
  auto e = nlohmann::json::parse(std::ifstream(expected));
  e["solutions"][0]["team_cost"] = e["solutions"][0]["team_cost"].get<double>() + 1e-3;
  e["leading_intervals"][0]["p"] = 0.5;
  e["iteration_ceiling"] = 1;
  std::ofstream(expected) << e.dump();
  const CliRun diff = run("regress " + report.string() + " " + expected);
  EXPECT_EQ(diff.exit_code, 3) << diff.out;
  EXPECT_NE(diff.out.find("3 differences"), std::string::npos) << diff.out;
  EXPECT_NE(diff.out.find("solution 0 (by cost)"), std::string::npos) << diff.out;
  EXPECT_NE(diff.out.find("above the ceiling 1"), std::string::npos) << diff.out;
  const CliRun update = run("regress " + report.string() + " " + expected + " --update");
  EXPECT_NE(update.out.find("what changed"), std::string::npos) << update.out;
  EXPECT_EQ(run("regress " + report.string() + " " + expected).exit_code, 0);
}

// A sampled expected outcome compares only the solutions found at least robust_hits times:
// a rarely found one may be missing, a frequently found one may not.
TEST(CliRegress, SampledOutcomesCompareTheFrequentlyFoundSolutions) {
  const auto report = t6_report("regress_sampled", " --checks");
  const auto expected = (report.parent_path() / "expected.json").string();
  ASSERT_EQ(run("regress " + report.string() + " " + expected + " --update").exit_code, 0);
  auto e = nlohmann::json::parse(std::ifstream(expected));
  e["sampled"] = true;
  e["robust_hits"] = 3;
  e["leading_intervals"][0]["p"] = 0.5;  // not compared for a sampled problem
  auto& sols = e["solutions"];
  ASSERT_GE(sols.size(), 2u);
  sols[0]["hits"] = 1;  // rare: its absence is no difference
  sols[0]["team_cost"] = sols[0]["team_cost"].get<double>() + 1.0;
  std::ofstream(expected) << e.dump();
  const CliRun rare = run("regress " + report.string() + " " + expected);
  EXPECT_EQ(rare.exit_code, 0) << rare.out;
  sols[0]["hits"] = 5;  // frequent: it must be found
  std::ofstream(expected) << e.dump();
  const CliRun frequent = run("regress " + report.string() + " " + expected);
  EXPECT_EQ(frequent.exit_code, 3) << frequent.out;
  EXPECT_NE(frequent.out.find("(found 5 times) is missing"), std::string::npos) << frequent.out;
}

// Mirror images and deflation roots have no hits: weighted by hits, a mirror carries its twin's
// and a deflation root counts once (it used to divide 0 by 0 and exit 4).
TEST(CliAnalyze, WeightByHitsWithDeflationOnlySolutions) {
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_weight_by_hits";
  std::filesystem::remove_all(dir);
  const CliRun r = run("analyze " + coordkit::test::data_path("paper/static.yaml") +
                       " --search deflation --weight-by-hits --quiet --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto rep = nlohmann::json::parse(std::ifstream(dir / "report.json"));
  double total = 0;
  for (const auto& i : rep["intervals"]) {
    ASSERT_TRUE(i["p"].is_number()) << i.dump();
    total += i["p"].get<double>();
    if (!i["fbar"].is_null()) {
      EXPECT_TRUE(std::isfinite(i["fbar"].get<double>())) << i.dump();
    }
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
}

TEST(CliAnalyze, DeflatedSearchFromTheProblemFile) {
  const std::string f = temp_file(
      "deflation.yaml",
      "agents:\n  - {name: a, controls: [x]}\nobjective: [{expr: \"a.x^4/4 - a.x^2/2\"}]\n"
      "analysis: {search: deflation, deflation_starts: 1, deflation_power: 2, "
      "deflation_norm: all, max_deflations: 5}\n");
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_deflation";
  std::filesystem::remove_all(dir);
  const CliRun r = run("analyze " + f + " --quiet --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "report.json"));
  EXPECT_EQ(j["settings"]["search"], "deflation");
  EXPECT_EQ(j["settings"]["deflation"]["power"].get<double>(), 2.0);
  EXPECT_EQ(j["settings"]["deflation"]["norm"], "all");
  EXPECT_EQ(j["completeness"]["deflation"]["found"].get<int>(), 3);  // x = -1, 0, 1
  EXPECT_TRUE(j["completeness"]["good_turing"].is_null());
  std::set<long> roots;
  for (const auto& s : j["solutions"]) {
    EXPECT_EQ(s["origin"], "deflation");
    roots.insert(std::lround(s["variables"]["a"]["x"][0].get<double>()));
  }
  EXPECT_EQ(roots, (std::set<long>{-1, 0, 1}));
  const CliRun bad = run("analyze " + f + " --search everything --quiet --out " + dir.string());
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
}

TEST(CliAnalyze, SparseConeRouteReportVerifiesAndPlots) {
  // The sparse route computes no eigenvalues: the report carries nulls, verify recomputes the
  // verdicts with the same route, and plot still draws every figure.
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_sparse_route";
  std::filesystem::remove_all(dir);
  const CliRun a = run("analyze " + coordkit::test::data_path("robots/swap_2d.yaml") +
                       " --starts 20 --quiet --cone-route sparse --out " + dir.string());
  ASSERT_EQ(a.exit_code, 0) << a.out;
  std::ifstream in(dir / "report.json");
  const auto report = nlohmann::json::parse(in);
  EXPECT_EQ(report["settings"]["second_order"]["cone_route"], "sparse");
  ASSERT_FALSE(report["solutions"].empty());
  for (const auto& s : report["solutions"]) {
    EXPECT_EQ(s["evidence"]["route"], "sparse");
    EXPECT_TRUE(s["evidence"]["full_min_eigenvalue"].is_null());
    EXPECT_TRUE(s["evidence"]["exact"].get<bool>());
  }
  const CliRun v = run("verify " + (dir / "report.json").string());
  EXPECT_EQ(v.exit_code, 0) << v.out;
  const CliRun p =
      run("plot " + (dir / "report.json").string() + " --out " + (dir / "fig").string());
  EXPECT_EQ(p.exit_code, 0) << p.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "fig" / "robots.png"));
  EXPECT_EQ(run("analyze " + coordkit::test::data_path("robots/swap_2d.yaml") +
                " --cone-route diagonal --out " + dir.string())
                .exit_code,
            2);
}

TEST(CliAnalyze, HorizonOverrideIsAnalysedAndVerified) {
  // --horizon changes T (here with the time step that keeps the total time); verify recompiles
  // the file with the same horizon because the report says it was overridden.
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_horizon";
  std::filesystem::remove_all(dir);
  const CliRun a = run("analyze " + coordkit::test::data_path("robots/swap_2d.yaml") +
                       " --horizon 40 --param dt=0.125 --starts 6 --quiet --out " + dir.string());
  ASSERT_EQ(a.exit_code, 0) << a.out;
  const auto report = nlohmann::json::parse(std::ifstream(dir / "report.json"));
  EXPECT_EQ(report["problem"]["horizon"], 40);
  EXPECT_TRUE(report["problem"]["horizon_overridden"].get<bool>());
  EXPECT_EQ(report["problem"]["variables"].size(), 2u * 6u * 40u);
  ASSERT_FALSE(report["solutions"].empty());
  const CliRun v = run("verify " + (dir / "report.json").string());
  EXPECT_EQ(v.exit_code, 0) << v.out;
  EXPECT_EQ(run("analyze " + coordkit::test::data_path("robots/swap_2d.yaml") +
                " --horizon 0 --out " + dir.string())
                .exit_code,
            2);
}

// A setting from the file reaches the analysis, the report echoes it, and verify reads it back:
// with relative_tolerance 0.5 the coordinated T = 6 solutions (smallest eigenvalue 1, spectral
// radius about 2.1) are no longer positive definite, so a verify on the defaults would disagree.
TEST(CliAnalyze, VerifyReadsEverySettingBackFromTheReport) {
  std::ifstream in(coordkit::test::data_path("paper/dynamic_T6.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  const std::string file =
      temp_file("strict_tolerance.yaml", text.str() + "  relative_tolerance: 0.5\n");
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_settings_echo";
  std::filesystem::remove_all(dir);
  const CliRun a = run("analyze " + file + " --starts 100 --quiet --out " + dir.string());
  ASSERT_EQ(a.exit_code, 0) << a.out;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "report.json"));
  EXPECT_EQ(j["settings"]["second_order"]["relative_tolerance"], 0.5);
  for (const auto& s : j["solutions"]) EXPECT_NE(s["class"], "coordinated");
  const CliRun v = run("verify " + (dir / "report.json").string());
  EXPECT_EQ(v.exit_code, 0) << v.out;
  EXPECT_NE(v.out.find(", 0 failed"), std::string::npos) << v.out;
}

// Threads the system cannot create (here: 1000 thread stacks in a 400 MB address space) are not
// used; the analysis runs on those it has, with the same solutions. It used to terminate with
// "terminate called without an active exception".
TEST(Cli, AThousandThreadsUnderAMemoryLimitGiveTheSameResults) {
#ifdef COORDKIT_SANITIZED
  GTEST_SKIP() << "a sanitizer's shadow memory alone exceeds the address-space limit";
#endif
  const std::string file = coordkit::test::data_path("paper/dynamic_T6.yaml");
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_thread_limit";
  std::filesystem::remove_all(dir);
  const CliRun limited = run_with_memory_limit(
      400000,
      "analyze " + file + " --starts 1000 --threads 1000 --quiet --out " + (dir / "a").string());
  ASSERT_EQ(limited.exit_code, 0) << limited.out;
  const CliRun plain =
      run("analyze " + file + " --starts 1000 --threads 2 --quiet --out " + (dir / "b").string());
  ASSERT_EQ(plain.exit_code, 0) << plain.out;
  auto a = nlohmann::json::parse(std::ifstream(dir / "a" / "report.json"));
  auto b = nlohmann::json::parse(std::ifstream(dir / "b" / "report.json"));
  // 1000 asked for: the machine's threads run (ThreadSafety.ThreadsThatCannotBeCreatedAreNotUsed
  // tests the pool itself beyond what the system can create).
  const int threads = a["starts"]["threads"];
  EXPECT_EQ(threads, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  for (auto* j : {&a, &b}) {
    (*j)["starts"].erase("threads");
    (*j)["starts"].erase("seconds");
  }
  EXPECT_EQ(a["solutions"], b["solutions"]);
  EXPECT_EQ(a["starts"], b["starts"]);
  EXPECT_EQ(a["coordination"], b["coordination"]);
}

// A root of F whose cost is not finite (log of a negative number with a finite derivative) is no
// solution: the start counts as failed, and a run that finds no solution exits 3 with the report
// written. One such root used to stop the whole analysis with an internal error (exit 4).
TEST(Cli, NoSolutionIsAFailedComputationAndNaNCostsAreNoSolutions) {
  const std::string file = temp_file(
      "nan_cost.yaml",
      "agents:\n  - {name: a, controls: [x]}\n"
      "objective: [{expr: \"(a.x - 2)^2 + 1e-9 * log(a.x - 1e6)\"}]\nanalysis: {starts: 12}\n");
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_nan_cost";
  std::filesystem::remove_all(dir);
  const CliRun a = run("analyze " + file + " --quiet --out " + dir.string());
  EXPECT_EQ(a.exit_code, 3) << a.out;
  EXPECT_NE(a.out.find("no solution: none of the 12 starts converged (12 non-finite cost)"),
            std::string::npos)
      << a.out;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "report.json"));
  EXPECT_EQ(j["starts"]["failed_by_status"]["non-finite cost"], 12);
  EXPECT_TRUE(j["solutions"].empty());
  const CliRun s = run("solve " + file + " --quiet --out " + (dir / "solve").string());
  EXPECT_EQ(s.exit_code, 3) << s.out;
  EXPECT_NE(s.out.find("no solution"), std::string::npos) << s.out;
}

// A bad item on the command line is a usage error (exit 2) naming the option, not bad input:
// an unknown --param name or --start variable, an empty file name.
TEST(Cli, CommandLineItemsAreUsageErrors) {
  const CliRun p =
      run("check " + coordkit::test::data_path("paper/static.yaml") + " --param nosuch=1");
  EXPECT_EQ(p.exit_code, 2) << p.out;
  EXPECT_NE(p.out.find("coordkit check: --param nosuch=1: unknown parameter 'nosuch'"),
            std::string::npos)
      << p.out;
  const CliRun s = run("solve " + coordkit::test::data_path("mcp/josephy.yaml") +
                       " --start nosuch=1 --quiet --out /tmp/coordkit_cli_never");
  EXPECT_EQ(s.exit_code, 2) << s.out;
  EXPECT_NE(s.out.find("coordkit solve: --start nosuch: unknown variable 'nosuch'"),
            std::string::npos)
      << s.out;
  const CliRun e = run("check ''");
  EXPECT_EQ(e.exit_code, 2) << e.out;
  EXPECT_NE(e.out.find("coordkit check: problem file '': the name is empty"), std::string::npos)
      << e.out;
  const CliRun missing = run("check /nonexistent/problem.yaml");
  EXPECT_EQ(missing.exit_code, 1) << missing.out;  // a file that is not there: bad input
}

// eval at a point outside the domain: NaN and infinity are written as strings (JSON has neither;
// they used to become null) and the command exits 3 naming the first.
TEST(Cli, EvalMarksNonFiniteValues) {
  const std::string file = temp_file(
      "eval_domain.yaml",
      "agents:\n  - {name: a, controls: [x]}\nobjective: [{expr: \"log(a.x - 2) + a.x^2\"}]\n");
  const std::string point = temp_file("eval_domain_point.json", "{\"variables\": {\"a.x[1]\": 1}}");
  const auto out = std::filesystem::temp_directory_path() / "coordkit_cli_eval_domain.json";
  const CliRun r = run("eval " + file + " --at " + point + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 3) << r.out;
  EXPECT_NE(r.out.find("1 value is not finite at this point"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("objectives[0].value = nan"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(std::ifstream(out));
  EXPECT_EQ(j["objectives"][0]["value"], "nan");
  EXPECT_EQ(j["objectives"][0]["gradient"]["a.x[1]"], 1.0);  // 1/(x - 2) + 2x at x = 1
}

// solve on a game file runs the analysis' search: the same solutions, numbered and counted as
// analyze numbers them (it used plain normal starts with random states and found fewer).
TEST(CliSolve, AGameIsSearchedAsAnalyzeSearchesIt) {
  const std::string file = coordkit::test::data_path("robots/swap_2d.yaml");
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_solve_game";
  std::filesystem::remove_all(dir);
  const CliRun s =
      run("solve " + file + " --start none --starts 30 --quiet --out " + (dir / "solve").string());
  ASSERT_EQ(s.exit_code, 0) << s.out;
  const CliRun a =
      run("analyze " + file + " --starts 30 --quiet --out " + (dir / "analyze").string());
  ASSERT_EQ(a.exit_code, 0) << a.out;
  const auto js = nlohmann::json::parse(std::ifstream(dir / "solve" / "report.json"));
  const auto ja = nlohmann::json::parse(std::ifstream(dir / "analyze" / "report.json"));
  ASSERT_EQ(js["solutions"].size(), ja["solutions"].size());
  ASSERT_GE(js["solutions"].size(), 2u);
  EXPECT_EQ(js["starts"]["converged"], ja["starts"]["converged"]);
  for (size_t k = 0; k < js["solutions"].size(); ++k) {
    EXPECT_EQ(js["solutions"][k]["hits"], ja["solutions"][k]["hits"]) << k;
    const auto& u = ja["solutions"][k]["variables"]["b"]["ay"];
    for (size_t t = 0; t < u.size(); ++t)
      EXPECT_EQ(js["solutions"][k]["values"]["b.ay[" + std::to_string(t + 1) + "]"], u[t]);
  }
}

// solve from every named start of a file (`starts:`), one of them by name, or a failed one:
// the report names each start and gives the final point of a failed one; a missing name lists
// the file's starts.
TEST(CliSolve, NamedStartsEachReported) {
  const std::string file = coordkit::test::data_path("mcp/kojima_shindo_mcp.yaml");
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_solve_starts";
  std::filesystem::remove_all(dir);
  const CliRun all = run("solve " + file + " --starts 0 --quiet --out " + (dir / "all").string());
  ASSERT_EQ(all.exit_code, 0) << all.out;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "all" / "report.json"));
  ASSERT_EQ(j["given_starts"].size(), 8u);
  for (size_t k = 0; k < 8; ++k) {
    const auto& g = j["given_starts"][k];
    EXPECT_EQ(g["name"], "mcplib" + std::to_string(k + 1));
    EXPECT_EQ(g["status"], "solved") << g.dump();
    EXPECT_LE(g["natural_residual"].get<double>(), 1e-10);
    EXPECT_GE(g["iterations"].get<int>(), g["final_attempt_iterations"].get<int>());
    EXPECT_FALSE(g.contains("final_point"));
  }
  const CliRun one =
      run("solve " + file + " --start mcplib4 --starts 0 --quiet --out " + (dir / "one").string());
  ASSERT_EQ(one.exit_code, 0) << one.out;
  const auto j1 = nlohmann::json::parse(std::ifstream(dir / "one" / "report.json"));
  ASSERT_EQ(j1["given_starts"].size(), 1u);
  EXPECT_EQ(j1["given_starts"][0]["name"], "mcplib4");
  EXPECT_GT(j1["given_starts"][0]["attempts"].get<int>(), 1);  // the start that needs a fallback
  const CliRun missing = run("solve " + file + " --start mcplib9 --quiet --out " + dir.string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.out.find("it has: mcplib1, mcplib2"), std::string::npos) << missing.out;
  // Billups without the proximal stages: the start fails, nothing converges (exit 3), and the
  // report shows where it ended (outside the box: x < 0).
  const CliRun failed =
      run("solve " + coordkit::test::data_path("mcp/billups.yaml") +
          " --starts 0 --proximal-stages 0 --quiet --out " + (dir / "failed").string());
  EXPECT_EQ(failed.exit_code, 3) << failed.out;
  const auto jf = nlohmann::json::parse(std::ifstream(dir / "failed" / "report.json"));
  ASSERT_EQ(jf["given_starts"].size(), 1u);
  EXPECT_NE(jf["given_starts"][0]["status"], "solved");
  EXPECT_LT(jf["given_starts"][0]["final_point"]["x"].get<double>(), 0.0);
  std::filesystem::remove_all(dir);
}

// eval and check on a kind: mcp file: F, the natural residual and the Jacobian at a point (closed
// forms of Kojima-Shindo at its solution (1, 0, 3, 0)), and the variables with their boxes.
TEST(CliMcp, EvalAndCheckAPlainComplementarityProblem) {
  const std::string file = coordkit::test::data_path("mcp/kojima_shindo_mcp.yaml");
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_eval_mcp";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "at.json") << R"({"variables": {"z1": 1, "z2": 0, "z3": 3, "z4": 0}})";
  const CliRun e = run("eval " + file + " --at " + (dir / "at.json").string() + " --out " +
                       (dir / "eval.json").string());
  ASSERT_EQ(e.exit_code, 0) << e.out;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "eval.json"));
  EXPECT_EQ(j["schema"], "coordkit.eval-mcp/1");
  ASSERT_EQ(j["variables"].size(), 4u);
  // F2 = 2 z1^2 + z1 + z2^2 + 10 z3 + 2 z4 - 2 = 31 > 0 with z2 on its bound; F1 = F3 = 0.
  EXPECT_DOUBLE_EQ(j["variables"][1]["F"].get<double>(), 31.0);
  EXPECT_DOUBLE_EQ(j["variables"][0]["F"].get<double>(), 0.0);
  EXPECT_EQ(j["variables"][0]["upper"], "inf");
  EXPECT_DOUBLE_EQ(j["natural_residual"].get<double>(), 0.0);
  bool found = false;  // dF1/dz1 = 6 z1 + 2 z2 = 6
  for (const auto& entry : j["jacobian"]["entries"])
    if (entry[0] == "F of z1" && entry[1] == "z1") {
      EXPECT_DOUBLE_EQ(entry[2].get<double>(), 6.0);
      found = true;
    }
  EXPECT_TRUE(found);
  std::ofstream(dir / "bad.json") << R"({"variables": {"z1": 1, "z2": 0, "z3": 3, "z4": 0},
                                        "multipliers": {"y": 1}})";
  const CliRun bad = run("eval " + file + " --at " + (dir / "bad.json").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.out.find("no constraints"), std::string::npos) << bad.out;
  const CliRun c = run("check " + file);
  ASSERT_EQ(c.exit_code, 0);
  EXPECT_NE(c.out.find("  z1 in [0, inf)"), std::string::npos) << c.out;
  std::filesystem::remove_all(dir);
}

// --start REPORT.json: the solutions of a previous report as warm starts. Each is a root
// already, so it solves in 0 iterations to the same point. A report of another horizon is
// resampled series by series (continuation in T): with the same total time, each solution of
// T = 20 leads to the solution of T = 10 and of T = 40 that passes on the same side.
TEST(CliSolve, WarmStartsFromAPreviousReport) {
  const std::string file = coordkit::test::data_path("robots/swap_2d.yaml");
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_warm";
  std::filesystem::remove_all(dir);
  ASSERT_EQ(run("analyze " + file + " --starts 10 --quiet --out " + (dir / "a").string()).exit_code,
            0);
  const auto first = nlohmann::json::parse(std::ifstream(dir / "a" / "report.json"));
  const CliRun warm = run("analyze " + file + " --starts 1 --quiet --start " +
                          (dir / "a" / "report.json").string() + " --out " + (dir / "b").string());
  ASSERT_EQ(warm.exit_code, 0) << warm.out;
  const auto again = nlohmann::json::parse(std::ifstream(dir / "b" / "report.json"));
  ASSERT_EQ(again["starts"]["given"].size(), first["solutions"].size());
  for (const auto& g : again["starts"]["given"]) {
    EXPECT_EQ(g["status"], "solved");
    EXPECT_EQ(g["iterations"], 0);
  }
  auto side = [](const nlohmann::json& solution) {  // of robot a at mid-horizon
    const auto& py = solution["states"]["a"]["py"];
    return py[py.size() / 2].get<double>() > 0;
  };
  for (const char* horizon : {"10 --param dt=0.5", "40 --param dt=0.125"}) {
    const CliRun other =
        run("analyze " + file + " --horizon " + horizon + " --starts 1 --quiet --start " +
            (dir / "a" / "report.json").string() + " --out " + (dir / "c").string());
    ASSERT_EQ(other.exit_code, 0) << other.out;
    const auto c = nlohmann::json::parse(std::ifstream(dir / "c" / "report.json"));
    ASSERT_EQ(c["starts"]["given"].size(), first["solutions"].size()) << horizon;
    for (size_t k = 0; k < first["solutions"].size(); ++k) {
      const auto& g = c["starts"]["given"][k];
      ASSERT_EQ(g["status"], "solved") << horizon << " start " << k;
      EXPECT_LE(g["iterations"].get<int>(), 40) << horizon << " start " << k;
      EXPECT_EQ(side(c["solutions"][g["solution"].get<size_t>()]), side(first["solutions"][k]))
          << horizon << " start " << k;
    }
  }
  // Random starts around a guess (start_centre: given): small perturbations of solution k all
  // return to it, and a centre is required.
  for (size_t k = 0; k < first["solutions"].size(); ++k) {
    const CliRun around =
        run("analyze " + file + " --starts 12 --scale 0.001 --start-centre given " +
            "--start-states random --quiet --start " + (dir / "a" / "report.json").string() + ":" +
            std::to_string(k) + " --out " + (dir / "d").string());
    ASSERT_EQ(around.exit_code, 0) << around.out;
    const auto d = nlohmann::json::parse(std::ifstream(dir / "d" / "report.json"));
    EXPECT_EQ(d["starts"]["converged"], 12);
    ASSERT_EQ(d["solutions"].size(), 1u) << "around solution " << k;
    EXPECT_NEAR(d["solutions"][0]["team_cost"].get<double>(),
                first["solutions"][k]["team_cost"].get<double>(), 1e-9);
  }
  const CliRun no_centre = run(
      "analyze " + file + " --starts 2 --start-centre given --quiet --out " + (dir / "e").string());
  EXPECT_EQ(no_centre.exit_code, 2);
  EXPECT_NE(no_centre.out.find("give them with --start"), std::string::npos) << no_centre.out;
  // A path guess on the command line: waypoints of series.
  const CliRun path = run("solve " + file + " --starts 0 --quiet --start a.px=-2:2,b.px=2:-2," +
                          "a.py=0.1:0.8:0,b.py=-0.1:-0.8:0 --out " + (dir / "p").string());
  ASSERT_EQ(path.exit_code, 0) << path.out;
  const auto p = nlohmann::json::parse(std::ifstream(dir / "p" / "report.json"));
  ASSERT_EQ(p["given_starts"].size(), 1u);
  EXPECT_EQ(p["given_starts"][0]["status"], "solved");
  EXPECT_EQ(
      run("solve " + file + " --starts 0 --quiet --start a.px=-2: --out " + (dir / "q").string())
          .exit_code,
      2);
  // A solve report's solution K by label.
  const std::string ks = coordkit::test::data_path("mcp/kojima_shindo_mcp.yaml");
  ASSERT_EQ(run("solve " + ks + " --quiet --out " + (dir / "s").string()).exit_code, 0);
  const CliRun one = run("solve " + ks + " --starts 0 --quiet --start " +
                         (dir / "s" / "report.json").string() + ":1 --out " + (dir / "t").string());
  ASSERT_EQ(one.exit_code, 0) << one.out;
  const auto s = nlohmann::json::parse(std::ifstream(dir / "s" / "report.json"));
  const auto t = nlohmann::json::parse(std::ifstream(dir / "t" / "report.json"));
  ASSERT_EQ(t["given_starts"].size(), 1u);
  EXPECT_EQ(t["given_starts"][0]["iterations"], 0);
  const int reached = t["given_starts"][0]["solution"].get<int>();
  for (const auto& [label, v] : s["solutions"][1]["values"].items())
    EXPECT_NEAR(t["solutions"][reached]["values"][label].get<double>(), v.get<double>(), 1e-12);
  std::filesystem::remove_all(dir);
}

// A path guess of a long horizon: the smoothing phase runs by default (the MCP has more than 200
// bounded components), --smoothing off is plain FB; both reach the same solution, reported with
// iterations over every attempt and the smoothing steps among them.
TEST(CliAnalyze, SmoothingPhaseForAGivenPathGuess) {
  const std::string file = coordkit::test::data_path("robots/swap_2d.yaml");
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_smoothing";
  std::filesystem::remove_all(dir);
  double cost[2] = {0, 0};
  for (int off = 0; off < 2; ++off) {
    const auto out = dir / std::to_string(off);
    const CliRun r =
        run("analyze " + file + " --horizon 300 --param dt=0.0166666666666667 --starts 1" +
            " --no-interior-point-rescue" + " --quiet --smoothing " + (off ? "off" : "auto") +
            " --start a.px=-2:2,a.py=0.1:0.9:0.1,b.px=2:-2,b.py=-0.1:-0.9:-0.1" + " --out " +
            out.string());
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const auto rep = nlohmann::json::parse(std::ifstream(out / "report.json"));
    EXPECT_EQ(rep["settings"]["newton"]["smoothing"], off ? "off" : "auto");
    const auto& g = rep["starts"]["given"][0];
    ASSERT_EQ(g["status"], "solved") << g.dump();
    EXPECT_GE(g["iterations"].get<int>(), g["final_attempt_iterations"].get<int>());
    if (off) {
      EXPECT_EQ(g["smoothing_steps"], 0);
    } else {
      EXPECT_EQ(g["attempts"], 1);
      EXPECT_GT(g["smoothing_steps"].get<int>(), 0);
      EXPECT_LE(g["iterations"].get<int>(), 50);
    }
    cost[off] = rep["solutions"][g["solution"].get<size_t>()]["team_cost"].get<double>();
  }
  EXPECT_NEAR(cost[0], cost[1], 1e-9 * cost[1]);
  std::filesystem::remove_all(dir);
}

// Non-isolated solutions: Mathiesen's roots form the segment (t, 0, 0, 0), 0 <= t <= 3; every
// distinct solution found is on one set of dimension 1. Kojima-Shindo's two roots are isolated,
// and so is DIS61's singular root (1, 0) of F1 = (z1 - 1)^2, where J is rank-deficient.
TEST(CliSolve, NonIsolatedSolutionsFormOneSet) {
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_sets";
  std::filesystem::remove_all(dir);
  auto report = [&](const std::string& file) {
    const CliRun r =
        run("solve " + coordkit::test::data_path(file) + " --quiet --out " + dir.string());
    EXPECT_EQ(r.exit_code, 0) << r.out;
    return nlohmann::json::parse(std::ifstream(dir / "report.json"));
  };
  const auto m = report("mcp/mathiesen.yaml");
  ASSERT_GE(m["solutions"].size(), 5u);
  ASSERT_EQ(m["non_isolated_sets"].size(), 1u);
  EXPECT_EQ(m["non_isolated_sets"][0]["dimension"], 1);
  EXPECT_EQ(m["non_isolated_sets"][0]["solutions"].size(), m["solutions"].size());
  for (const auto& s : m["solutions"]) EXPECT_LE(s["values"]["z1"].get<double>(), 3 + 1e-9);
  for (const char* isolated : {"mcp/kojima_shindo_mcp.yaml", "mcp/dis61.yaml"}) {
    const auto k = report(isolated);
    EXPECT_TRUE(k["non_isolated_sets"].empty()) << isolated;
    for (const auto& s : k["solutions"]) EXPECT_EQ(s["local_dimension"], 0) << isolated;
  }
  std::filesystem::remove_all(dir);
}

// analyze on a game with a continuum of equilibria: the team cost (a.u + b.u - 1)^2 is minimised
// on the whole line a.u + b.u = 1, so every start reaches another point of it; the report puts
// them on one set of dimension 1 (and says so in the summary). The swap's solutions are isolated.
TEST(CliAnalyze, AContinuumOfEquilibriaIsOneNonIsolatedSet) {
  const std::string file = temp_file("line.yaml", R"(name: a line of optima
horizon: 1
agents:
  - name: a
    controls: [u]
  - name: b
    controls: [u]
objective:
  - name: sum
    over: controls
    expr: "(a.u + b.u - 1)^2"
)");
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_line";
  std::filesystem::remove_all(dir);
  const CliRun r = run("analyze " + file + " --starts 12 --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("lie on one set of dimension 1"), std::string::npos) << r.out;
  const auto rep = nlohmann::json::parse(std::ifstream(dir / "report.json"));
  ASSERT_GE(rep["solutions"].size(), 5u);
  for (const auto& s : rep["solutions"]) {
    EXPECT_EQ(s["local_dimension"], 1);
    EXPECT_NEAR(
        s["variables"]["a"]["u"][0].get<double>() + s["variables"]["b"]["u"][0].get<double>(), 1.0,
        1e-9);
  }
  ASSERT_EQ(rep["non_isolated_sets"].size(), 1u);
  EXPECT_EQ(rep["non_isolated_sets"][0]["dimension"], 1);
  EXPECT_EQ(rep["non_isolated_sets"][0]["solutions"].size(), rep["solutions"].size());
  const CliRun swap = run("analyze " + coordkit::test::data_path("robots/swap_2d.yaml") +
                          " --starts 4 --quiet --out " + dir.string());
  ASSERT_EQ(swap.exit_code, 0) << swap.out;
  const auto sw = nlohmann::json::parse(std::ifstream(dir / "report.json"));
  EXPECT_TRUE(sw["non_isolated_sets"].empty());
  for (const auto& s : sw["solutions"]) EXPECT_EQ(s["local_dimension"], 0);
  std::filesystem::remove_all(dir);
}

// analyze --start: an initial guess solved after the random starts. From one random start the
// static game's uncoordinated saddle at the origin is not found; a guess near it adds it (origin
// "given start"), numbered after the random starts' solutions, and the report says what the
// guess reached.
TEST(CliAnalyze, AGivenStartAddsTheSolutionItReaches) {
  const std::string file = coordkit::test::data_path("paper/static.yaml");
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_given_start";
  std::filesystem::remove_all(dir);
  const CliRun r = run("analyze " + file +
                       " --starts 1 --no-symmetry --start a.x=0.05,b.y=-0.03 "
                       "--quiet --out " +
                       dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "report.json"));
  ASSERT_EQ(j["solutions"].size(), 2u);
  EXPECT_EQ(j["solutions"][0]["origin"], "multistart");
  const auto& given = j["solutions"][1];
  EXPECT_EQ(given["origin"], "given start");
  EXPECT_EQ(given["class"], "uncoordinated");
  EXPECT_NEAR(given["variables"]["a"]["x"][0].get<double>(), 0.0, 1e-9);
  EXPECT_EQ(j["starts"]["given"][0]["status"], "solved");
  EXPECT_EQ(j["starts"]["given"][0]["solution"], 1);
  const CliRun none = run("analyze " + coordkit::test::data_path("paper/dynamic_T6.yaml") +
                          " --start standard --quiet --out " + (dir / "none").string());
  EXPECT_EQ(none.exit_code, 2) << none.out;
  EXPECT_NE(none.out.find("has no start:"), std::string::npos) << none.out;
}

// More threads than the machine has are clamped to what it has, with a note; the report records
// the threads that ran.
TEST(CliAnalyze, MoreThreadsThanTheMachineHasAreClampedWithANote) {
  const auto dir = std::filesystem::temp_directory_path() / "coordkit_cli_threads_clamped";
  std::filesystem::remove_all(dir);
  const CliRun r = run("analyze " + coordkit::test::data_path("paper/dynamic_T6.yaml") +
                       " --starts 50 --threads 4096 --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  EXPECT_NE(r.out.find("note: 4096 threads asked for, " + std::to_string(hw) + " used"),
            std::string::npos)
      << r.out;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "report.json"));
  EXPECT_EQ(j["starts"]["threads"].get<int>(), std::min(hw, 50));
}
