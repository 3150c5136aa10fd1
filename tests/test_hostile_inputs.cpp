// The hostile-input corpus (tests/inputs/hostile/cases.tsv): every case gives its documented exit
// code and message, and none crashes, hangs (ctest's timeout) or exits 4.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace {

const std::string kDir = std::string(COORDKIT_TEST_INPUTS) + "/hostile";

struct Case {
  int line = 0;
  int exit_code = 0;
  std::string fragment, command;
};

std::vector<Case> load_cases() {
  std::vector<Case> cases;
  std::ifstream in(kDir + "/cases.tsv");
  std::string row;
  for (int line = 1; std::getline(in, row); ++line) {
    if (row.empty() || row[0] == '#') continue;
    const auto a = row.find('\t'), b = row.find('\t', a + 1);
    cases.push_back(
        {line, std::stoi(row.substr(0, a)), row.substr(a + 1, b - a - 1), row.substr(b + 1)});
  }
  return cases;
}

using coordkit::test::run_shell;
using coordkit::test::ShellRun;

void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
}

// A small T = 6 report, made once per test process.
const nlohmann::json& base_report(const std::filesystem::path& dir) {
  static const nlohmann::json report = [&] {
    const auto out = dir / "base";
    const ShellRun r = run_shell(std::string(COORDKIT_CLI) + " analyze " +
                                 coordkit::test::data_path("paper/dynamic_T6.yaml") +
                                 " --starts 60 --quiet --out " + out.string() + " 2>&1");
    EXPECT_EQ(r.exit_code, 0) << r.out;
    return nlohmann::json::parse(std::ifstream(out / "report.json"));
  }();
  return report;
}

// {report:POINTER=JSON}: a copy of the base report with that value replaced.
std::string expand_report(std::string command, const std::filesystem::path& dir) {
  for (size_t at; (at = command.find("{report:")) != std::string::npos;) {
    const size_t end = command.find('}', command.find('=', at));
    const std::string spec = command.substr(at + 8, end - at - 8);
    const auto eq = spec.find('=');
    nlohmann::json j = base_report(dir);
    j[nlohmann::json::json_pointer(spec.substr(0, eq))] =
        nlohmann::json::parse(spec.substr(eq + 1));
    const auto path = dir / "mutated.json";
    std::ofstream(path) << j.dump(1);
    command.replace(at, end - at + 1, path.string());
  }
  return command;
}

class HostileInput : public testing::TestWithParam<Case> {};

TEST_P(HostileInput, GivesItsDocumentedOutcome) {
  const Case& c = GetParam();
  const auto dir =
      std::filesystem::temp_directory_path() / ("coordkit_hostile_" + std::to_string(c.line));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "out");
  std::string command = c.command;
  replace_all(command, "{in}", kDir);
  replace_all(command, "{out}", (dir / "out").string());
  replace_all(command, "{data}", std::string(COORDKIT_DATA_DIR));
  command = expand_report(command, dir);
  const ShellRun r = run_shell(std::string(COORDKIT_CLI) + " " + command + " 2>&1");
  SCOPED_TRACE("cases.tsv line " + std::to_string(c.line) + ": coordkit " + command);
  ASSERT_TRUE(r.exited) << "killed by a signal: " << r.out;
  EXPECT_NE(r.exit_code, 4) << r.out;
  EXPECT_EQ(r.exit_code, c.exit_code) << r.out;
  EXPECT_NE(r.out.find(c.fragment), std::string::npos) << r.out;
}

INSTANTIATE_TEST_SUITE_P(Corpus, HostileInput, testing::ValuesIn(load_cases()),
                         [](const testing::TestParamInfo<Case>& info) {
                           return "line_" + std::to_string(info.param.line);
                         });

TEST(HostileInputCorpus, HasEnoughCases) { EXPECT_GE(load_cases().size(), 90u); }

}  // namespace
