// coordkit sweep (the grid, resuming a killed sweep, continuation, the figures) and resuming a
// killed analysis from its checkpoint, through the command line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "sweep.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
namespace ca = coordkit::app;
using coordkit::test::data_path;
using coordkit::test::run_shell;

namespace {

const std::string kCli = COORDKIT_CLI;

std::string sweep_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("coordkit_sweep_" + name);
  fs::remove_all(dir);
  return dir.string();
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// The paper's T = 6 game over tau, slow enough per point (3000 starts) to be killed midway.
const std::string kSweep =
    " sweep " + data_path("paper/dynamic_T6.yaml") + " --param tau=0.45:0.55:8 --starts 3000";

}  // namespace

TEST(Sweep, GridValuesAndNeighbours) {
  const ca::SweepGrid grid({*ca::parse_axis("a", "0:1:3"), *ca::parse_axis("b", "10:20:2")});
  ASSERT_EQ(grid.size(), 6);
  EXPECT_EQ(grid.values(0), (std::vector<double>{0.0, 10.0}));
  EXPECT_EQ(grid.values(3), (std::vector<double>{0.5, 20.0}));
  EXPECT_EQ(grid.values(5), (std::vector<double>{1.0, 20.0}));
  // Along the row, then the row's first point from the previous row's first.
  EXPECT_EQ(grid.neighbour(0), -1);
  EXPECT_EQ(grid.neighbour(1), 0);
  EXPECT_EQ(grid.neighbour(2), 0);
  EXPECT_EQ(grid.neighbour(3), 2);
  EXPECT_FALSE(ca::parse_axis("a", "0.5").has_value());  // a plain override
  EXPECT_THROW(ca::parse_axis("a", "0:1"), std::runtime_error);
  EXPECT_THROW(ca::parse_axis("a", "0:1:2.5"), std::runtime_error);
  EXPECT_THROW(ca::parse_axis("a", "x:1:2"), std::runtime_error);
  EXPECT_EQ(ca::interval_name({4, 5}), "4-5");
  EXPECT_EQ(ca::interval_name({1, 3}), "1,3");
}

// Killed (SIGKILL) after some points, then resumed: the same summary as a sweep run through, and
// only the missing points computed.
TEST(Sweep, AKilledSweepResumesToTheSameSummary) {
#ifdef COORDKIT_SANITIZED
  GTEST_SKIP() << "37 s under ASan; resuming's logic is a check of which reports exist";
#endif
  const std::string whole = sweep_dir("whole"), killed = sweep_dir("killed");
  auto r = run_shell(kCli + kSweep + " --no-plots -q --out " + whole + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = run_shell("(" + kCli + kSweep + " --no-plots -q --out " + killed + " & pid=$!; " +
                "while [ ! -f " + killed + "/points/0002/report.json ]; do sleep 0.01; done; " +
                "kill -KILL $pid; wait $pid) 2>&1");
  ASSERT_FALSE(fs::exists(fs::path(killed) / "summary.json")) << "it was not killed midway";
  int finished = 0;
  for (int i = 0; i < 8; ++i)
    if (fs::exists(fs::path(killed) / ca::point_report(i))) {
      ++finished;
      EXPECT_NO_THROW(read_json(fs::path(killed) / ca::point_report(i)));  // never half written
    }
  ASSERT_GE(finished, 3);
  ASSERT_LT(finished, 8);
  r = run_shell(kCli + kSweep + " --no-plots --resume " + killed + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("resuming: " + std::to_string(finished) + " of 8 points are done"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("(" + std::to_string(8 - finished) + " computed now)"), std::string::npos)
      << r.out;
  const auto a = read_json(fs::path(whole) / "summary.json");
  const auto b = read_json(fs::path(killed) / "summary.json");
  EXPECT_EQ(a, b);
  ASSERT_EQ(a["points"].size(), 8u);
  // The summary against the point reports: the paper's tau = 0.5 is inside; its p* on [4, 5].
  for (const auto& p : a["points"]) {
    const auto report = read_json(fs::path(whole) / p["report"].get<std::string>());
    EXPECT_EQ(p["solutions"].get<size_t>(), report["solutions"].size());
    EXPECT_DOUBLE_EQ(p["parameters"]["tau"].get<double>(),
                     report["problem"]["parameters"]["tau"].get<double>());
  }
}

TEST(Sweep, ResumeRefusesAnotherSweepAndANewSweepRefusesAFullDirectory) {
  const std::string dir = sweep_dir("refuse");
  const std::string small =
      " sweep " + data_path("paper/dynamic_T6.yaml") + " --starts 50 --no-plots -q";
  auto r = run_shell(kCli + small + " --param tau=0.45:0.55:2 --out " + dir + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = run_shell(kCli + small + " --param tau=0.45:0.55:3 --resume " + dir + " 2>&1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("differs in its 'axes'"), std::string::npos) << r.out;
  r = run_shell(kCli + small + " --param tau=0.45:0.55:2 --out " + dir + " 2>&1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("holds a sweep"), std::string::npos) << r.out;
  r = run_shell(kCli + small + " --param tau=0.45:0.55 --out " + dir + "x 2>&1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("FROM:TO:POINTS"), std::string::npos) << r.out;
  r = run_shell(kCli + small + " --param nosuch=0:1:2 --out " + dir + "y 2>&1");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("nosuch"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir + "y"));  // nothing written for a bad parameter
}

// --continuation: each point also starts from its neighbour's solutions, which are close to
// solutions of its own (tau moves by 0.002): every warm start converges.
TEST(Sweep, ContinuationWarmStartsFromTheNeighbour) {
  const std::string dir = sweep_dir("continuation");
  const auto r =
      run_shell(kCli + " sweep " + data_path("paper/dynamic_T6.yaml") +
                " --param tau=0.50:0.504:3 --starts 200 --continuation --out " + dir + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (int i = 1; i < 3; ++i) {
    const auto before = read_json(fs::path(dir) / ca::point_report(i - 1));
    const auto report = read_json(fs::path(dir) / ca::point_report(i));
    ASSERT_TRUE(report["starts"].contains("given"));
    const auto& given = report["starts"]["given"];
    EXPECT_EQ(given.size(), before["solutions"].size());
    for (const auto& g : given) EXPECT_EQ(g["status"], "solved") << g.dump();
  }
  for (const char* figure : {"sweep_p.png", "sweep_solutions.png"})
    EXPECT_GT(fs::file_size(fs::path(dir) / figure), 5000u) << figure;
}

TEST(Sweep, TwoParametersGiveHeatmaps) {
  const std::string dir = sweep_dir("two");
  const auto r = run_shell(kCli + " sweep " + data_path("paper/dynamic_T6.yaml") +
                           " --param tau=0.45:0.55:3 --param rho=1.4:1.6:2 --starts 100 -q --out " +
                           dir + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto s = read_json(fs::path(dir) / "summary.json");
  ASSERT_EQ(s["points"].size(), 6u);
  EXPECT_DOUBLE_EQ(s["points"][3]["parameters"]["tau"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(s["points"][3]["parameters"]["rho"].get<double>(), 1.6);
  EXPECT_GT(fs::file_size(fs::path(dir) / "sweep_solutions.png"), 5000u);
}

// analyze --checkpoint, killed (SIGKILL) after a checkpoint, then --resume with another thread
// count: the report of an analysis run through (but for timing and threads), and the
// checkpoint removed once the report is written. Resuming with another seed is refused.
TEST(Checkpoint, AKilledAnalysisResumesToTheSameReport) {
#ifdef COORDKIT_SANITIZED
  GTEST_SKIP() << "136 s under ASan; Completeness.ResumedFromAnyCheckpointTheSearchEndsTheSame "
                  "covers the resumed search there";
#endif
  const std::string whole = sweep_dir("analysis_whole"), killed = sweep_dir("analysis_killed");
  const std::string analyze =
      kCli + " analyze " + data_path("paper/dynamic_T10.yaml") + " --starts 30000 -q";
  auto r = run_shell(analyze + " --threads 2 --out " + whole + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = run_shell("(" + analyze + " --threads 2 --checkpoint --out " + killed + " & pid=$!; " +
                "while [ ! -f " + killed + "/checkpoint.bin ]; do sleep 0.01; done; " +
                "kill -KILL $pid; wait $pid) 2>&1");
  ASSERT_FALSE(fs::exists(fs::path(killed) / "report.json")) << "it was not killed midway";
  ASSERT_TRUE(fs::exists(fs::path(killed) / "checkpoint.bin"));
  r = run_shell(analyze + " --seed 5 --resume --out " + killed + " 2>&1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("is from another analysis"), std::string::npos) << r.out;
  r = run_shell(kCli + " analyze " + data_path("paper/dynamic_T10.yaml") +
                " --starts 30000 --threads 1 --checkpoint --resume --out " + killed + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("resuming after "), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(fs::path(killed) / "checkpoint.bin"));
  // Without what depends on the clock and the thread count.
  std::function<nlohmann::json(const nlohmann::json&)> strip = [&](const nlohmann::json& j) {
    if (j.is_array()) {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& v : j) out.push_back(strip(v));
      return out;
    }
    if (!j.is_object()) return j;
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [k, v] : j.items())
      if (k.find("second") == std::string::npos && k != "threads") out[k] = strip(v);
    return out;
  };
  const auto a = read_json(fs::path(whole) / "report.json");
  const auto b = read_json(fs::path(killed) / "report.json");
  EXPECT_EQ(strip(a), strip(b));
  EXPECT_EQ(a["solutions"].size(), 43u);
}
