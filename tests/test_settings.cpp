// The settings table (interval/settings.hpp): every entry's default is a value the table accepts
// (so every report's echo reads back), values outside an entry's range are refused with its key,
// the file's values reach the analysis, and the docs name every key.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include "coordkit/interval/settings.hpp"
#include "coordkit/problems/loader.hpp"
#include "test_support.hpp"

namespace ci = coordkit::interval;
namespace cp = coordkit::problems;

TEST(Settings, EveryDefaultIsAValueOfItsEntryAndRoundTrips) {
  const ci::RunSettings defaults;
  std::set<std::string> keys, options;
  for (const auto& spec : ci::setting_specs()) {
    SCOPED_TRACE(spec.key);
    EXPECT_TRUE(keys.insert(spec.key).second) << "duplicate key";
    if (!spec.option.empty()) {
      EXPECT_TRUE(options.insert(spec.option).second) << "duplicate option";
    }
    const ci::SettingValue v = spec.get(defaults);
    std::string error;
    const auto parsed = ci::parse_setting(spec, ci::format_setting(v), std::nullopt, error);
    ASSERT_TRUE(parsed) << error;
    EXPECT_EQ(*parsed, v);
    ci::RunSettings s;
    spec.set(s, *parsed);
    EXPECT_EQ(spec.get(s), v);
  }
  EXPECT_GT(keys.size(), 40u);
}

TEST(Settings, OutOfRangeValuesNameTheirKey) {
  struct Case {
    const char* key;
    const char* text;
  };
  for (const Case c :
       {Case{"starts", "-1"}, Case{"starts", "2.5"}, Case{"seed", "-1"},
        Case{"seed", "18446744073709551616"}, Case{"tolerance", "0"}, Case{"tolerance", "inf"},
        Case{"tolerance", "nan"}, Case{"max_weak", "21"}, Case{"activity_tolerance", "1"},
        Case{"cone_route", "diagonal"}, Case{"until_stable", "yes"}, Case{"stagnation_step", "0"},
        Case{"threads", "100000"}}) {
    SCOPED_TRACE(std::string(c.key) + " = " + c.text);
    const ci::SettingSpec* spec = ci::find_setting(c.key);
    ASSERT_NE(spec, nullptr);
    std::string error;
    EXPECT_FALSE(ci::parse_setting(*spec, c.text, std::nullopt, error));
    EXPECT_NE(error.find(std::string("for ") + c.key + ", got '" + c.text + "'"), std::string::npos)
        << error;
  }
  EXPECT_EQ(ci::find_setting("no_such_setting"), nullptr);
}

TEST(Settings, FileValuesReachTheAnalysisAndErrorsPointAtThem) {
  const std::string base =
      "agents:\n  - {name: a, controls: [u]}\nobjective: [{expr: \"a.u^2\"}]\nparameters: {k: 4}\n";
  const cp::Game g = cp::load_game_from_string(
      base +
          "analysis: {starts: 7, seed: 18446744073709551615, scale: k/2, max_weak: 3, "
          "cone_route: sparse, until_stable: true, deflation_norm: all, linear_solver: klu, "
          "stagnation_iterations: 0, relative_tolerance: 1e-6}\n",
      "s.yaml");
  const ci::RunSettings s = ci::file_settings(g);
  const auto& m = s.analysis.multistart;
  EXPECT_EQ(m.starts, 7);
  EXPECT_EQ(m.seed, 18446744073709551615ull);
  EXPECT_EQ(m.distribution.scale, 2.0);  // a constant expression of the parameters
  EXPECT_EQ(s.analysis.cone.max_weak, 3);
  EXPECT_EQ(s.analysis.cone.route, coordkit::classify::ConeRoute::Sparse);
  EXPECT_TRUE(m.until_stable);
  EXPECT_TRUE(s.analysis.deflation.all_variables);
  EXPECT_EQ(m.newton.linear_solver, coordkit::solvers::LinearSolverChoice::Klu);
  EXPECT_EQ(m.newton.stagnation_iterations, 0);
  EXPECT_EQ(m.newton.stagnation_gradient, 0.0);  // fail fast off turns off both tests
  EXPECT_EQ(s.analysis.second_order.relative_tolerance, 1e-6);
  // An unknown key at the key, a bad value at the value.
  for (const auto& [extra, line, column, message] :
       {std::tuple{"analysis: {starts: 3, sedd: 2}\n", 5, 23, "unknown analysis setting 'sedd'"},
        std::tuple{"analysis: {max_iterations: 0}\n", 5, 28, "for max_iterations, got '0'"},
        std::tuple{"analysis: {scale: kk}\n", 5, 19, "unknown parameter 'kk'"}}) {
    SCOPED_TRACE(extra);
    try {
      ci::file_settings(cp::load_game_from_string(base + extra, "s.yaml"));
      ADD_FAILURE() << "no error";
    } catch (const cp::InputError& e) {
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_EQ(e.column(), column) << e.what();
      EXPECT_NE(e.message().find(message), std::string::npos) << e.what();
    }
  }
}

TEST(Settings, TheProblemFormatDocumentsEveryKey) {
  std::ifstream in(std::string(COORDKIT_DATA_DIR) + "/../docs/problem-format.md");
  ASSERT_TRUE(in);
  std::stringstream doc;
  doc << in.rdbuf();
  for (const auto& spec : ci::setting_specs())
    EXPECT_NE(doc.str().find("`" + spec.key + "`"), std::string::npos) << spec.key;
}
