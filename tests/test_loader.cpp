// The YAML loader: valid files load, and every error class names file, line, column and what was
// expected (checked against the position of the offending text in the file).
#include <gtest/gtest.h>

#include <limits>
#include <sstream>

#include "coordkit/interval/settings.hpp"
#include "coordkit/problems/compiled_game.hpp"
#include "coordkit/problems/loader.hpp"
#include "input_error_support.hpp"
#include "test_support.hpp"

namespace cp = coordkit::problems;
using coordkit::test::expect_error;
using coordkit::test::Failure;
using coordkit::test::load_and_compile;
using coordkit::test::position_of;

namespace {

const char* kValid = R"yaml(name: test game
horizon: 3
parameters: {tau: 0.5, rho: 1.5}
types:
  robot:
    controls:
      u: {lower: -1, upper: 1}
    states:
      z: {next: "z + u", initial: 0}
agents:
  - {name: a, type: robot}
  - {name: b, type: robot}
objective:
  - over: controls
    expr: "tau * (a.u^2 + b.u^2)"
  - over: states
    expr: "exp(-((a.z - b.z) / rho)^2)"
constraints:
  - name: gap
    over: [2, 3]
    expr: "a.z - b.z >= 0.1"
)yaml";

// Replaces the first occurrence of `from` in the valid file.
std::string with(const std::string& from, const std::string& to) {
  std::string s = kValid;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

}  // namespace

TEST(Loader, ValidFileLoadsAndCompiles) {
  const cp::Game g = cp::load_game_from_string(kValid, "game.yaml");
  EXPECT_EQ(g.horizon, 3);
  ASSERT_EQ(g.agents.size(), 2u);
  EXPECT_EQ(g.agents[1].type, "robot");
  const cp::CompiledGame c = cp::compile(g);
  EXPECT_EQ(c.num_variables(), 6u);
  ASSERT_EQ(c.num_constraints(), 2u);
  EXPECT_TRUE(c.constraints()[0].shared());  // involves both agents
  EXPECT_EQ(c.variables()[0].bounds.lower, -1.0);
}

TEST(Loader, EveryDataFileLoadsAndCompiles) {
  for (const char* f : {"paper/static.yaml", "paper/dynamic_T6.yaml", "paper/dynamic_T10.yaml",
                        "paper/remark_quadratic.yaml", "robots/swap_2d.yaml"}) {
    SCOPED_TRACE(f);
    EXPECT_NO_THROW(cp::compile(cp::load_game(coordkit::test::data_path(f))));
  }
}

TEST(LoaderErrors, ExpressionSyntax) {
  const std::string t = with("tau * (a.u^2 + b.u^2)", "tau * (a.u^2 + * b.u^2)");
  expect_error(t, "tau * (a.u^2 + *", 15, "expected a number, a name or '('");
}

TEST(LoaderErrors, UnknownAgent) {
  const std::string t = with("a.z - b.z >= 0.1", "a.z - c.z >= 0.1");
  expect_error(t, "a.z - c.z >=", 6, "unknown agent 'c'");
}

TEST(LoaderErrors, UnknownVariable) {
  const std::string t = with("tau * (a.u^2", "tau * (a.w^2");
  expect_error(t, "tau * (a.w^2", 7, "agent 'a' has no control or state named 'w'");
}

TEST(LoaderErrors, UnknownParameter) {
  const std::string t = with("/ rho)^2", "/ sigma)^2");
  expect_error(t, "exp(-((a.z - b.z) / sigma", 20, "unknown name 'sigma'");
}

TEST(LoaderErrors, UnknownFunction) {
  const std::string t = with("exp(-((a.z", "expo(-((a.z");
  expect_error(t, "expo(", 0, "unknown function 'expo'");
}

TEST(LoaderErrors, StageOutsideTheHorizon) {
  // u[t+1] at t = T: controls exist at 1..T only.
  const std::string t = with("tau * (a.u^2 + b.u^2)", "tau * (a.u[t+1]^2 + b.u^2)");
  expect_error(t, "tau * (a.u[t+1]", 7, "outside the horizon at t = 3");
}

TEST(LoaderErrors, MissingKey) {
  const std::string t = with("    expr: \"a.z - b.z >= 0.1\"\n", "");
  expect_error(t, "- name: gap", 2, "missing key 'expr'");
}

TEST(LoaderErrors, WrongType) {
  const std::string t = with("horizon: 3", "horizon: three");
  expect_error(t, "three", 0, "expected the horizon T (an integer >= 1)");
}

TEST(LoaderErrors, WrongTypeOfSection) {
  const std::string t =
      with("  - {name: a, type: robot}\n  - {name: b, type: robot}", "  a: robot");
  expect_error(t, "a: robot", 0, "expected a list of agents");
}

TEST(LoaderErrors, DuplicateNames) {
  const std::string t = with("{name: b, type: robot}", "{name: a, type: robot}");
  expect_error(t, "a, type: robot}\nobjective", 0, "duplicate agent name 'a'");
}

TEST(LoaderErrors, LowerBoundAboveUpperBound) {
  const std::string t = with("{lower: -1, upper: 1}", "{lower: 2, upper: 1}");
  expect_error(t, "2, upper", 0, "lower bound 2 exceeds upper bound 1");
}

TEST(LoaderErrors, UnknownKey) {
  const std::string t = with("horizon: 3", "horizon: 3\nhorizn: 4");
  expect_error(t, "horizn", 0, "unknown key 'horizn'");
}

TEST(LoaderErrors, YamlSyntax) {
  const std::string t = with("parameters: {tau: 0.5, rho: 1.5}", "parameters: {tau: 0.5, rho: 1.5");
  const Failure f = load_and_compile(t);
  EXPECT_NE(f.message.find("YAML syntax"), std::string::npos) << f.what;
  EXPECT_GT(f.line, 0);
}

TEST(LoaderErrors, DynamicsMayNotLookAhead) {
  const std::string t = with("\"z + u\"", "\"z[t+1] + u\"");
  expect_error(t, "z[t+1] + u", 0, "dynamics may use states up to stage t only");
}

TEST(LoaderErrors, MissingFileIsAClearError) {
  try {
    cp::load_game("/nonexistent/problem.yaml");
    FAIL() << "no error";
  } catch (const cp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/problem.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(LoaderErrors, AnMcpFileIsNotAGame) {
  try {
    cp::load_game_from_string("kind: mcp\nvariables:\n  x: {F: \"x\"}\n", "m.yaml");
    FAIL() << "no error";
  } catch (const cp::InputError& e) {
    EXPECT_EQ(e.line(), 1);
    EXPECT_NE(e.message().find("coordkit solve"), std::string::npos) << e.what();
  }
}

TEST(LoaderErrors, StartSolutionsAndConeSettings) {
  // The keys added for constrained games: each bad value names its line and column.
  std::string t = std::string(kValid) + "start: [1, 2]\n";
  expect_error(t, "[1, 2]", 0, "expected the start (a mapping of variable names to values)");
  // Labels with brackets are quoted in YAML flow mappings.
  t = std::string(kValid) + "solutions: {\"a.u[1]\": 1}\n";
  expect_error(t, "{\"a.u[1]\": 1}", 0, "expected a list of known solutions");
  t = std::string(kValid) + "start: {\"a.u[1]\": 1, \"a.u[1]\": 2}\n";
  expect_error(t, "\"a.u[1]\": 2", 0, "duplicate");
  t = std::string(kValid) + "start: {\"a.u[1]\": fast}\n";
  expect_error(t, "fast", 0, "unknown parameter 'fast'");
  t = std::string(kValid) + "analysis: {cone_route: diagonal}\n";
  expect_error(t, "diagonal", 0, "expected 'auto', 'dense', 'sparse', 'staged' for cone_route");
  t = std::string(kValid) + "analysis: {max_weak: 40}\n";
  expect_error(t, "40", 0, "expected an integer from 0 to 20");
  t = std::string(kValid) + "analysis: {start_states: simulated}\n";
  expect_error(t, "simulated", 0, "for start_states");
}

TEST(Loader, NamedStartsInFileOrder) {
  // `starts:` names several standard starts (kept in the file's order); `start:` is one named
  // "standard".
  const auto g = cp::load_game_from_string(
      std::string(kValid) + "starts:\n  zeta: {\"a.u[1]\": 0.5}\n  alpha: {\"b.u[2]\": -1}\n");
  ASSERT_EQ(g.starts.size(), 2u);
  EXPECT_EQ(g.starts[0].name, "zeta");
  EXPECT_EQ(g.starts[1].name, "alpha");
  EXPECT_EQ(g.starts[0].values[0], 0.5);
  EXPECT_EQ(g.starts[1].names[0], "b.u[2]");
  const auto one = cp::load_game_from_string(std::string(kValid) + "start: {\"a.u[1]\": 1}\n");
  ASSERT_EQ(one.starts.size(), 1u);
  EXPECT_EQ(one.starts[0].name, "standard");
}

TEST(Loader, StartsWithSeriesAndWaypoints) {
  // A list is the waypoints of a series (a label without its stage); a number for a series is
  // its value at every stage.
  const auto g = cp::load_game_from_string(std::string(kValid) +
                                           "start: {a.z: [0, \"2 * tau\"], b.u: 0.25}\n");
  ASSERT_EQ(g.starts.size(), 1u);
  ASSERT_EQ(g.starts[0].names.size(), 2u);
  EXPECT_EQ(g.starts[0].waypoints[0], (std::vector<double>{0, 1}));
  EXPECT_TRUE(g.starts[0].waypoints[1].empty());
  EXPECT_EQ(g.starts[0].values[1], 0.25);
  std::string t = std::string(kValid) + "start: {a.z: []}\n";
  expect_error(t, "[]", 0, "an empty list of values for a.z");
  t = std::string(kValid) + "start: {a.z: [0, nan]}\n";
  expect_error(t, "nan]", 0, "must be finite");
}

TEST(LoaderErrors, NamedStarts) {
  std::string t = std::string(kValid) + "start: {\"a.u[1]\": 1}\nstarts: {s: {\"a.u[1]\": 2}}\n";
  expect_error(t, "{s: {", 0, "both 'start' and 'starts'");
  t = std::string(kValid) + "starts: [{\"a.u[1]\": 1}]\n";
  expect_error(t, "[{", 0, "expected a mapping of start names to points");
  t = std::string(kValid) + "starts:\n  s: {\"a.u[1]\": 1}\n  s: {\"a.u[1]\": 2}\n";
  expect_error(t, "s: {\"a.u[1]\": 2}", 0, "duplicate start 's'");
  t = std::string(kValid) + "starts:\n  \"a=b\": {\"a.u[1]\": 1}\n";
  expect_error(t, "\"a=b\"", 0, "a start name must be non-empty");
}

TEST(Loader, InfiniteBoundsWrittenOut) {
  // null (~) and -inf / inf on their own side are infinite bounds; inf as a lower bound is not.
  const auto m = cp::load_mcp_from_string(
      "kind: mcp\nvariables:\n  x: {lower: ~, upper: 2, F: \"x\"}\n"
      "  y: {lower: -inf, upper: inf, F: \"y\"}\n  w: {lower: null, F: \"w\"}\n");
  ASSERT_EQ(m.variables.size(), 3u);
  EXPECT_EQ(m.variables[0].bounds.lower, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.variables[0].bounds.upper, 2.0);
  EXPECT_EQ(m.variables[1].bounds.lower, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.variables[1].bounds.upper, std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.variables[2].bounds.lower, -std::numeric_limits<double>::infinity());
  EXPECT_THROW(cp::load_mcp_from_string("kind: mcp\nvariables:\n  x: {lower: inf, F: \"x\"}\n"),
               cp::InputError);
}

// Integers that would wrap around an int are errors at their place, not T = 1 or a huge count.
// Hostile files: each is an error at its place (they used to be read silently as something else
// or to run until killed).
TEST(LoaderErrors, HostileStagesHorizonsDocumentsAndBytes) {
  // a.u[t+99999999999]: from_chars left the offset at 0, so it was a.u[t].
  expect_error(with("tau * (a.u^2", "tau * (a.u[t+99999999999]^2"), "99999999999", 0,
               "a stage offset of 99999999999");
  expect_error(with("horizon: 3", "horizon: 2000000000"), "2000000000", 0,
               "at most 1000000 are supported");
  // A second document was ignored.
  expect_error(std::string(kValid) + "---\nagents: []\n", "---", 0, "a second YAML document");
  // A NUL byte (here inside an expression): named where it is, and not printed raw (that cut
  // the message short).
  const std::string nul = with("a.z - b.z >= 0.1", std::string("a.z - b.z >= 0.1") + '\0');
  const Failure f = load_and_compile(nul);
  EXPECT_NE(f.message.find("a NUL byte: a problem file is text"), std::string::npos) << f.what;
  EXPECT_NE(f.what.find("game.yaml:21:28: error"), std::string::npos) << f.what;
  EXPECT_EQ(f.what.find('\0'), std::string::npos);
}

TEST(LoaderErrors, IntegersThatWouldWrap) {
  expect_error(with("horizon: 3", "horizon: 4294967297"), "4294967297", 0, "beyond 2147483647");
  expect_error(with("horizon: 3", "horizon: 99999999999999999999"), "99999999999999999999", 0,
               "beyond");
}

// An error in a very long line (a generated expression) shows a window of the line around the
// column, cut with "...", and the caret under the offending character; the whole line used to be
// printed (1.7 MB for a product of 10^5 factors).
TEST(Loader, ErrorsInLongLinesShowAWindowAroundTheColumn) {
  std::string expr = "a.x";
  for (int k = 0; k < 20000; ++k) expr += " + a.x";
  const size_t bad = expr.size() / 2;
  expr.insert(bad, " + foo(a.x)");
  const std::string text =
      "horizon: 1\nagents:\n  - name: a\n    controls: [x]\nobjective:\n"
      "  - name: c\n    over: controls\n    expr: \"" +
      expr + "\"\n";
  const Failure f = load_and_compile(text);
  EXPECT_NE(f.message.find("foo"), std::string::npos) << f.message;
  std::vector<std::string> lines;
  std::istringstream in(f.what);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 3u) << f.what.substr(0, 400);
  EXPECT_LE(lines[1].size(), 4u + 3u + 100u + 3u);
  EXPECT_EQ(lines[1].substr(0, 7), "    ...");
  EXPECT_EQ(lines[1].substr(lines[1].size() - 3), "...");
  const size_t caret = lines[2].find('^');
  ASSERT_NE(caret, std::string::npos);
  EXPECT_EQ(lines[1].substr(caret, 3), "foo") << lines[1] << "\n" << lines[2];
}
