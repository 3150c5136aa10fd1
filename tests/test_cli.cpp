// The coordkit command line, run as a user runs it: exit codes, messages, JSON numbers.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace {

struct CliRun {
  int exit_code = -1;
  std::string out;  // stdout and stderr
};

CliRun run(const std::string& args) {
  const std::string cmd = std::string(COORDKIT_CLI) + " " + args + " 2>&1";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t got;
  while ((got = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), got);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string temp_file(const std::string& name, const std::string& content) {
  const auto path = std::filesystem::temp_directory_path() / ("coordkit_cli_" + name);
  std::ofstream(path) << content;
  return path.string();
}

}  // namespace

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
                                  "  - expr: \"abs(a.u) + max(a.u, 0)\"\n");
  const CliRun r = run("check " + f);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("non-smooth functions: abs max"), std::string::npos) << r.out;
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
  for (const auto& s : a["solutions"])
    EXPECT_LE(s["solve"]["natural_residual"].get<double>(), 1e-10);
}

TEST(Cli, AnalyzeRejectsBadSettings) {
  const std::string file = coordkit::test::data_path("paper/dynamic_T10.yaml");
  const CliRun r =
      run("analyze " + file + " --family all-subsets --starts 0 --quiet --out /tmp/never");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("starts = 0"), std::string::npos) << r.out;
}
