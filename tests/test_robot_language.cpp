// The problem-file language for robot teams (docs/problem-format.md): models and their
// discretisation, vectors, agent parameters, loops, stage ranges, data, parameters as
// expressions, collisions and obstacles, and the continuous collision check. Compared against
// the verbose hand-written files they replace, hand-coded integrators and closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <regex>
#include <sstream>

#include "coordkit/problems/compiled_game.hpp"
#include "coordkit/problems/geometry.hpp"
#include "coordkit/problems/loader.hpp"
#include "input_error_support.hpp"
#include "robot_report.hpp"
#include "test_support.hpp"

namespace cp = coordkit::problems;
using coordkit::test::expect_error;

namespace {

cp::CompiledGame compile_text(const std::string& text, const cp::LoadOptions& o = {}) {
  return cp::compile(cp::load_game_from_string(text, "game.yaml", o));
}

int lines_of(const std::string& path) {
  std::ifstream in(path);
  int n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

// F of the MCP and its Jacobian (dense) at z.
struct McpAt {
  std::vector<double> F;
  Eigen::MatrixXd J;
};
McpAt mcp_at(const cp::CompiledGame& g, const std::vector<double>& z) {
  auto ws = g.make_workspace();
  McpAt out{std::vector<double>(g.mcp_dimension()), {}};
  g.mcp_function(z, out.F, ws);
  std::vector<double> values(g.mcp_jacobian_pattern().nnz());
  g.mcp_jacobian(z, values, ws);
  const auto& p = g.mcp_jacobian_pattern();
  out.J = Eigen::MatrixXd::Zero(static_cast<long>(g.mcp_dimension()),
                                static_cast<long>(g.mcp_dimension()));
  for (size_t col = 0; col + 1 < p.col_start.size(); ++col)
    for (int k = p.col_start[col]; k < p.col_start[col + 1]; ++k)
      out.J(p.row[static_cast<size_t>(k)], static_cast<long>(col)) = values[static_cast<size_t>(k)];
  return out;
}

// The states at stage 2 of a one-stage game of one agent from its controls.
std::vector<double> one_step(const std::string& text, const std::vector<double>& controls) {
  const cp::CompiledGame g = compile_text(text);
  auto ws = g.make_workspace();
  std::vector<double> z(g.states().size());
  g.state_trajectory(controls, z, ws);
  std::vector<double> out;
  for (size_t k = 0; k < z.size(); ++k)
    if (g.states()[k].stage == 2) out.push_back(z[k]);
  return out;
}

}  // namespace

TEST(RobotLanguage, FourDronesFileIsTheVerboseFileInAThirdOfTheLines) {
  // The same game: the same variables and constraints in the same order, and the same F and
  // Jacobian at random points (RK4 on a double integrator is its exact discretisation).
  const auto verbose = cp::compile(
      cp::load_game(std::string(COORDKIT_TEST_INPUTS) + "/robots/four_drones_verbose.yaml"));
  const auto compact = coordkit::test::compile_data("robots/four_drones_swap.yaml");
  ASSERT_EQ(compact.num_variables(), verbose.num_variables());
  ASSERT_EQ(compact.num_constraints(), verbose.num_constraints());
  for (size_t v = 0; v < compact.num_variables(); ++v)
    EXPECT_EQ(compact.variables()[v].label, verbose.variables()[v].label);
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto z = coordkit::test::random_point(compact.mcp_dimension(), seed, 1.5);
    const McpAt a = mcp_at(compact, z), b = mcp_at(verbose, z);
    for (size_t k = 0; k < a.F.size(); ++k)
      EXPECT_NEAR(a.F[k], b.F[k], 1e-12 * (1 + std::abs(b.F[k]))) << k;
    EXPECT_LE((a.J - b.J).lpNorm<Eigen::Infinity>(), 1e-12 * (1 + b.J.lpNorm<Eigen::Infinity>()));
  }
  const int compact_lines = lines_of(coordkit::test::data_path("robots/four_drones_swap.yaml"));
  EXPECT_LE(3 * compact_lines,
            lines_of(std::string(COORDKIT_TEST_INPUTS) + "/robots/four_drones_verbose.yaml"));
  // Ten drones: agents by count, pairs by loop, no more lines than four.
  EXPECT_LE(lines_of(coordkit::test::data_path("robots/ten_drones_swap.yaml")), compact_lines);
  const auto ten = coordkit::test::compile_data("robots/ten_drones_swap.yaml");
  EXPECT_EQ(ten.num_agents(), 10u);
  EXPECT_EQ(ten.geometry().pairs.size(), 45u);
}

TEST(RobotLanguage, DoorwayFileIsTheVerboseFile) {
  // Same variables in the same order (the model's names: theta, accel, omega for th, acc, w);
  // constraints matched by name: the file's pieces become collision/a/b and WALL/AGENT.
  const auto verbose = cp::compile(
      cp::load_game(std::string(COORDKIT_TEST_INPUTS) + "/robots/doorway_verbose.yaml"));
  const auto compact = coordkit::test::compile_data("robots/doorway_unicycles.yaml");
  ASSERT_EQ(compact.num_variables(), verbose.num_variables());
  ASSERT_EQ(compact.num_constraints(), verbose.num_constraints());
  const std::map<std::string, std::string> renamed = {{"collision", "collision/a/b"},
                                                      {"a upper wall", "upper wall/a"},
                                                      {"a lower wall", "lower wall/a"},
                                                      {"b upper wall", "upper wall/b"},
                                                      {"b lower wall", "lower wall/b"}};
  std::map<std::string, size_t> row_of;  // compact's constraint rows by (name, stage) label
  for (size_t j = 0; j < compact.num_constraints(); ++j) row_of[compact.constraints()[j].label] = j;
  const size_t n = compact.num_variables();
  for (unsigned seed : {4u, 5u}) {
    auto x = coordkit::test::random_point(n, seed, 1.0);
    auto ws = compact.make_workspace();
    std::vector<double> fa(1), fb(1), ca(compact.num_constraints()), cb(verbose.num_constraints());
    compact.evaluate(x, fa, ca, ws);
    auto wv = verbose.make_workspace();
    verbose.evaluate(x, fb, cb, wv);
    EXPECT_NEAR(fa[0], fb[0], 1e-12 * (1 + std::abs(fb[0])));
    for (size_t j = 0; j < cb.size(); ++j) {
      const auto& info = verbose.constraints()[j];
      std::string label = info.label;
      if (info.origin == cp::ConstraintOrigin::User)
        label = renamed.at(info.name) + label.substr(label.find('['));
      else
        for (const auto& [from, to] : std::map<std::string, std::string>{
                 {".th[", ".theta["}, {".acc[", ".accel["}, {".w[", ".omega["}})
          for (auto at = label.find(from); at != std::string::npos; at = label.find(from))
            label.replace(at, from.size(), to);
      ASSERT_TRUE(row_of.count(label)) << label;
      EXPECT_NEAR(ca[row_of[label]], cb[j], 1e-12 * (1 + std::abs(cb[j]))) << label;
    }
  }
}

TEST(RobotLanguage, RungeKuttaAndEulerStepsOfTheUnicycle) {
  // One stage of the unicycle model against an independent RK4 and Euler step.
  const double dt = 0.3, v0 = 0.8, th0 = 0.4, accel = 0.5, omega = -1.2;
  auto f = [&](const std::array<double, 4>& s) {
    return std::array<double, 4>{s[3] * std::cos(s[2]), s[3] * std::sin(s[2]), omega, accel};
  };
  auto plus = [](std::array<double, 4> a, double h, const std::array<double, 4>& b) {
    for (int k = 0; k < 4; ++k) a[static_cast<size_t>(k)] += h * b[static_cast<size_t>(k)];
    return a;
  };
  const std::array<double, 4> s0{1.0, -0.5, th0, v0};
  const auto k1 = f(s0), k2 = f(plus(s0, dt / 2, k1)), k3 = f(plus(s0, dt / 2, k2)),
             k4 = f(plus(s0, dt, k3));
  std::array<double, 4> rk4 = s0;
  for (size_t k = 0; k < 4; ++k) rk4[k] += dt / 6 * (k1[k] + 2 * k2[k] + 2 * k3[k] + k4[k]);
  const std::array<double, 4> euler = plus(s0, dt, k1);
  for (const char* method : {"rk4", "euler"}) {
    const std::string text = std::string("horizon: 1\nparameters: {dt: 0.3}\nagents:\n") +
                             "  - {name: r, model: unicycle, method: " + method +
                             ", initial: {px: 1, py: -0.5, theta: 0.4, v: 0.8}}\n"
                             "objective: [{expr: \"r.accel^2 + r.omega^2\"}]\n";
    const auto next = one_step(text, {accel, omega});
    const auto& want = std::string(method) == "rk4" ? rk4 : euler;
    ASSERT_EQ(next.size(), 4u);
    for (size_t k = 0; k < 4; ++k) EXPECT_NEAR(next[k], want[k], 1e-14) << method << ' ' << k;
  }
}

TEST(RobotLanguage, KinematicBicycleAndPointMassUseTheirParameters) {
  // Euler steps in closed form: theta' = v tan(steer) / wheelbase; v' = f / mass - drag v.
  const auto bike = one_step(
      "horizon: 1\nagents:\n  - {name: c, model: kinematic_bicycle, method: euler, dt: 0.5, "
      "parameters: {wheelbase: 2.5}, initial: {px: 0, py: 0, theta: 0, v: 2}}\n"
      "objective: [{expr: \"c.accel^2\"}]\n",
      {0.4, 0.3});
  EXPECT_NEAR(bike[0], 1.0, 1e-15);                            // px + dt v cos 0
  EXPECT_NEAR(bike[2], 0.5 * 2 * std::tan(0.3) / 2.5, 1e-15);  // theta
  EXPECT_NEAR(bike[3], 2 + 0.5 * 0.4, 1e-15);
  const auto mass = one_step(
      "horizon: 1\nagents:\n  - {name: m, model: point_mass_2d, method: euler, dt: 0.1, "
      "parameters: {mass: 2, drag: 0.5}, initial: {px: 0, py: 0, vx: 1, vy: 0}}\n"
      "objective: [{expr: \"sq_norm(m.u)\"}]\n",
      {4.0, 0.0});
  EXPECT_NEAR(mass[2], 1 + 0.1 * (4.0 / 2 - 0.5 * 1), 1e-15);
  expect_error(
      "horizon: 1\nagents:\n  - {name: c, model: kinematic_bicycle, dt: 0.5, "
      "initial: {px: 0, py: 0, theta: 0, v: 2}}\nobjective: [{expr: \"c.accel^2\"}]\n",
      "c, model", 0, "agent c needs the parameter 'wheelbase' of its model");
  expect_error("agents:\n  - {name: c, model: hovercraft}\nobjective: [{expr: \"c.u^2\"}]\n",
               "hovercraft", 0, "unknown model 'hovercraft': expected one of");
}

TEST(RobotLanguage, ParametersFollowTheHorizonAndTheCommandLine) {
  const std::string text =
      "horizon: 12\nparameters: {dt: 6 / T, umax: 2, vmax: umax * dt}\n"
      "agents:\n  - {name: a, controls: {u: {lower: -umax, upper: vmax}}}\n"
      "objective: [{expr: \"a.u^2\"}]\n";
  const auto plain = cp::load_game_from_string(text);
  EXPECT_DOUBLE_EQ(*plain.parameter("dt"), 0.5);
  EXPECT_DOUBLE_EQ(*plain.parameter("vmax"), 1.0);
  cp::LoadOptions o;
  o.horizon = 24;
  o.parameters = {{"umax", "3 * dt"}};
  const auto changed = cp::load_game_from_string(text, "game.yaml", o);
  EXPECT_EQ(changed.horizon, 24);
  EXPECT_TRUE(changed.horizon_overridden);
  EXPECT_DOUBLE_EQ(*changed.parameter("dt"), 0.25);
  EXPECT_DOUBLE_EQ(*changed.parameter("umax"), 0.75);
  EXPECT_DOUBLE_EQ(*changed.parameter("vmax"), 0.75 * 0.25);            // derived from the override
  EXPECT_DOUBLE_EQ(changed.agents[0].controls[0].bounds.lower, -0.75);  // bounds follow too
  o.parameters = {{"umax", "2 * nosuch"}};
  try {
    cp::load_game_from_string(text, "game.yaml", o);
    ADD_FAILURE() << "no error";
  } catch (const cp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--param umax"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("unknown parameter 'nosuch'"), std::string::npos) << e.what();
  }
}

TEST(RobotLanguage, ConstantsRangesAndData) {
  const std::string text =
      "horizon: 4\nparameters: {k0: 2}\ndata: {w: [1, 2, 3, 4, 5]}\n"
      "agents:\n  - {name: a, controls: [u], states: {z: {next: \"z + u\", initial: pi}}}\n"
      "objective:\n  - {over: k0..T+1, expr: \"w[t] * a.z^2\"}\n  - {expr: \"e * a.u^2\"}\n";
  const auto g = compile_text(text);
  auto ws = g.make_workspace();
  const std::vector<double> u{0.1, -0.2, 0.3, 0.5};
  std::vector<double> f(1), c(0);
  g.evaluate(u, f, c, ws);
  double z = std::numbers::pi, want = 0;
  for (int t = 1; t <= 5; ++t) {
    if (t >= 2) want += t * z * z;  // w[t] = t over stages 2..5
    if (t <= 4) {
      want += std::numbers::e * u[static_cast<size_t>(t - 1)] * u[static_cast<size_t>(t - 1)];
      z += u[static_cast<size_t>(t - 1)];
    }
  }
  EXPECT_NEAR(f[0], want, 1e-12);
  // The range follows a horizon override; data too short for it is an error at the term.
  cp::LoadOptions longer;
  longer.horizon = 5;
  try {
    compile_text(text, longer);
    ADD_FAILURE() << "no error";
  } catch (const cp::InputError& e) {
    EXPECT_NE(e.message().find("stage 6 of data 'w'"), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), 7) << e.what();
  }
  std::string bad = text;
  bad.replace(bad.find("k0..T+1"), 7, "2..T+2");
  expect_error(bad, "2..T+2", 0, "reaches stage 6 at T = 4");
}

TEST(RobotLanguage, VectorsLoopsAndAgentParameters) {
  const std::string text =
      "agents:\n"
      "  - {name: a, controls: [x, y], vectors: {p: [x, y]}, parameters: {goal: [1, 2], w: 3}}\n"
      "  - {name: b, controls: [x, y], vectors: {p: [x, y]}, parameters: {goal: [-1, 0], w: 1}}\n"
      "  - {name: c, controls: [x, y], vectors: {p: [x, y]}, parameters: {goal: [0, 0], w: 2}}\n"
      "objective:\n"
      "  - {name: goal, agents: all, expr: \"i.w * sq_norm(i.p - i.goal)\"}\n"
      "  - {name: spread, pairs: all, expr: \"0.1 * dot(i.p, j.p) + norm(2 * i.p - j.p / 2)\"}\n"
      "constraints:\n  - {name: box, agents: [a, c], owner: i, expr: \"i.x + i.y <= 4\"}\n";
  const auto g = compile_text(text);
  EXPECT_EQ(g.num_constraints(), 2u);
  EXPECT_EQ(g.constraints()[0].label, "box/a[1]");
  EXPECT_EQ(g.constraints()[1].owner, 2);
  const std::vector<double> x{0.3, -0.7, 1.1, 0.4, -0.9, 0.2};  // a.x a.y b.x b.y c.x c.y
  auto ws = g.make_workspace();
  std::vector<double> f(1), c(2);
  g.evaluate(x, f, c, ws);
  const double goal[3][2] = {{1, 2}, {-1, 0}, {0, 0}}, w[3] = {3, 1, 2};
  double want = 0;
  for (int i = 0; i < 3; ++i)
    want += w[i] * (std::pow(x[2 * i] - goal[i][0], 2) + std::pow(x[2 * i + 1] - goal[i][1], 2));
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j)
      want += 0.1 * (x[2 * i] * x[2 * j] + x[2 * i + 1] * x[2 * j + 1]) +
              std::hypot(2 * x[2 * i] - x[2 * j] / 2, 2 * x[2 * i + 1] - x[2 * j + 1] / 2);
  EXPECT_NEAR(f[0], want, 1e-13);
  EXPECT_NEAR(c[1], 4 - (x[4] + x[5]), 1e-15);
  auto broken = [&](const std::string& from, const std::string& to) {
    std::string s = text;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  expect_error(broken("sq_norm(i.p - i.goal)", "sq_norm(i.p - [1, 2, 3])"), "sq_norm(i.p - [", 12,
               "'-' of vectors of sizes 2 and 3");
  expect_error(broken("i.w * sq_norm(i.p - i.goal)", "i.w * i.p"), "i.w * i.p", 4,
               "this is a vector of size 2");
  expect_error(broken("0.1 * dot(i.p, j.p)", "0.1 * i.p * j.p"), "0.1 * i.p * j.p", 10,
               "'*' of two vectors: use dot(u, v)");
  expect_error(broken("agents: [a, c]", "agents: [a, q]"), "q]", 0, "unknown agent 'q'");
  expect_error(broken("norm(2 * i.p - j.p / 2)", "exp(i.p)"), "exp(i.p)", 0, "exp() of a vector");
}

TEST(RobotLanguage, AgentsByCountAreNumberedWithTheirIndex) {
  const auto g = cp::load_game_from_string(
      "parameters: {n: 3}\nagents:\n  - {name: r, count: n, controls: [u], states: {z: {next: "
      "\"z + u\", initial: \"10 * k\"}}, parameters: {g: \"k^2\"}}\n"
      "objective:\n  - {agents: all, expr: \"(i.z - i.g)^2\", over: states}\n");
  ASSERT_EQ(g.agents.size(), 3u);
  EXPECT_EQ(g.agents[2].name, "r3");
  const auto c = cp::compile(g);
  auto ws = c.make_workspace();
  std::vector<double> f(1), none;
  c.evaluate(std::vector<double>{0, 0, 0}, f, none, ws);
  // (10k - k^2)^2 at stages 1 and 2 (no control moves z): k = 1, 2, 3
  EXPECT_DOUBLE_EQ(f[0], 2 * (81 + 256 + 441));
}

TEST(RobotLanguage, ObstacleConstraintsAgreeWithTheirClearance) {
  // At random positions, every lowered obstacle constraint has the sign of the clearance of
  // obstacle_clearance(); a circle's is (c + R + r)^2 - (R + r)^2 exactly.
  const auto g = compile_text(
      "agents:\n  - {name: a, model: single_integrator_2d, dt: 1, radius: 0.2, "
      "initial: {px: 0, py: 0}}\n"
      "objective: [{expr: \"sq_norm(a.u)\"}]\n"
      "obstacles:\n"
      "  - {name: disc, shape: circle, centre: [0.5, 0], radius: 0.4, over: [2]}\n"
      "  - {name: crate, shape: box, centre: [-1, 1], size: [1, 0.5], over: [2]}\n"
      "  - {name: rock, shape: polygon, vertices: [[1, 1], [2, 1.5], [1.2, 2]], over: [2]}\n"
      "  - {name: pond, shape: superellipse, centre: [0, -1], semi_axes: [0.8, 0.3], over: [2]}\n"
      "  - {name: wall, shape: half_plane, normal: [1, 1], upper: 2, over: [2]}\n"
      "  - {name: road, shape: lane, normal: [0, 1], lower: -2, upper: 2.5, over: [2]}\n");
  const auto& obstacles = g.geometry().obstacles;
  ASSERT_EQ(obstacles.size(), 6u);
  auto ws = g.make_workspace();
  std::vector<double> f(1), c(g.num_constraints());
  int checked = 0, inside = 0;
  for (unsigned seed = 1; seed <= 200; ++seed) {
    const auto u = coordkit::test::random_point(2, seed, 1.5);  // p[2] = p[1] + u
    g.evaluate(u, f, c, ws);
    for (size_t j = 0; j < c.size(); ++j) {
      const std::string& name = g.constraints()[j].label;
      const auto ob = std::find_if(obstacles.begin(), obstacles.end(),
                                   [&](const auto& o) { return name.rfind(o.name, 0) == 0; });
      ASSERT_NE(ob, obstacles.end()) << name;
      const double clearance = cp::obstacle_clearance(ob->spec, 0.2, u);
      if (ob->spec.shape == cp::ObstacleSpec::Shape::Lane) {
        const bool upper = name.find("/upper") != std::string::npos;
        EXPECT_NEAR(c[j], upper ? 2.5 - 0.2 - u[1] : u[1] + 2 + 0.2 * -1, 1e-12) << name;
        continue;
      }
      if (std::abs(clearance) > 1e-9) {
        EXPECT_EQ(c[j] > 0, clearance > 0) << name;
      }
      if (ob->spec.shape == cp::ObstacleSpec::Shape::Circle) {
        EXPECT_NEAR(c[j], std::pow(clearance + 0.6, 2) - 0.36, 1e-12);
      }
      ++checked;
      inside += clearance < 0;
    }
  }
  EXPECT_EQ(checked, 1000);
  EXPECT_GT(inside, 20);  // the points probe both sides
  expect_error(
      "agents:\n  - {name: a, model: single_integrator_2d, dt: 1, initial: {px: 0, py: 0}}\n"
      "objective: [{expr: \"sq_norm(a.u)\"}]\n"
      "obstacles:\n  - {name: bent, shape: polygon, vertices: [[0, 0], [2, 0], [1, 0.2], [1, "
      "2]]}\n",
      "[[0, 0]", 0, "not strictly convex at vertex");
}

TEST(RobotLanguage, TunnellingBetweenSamplesIsFlagged) {
  // Two discs of radius 0.25 swap ends of a line in one stage: both samples are 2 apart, and
  // midway they pass through each other (closest approach 0: depth 0.5 at fraction 0.5). A
  // third agent crosses a circle obstacle of radius 0.2 the same way (depth 0.45).
  const auto g = compile_text(
      "agents:\n"
      "  - {name: a, model: single_integrator_2d, dt: 1, radius: 0.25, initial: {px: -1, py: 0}}\n"
      "  - {name: b, model: single_integrator_2d, dt: 1, radius: 0.25, initial: {px: 1, py: 0}}\n"
      "  - {name: c, model: single_integrator_2d, dt: 1, radius: 0.25, initial: {px: -1, py: 5}}\n"
      "objective: [{agents: all, expr: \"sq_norm(i.u)\"}]\n"
      "collisions: {pairs: [[a, b]]}\n"
      "obstacles: [{name: post, shape: circle, centre: [0, 5], radius: 0.2, agents: [c]}]\n");
  auto ws = g.make_workspace();
  const std::vector<double> x{2, 0, -2, 0, 2, 0};  // a.vx a.vy b.vx b.vy c.vx c.vy
  std::vector<double> z(g.states().size());
  g.state_trajectory(x, z, ws);
  const auto events = cp::continuous_collisions(g.geometry(), g.states(), z);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_TRUE(events[0].pair);
  EXPECT_EQ(events[0].name, "collision/a/b");
  EXPECT_EQ(events[0].stage, 1);
  EXPECT_NEAR(events[0].fraction, 0.5, 1e-15);
  EXPECT_NEAR(events[0].depth, 0.5, 1e-15);
  EXPECT_FALSE(events[1].pair);
  EXPECT_EQ(events[1].name, "post/c");
  EXPECT_NEAR(events[1].depth, 0.45, 1e-15);
  // The samples themselves satisfy every constraint: the compiled constraints do not see it.
  std::vector<double> f(1), c(g.num_constraints());
  g.evaluate(x, f, c, ws);
  for (double v : c) EXPECT_GT(v, 0);
  // Passing side by side (closest approach 2.4 / |(4, 1.2)| = 0.575 > 0.5) is no violation.
  const std::vector<double> apart{2, 0.6, -2, -0.6, 0, 0};
  g.state_trajectory(apart, z, ws);
  EXPECT_TRUE(cp::continuous_collisions(g.geometry(), g.states(), z).empty());
}

TEST(RobotLanguage, AnalyzeReportsTunnellingAndSubstepsEnforceClearance) {
  // Collisions at the samples only: the equilibria of the swap pass through each other between
  // two samples (depth > 0.5 of the 0.6 needed); the report and the summary say so. With
  // substeps: 4 the segments are constrained at three inner points and what is left is the
  // corner cutting between them (depth < 0.1).
  const std::string file = std::string(COORDKIT_TEST_INPUTS) + "/robots/tunnel.yaml";
  const std::string dir = ::testing::TempDir() + "coordkit_tunnel";
  auto worst_depth = [&](const std::string& problem, const std::string& out) {
    const auto r = coordkit::test::run_shell(std::string(COORDKIT_CLI) + " analyze " + problem +
                                             " --threads 2 --out " + out + " 2>&1");
    EXPECT_EQ(r.exit_code, 0) << r.out;
    EXPECT_NE(r.out.find("continuous collision check:"), std::string::npos) << r.out;
    std::ifstream in(out + "/report.json");
    const auto report = nlohmann::json::parse(in);
    double worst = 0;
    for (const auto& s : report.at("solutions")) {
      for (const auto& e : s.at("continuous_collisions")) {
        EXPECT_EQ(e.at("name"), "collision/a/b");
        worst = std::max(worst, e.at("depth").get<double>());
      }
    }
    return worst;
  };
  EXPECT_GT(worst_depth(file, dir), 0.5);
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  std::string sub = text.str();
  sub.replace(sub.find("collisions: {pairs: all}"), 24, "collisions: {pairs: all, substeps: 4}");
  const std::string sub_file = ::testing::TempDir() + "coordkit_tunnel_substeps.yaml";
  std::ofstream(sub_file) << sub;
  const double with_substeps = worst_depth(sub_file, dir + "_substeps");
  EXPECT_LT(with_substeps, 0.1);
  // The report with its geometry and violations holds to the schema and verifies.
  const auto v =
      coordkit::test::run_shell(std::string(COORDKIT_CLI) + " verify " + dir + "/report.json 2>&1");
  EXPECT_EQ(v.exit_code, 0) << v.out;
}

TEST(RobotLanguage, WindingTellsWhoPassesOnWhichSide) {
  // a and b swap ends in two stages, a over the top and b under: the vector from a to b turns
  // from 0 through -pi/2 to -pi, one clockwise half-turn (-1); mirrored, +1. c stays far away
  // and still: the a/c vector turns by less than a quarter-turn (0).
  const auto g = compile_text(
      "horizon: 2\nagents:\n"
      "  - {name: a, model: single_integrator_2d, dt: 1, initial: {px: -1, py: 0}}\n"
      "  - {name: b, model: single_integrator_2d, dt: 1, initial: {px: 1, py: 0}}\n"
      "  - {name: c, model: single_integrator_2d, dt: 1, initial: {px: 0, py: 50}}\n"
      "objective: [{agents: all, expr: \"sq_norm(i.u)\"}]\n");
  auto ws = g.make_workspace();
  std::vector<double> z(g.states().size());
  // controls by agent, then stage: a.vx[1] a.vy[1] a.vx[2] a.vy[2], then b, then c
  g.state_trajectory(std::vector<double>{1, 1, 1, -1, -1, -1, -1, 1, 0, 0, 0, 0}, z, ws);
  auto w = coordkit::app::winding(g, z);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[0], (std::pair<std::string, int>{"a/b", -1}));
  EXPECT_EQ(w[1].second, 0);
  EXPECT_EQ(w[2].second, 0);
  EXPECT_EQ(coordkit::app::behaviour_key(w), "a/b -1");
  g.state_trajectory(std::vector<double>{1, -1, 1, 1, -1, 1, -1, -1, 0, 0, 0, 0}, z, ws);
  w = coordkit::app::winding(g, z);
  EXPECT_EQ(w[0].second, 1);
}

TEST(RobotLanguage, ExportWritesEachSolutionAsCsvAndVersionPrints) {
  const std::string cli = COORDKIT_CLI;
  const std::string dir = ::testing::TempDir() + "coordkit_export";
  const std::string file = std::string(COORDKIT_TEST_INPUTS) + "/robots/tunnel.yaml";
  ASSERT_EQ(coordkit::test::run_shell(cli + " analyze " + file + " --quiet --starts 10 --out " +
                                      dir + " 2>&1")
                .exit_code,
            0);
  std::filesystem::remove_all(dir + "/csv");
  const auto r =
      coordkit::test::run_shell(cli + " export " + dir + "/report.json --csv " + dir + "/csv 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream in(dir + "/report.json");
  const auto report = nlohmann::json::parse(in);
  for (const auto& s : report.at("solutions")) {
    std::ifstream csv(dir + "/csv/solution_" + std::to_string(s.at("id").get<int>()) + ".csv");
    std::string header;
    ASSERT_TRUE(std::getline(csv, header));
    std::vector<std::string> columns;
    std::stringstream hs(header);
    for (std::string c; std::getline(hs, c, ',');) columns.push_back(c);
    ASSERT_GE(columns.size(), 8u);
    EXPECT_EQ(columns[0], "t");
    EXPECT_EQ(columns[1], "time");  // the file has dt
    const auto a_px = std::find(columns.begin(), columns.end(), "a.px") - columns.begin();
    const auto b_vx = std::find(columns.begin(), columns.end(), "b.vx") - columns.begin();
    ASSERT_LT(static_cast<size_t>(b_vx), columns.size());
    int rows = 0;
    for (std::string line; std::getline(csv, line); ++rows) {
      std::vector<std::string> cells;
      std::stringstream ls(line);
      for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
      EXPECT_EQ(std::stoi(cells[0]), rows + 1);
      EXPECT_DOUBLE_EQ(std::stod(cells[1]), rows * 1.0);
      EXPECT_DOUBLE_EQ(std::stod(cells[static_cast<size_t>(a_px)]),
                       s.at("states").at("a").at("px").at(static_cast<size_t>(rows)).get<double>());
      if (rows < 3) {
        EXPECT_DOUBLE_EQ(
            std::stod(cells[static_cast<size_t>(b_vx)]),
            s.at("variables").at("b").at("vx").at(static_cast<size_t>(rows)).get<double>());
      }
    }
    EXPECT_EQ(rows, 4);  // stages 1..T+1
  }
  // A report that is not one writes nothing.
  const std::string bad = ::testing::TempDir() + "coordkit_bad_report.json";
  std::ofstream(bad) << "{\"schema\": \"nonsense\"}";
  std::filesystem::remove_all(dir + "/bad");
  const auto b = coordkit::test::run_shell(cli + " export " + bad + " --csv " + dir + "/bad 2>&1");
  EXPECT_EQ(b.exit_code, 1) << b.out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/bad/solution_0.csv"));
  const auto v = coordkit::test::run_shell(cli + " --version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_EQ(v.out.rfind("coordkit 0.", 0), 0u) << v.out;
}

TEST(RobotLanguage, SummaryNamesIntervalsAndSaysWhenCoordinationDoesNotPay) {
  // The paper's T = 6 game: intervals as [s, e], one line each, [4, 5] first with p* = 0.1444
  // (the paper's Figure 3). The tunnel has no uncoordinated solution: one sentence instead.
  const std::string cli = COORDKIT_CLI;
  const auto t6 = coordkit::test::run_shell(cli + " analyze " +
                                            coordkit::test::data_path("paper/dynamic_T6.yaml") +
                                            " --out " + ::testing::TempDir() + "coordkit_t6s");
  ASSERT_EQ(t6.exit_code, 0) << t6.out;
  const std::regex line(
      R"(    p = \d\.\d{4}  \[\d+, \d+\]  \|SOL_S\| = \d+  fbar = [0-9.]+  q = [0-9.]+)");
  std::stringstream out(t6.out);
  int listed = 0;
  for (std::string l; std::getline(out, l);) {
    if (l.rfind("    p = ", 0) != 0) continue;
    EXPECT_TRUE(std::regex_match(l, line)) << l;
    if (listed++ == 0) {
      EXPECT_EQ(l.substr(0, 22), "    p = 0.1444  [4, 5]");
    }
  }
  EXPECT_EQ(listed, 8);
  const auto tunnel = coordkit::test::run_shell(
      cli + " analyze " + std::string(COORDKIT_TEST_INPUTS) + "/robots/tunnel.yaml --out " +
      ::testing::TempDir() + "coordkit_tunnel_summary");
  ASSERT_EQ(tunnel.exit_code, 0) << tunnel.out;
  EXPECT_NE(tunnel.out.find("coordination does not pay: every interval's solutions have the same "
                            "expected team cost"),
            std::string::npos)
      << tunnel.out;
  EXPECT_EQ(tunnel.out.find("    p = "), std::string::npos) << tunnel.out;
}

TEST(RobotLanguage, RobotFiguresDrawObstaclesOverlapsEverySolutionAndAnAnimation) {
  if (coordkit::test::run_shell("command -v gnuplot").exit_code != 0) GTEST_SKIP() << "no gnuplot";
  const std::string cli = COORDKIT_CLI;
  const std::string dir = ::testing::TempDir() + "coordkit_robot_figures";
  std::filesystem::remove_all(dir);
  ASSERT_EQ(coordkit::test::run_shell(cli + " analyze " + std::string(COORDKIT_TEST_INPUTS) +
                                      "/robots/tunnel.yaml --quiet --out " + dir + " 2>&1")
                .exit_code,
            0);
  auto text_of = [](const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  const auto r = coordkit::test::run_shell(cli + " plot " + dir + "/report.json --out " + dir +
                                           "/fig --solutions all --animate 0 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string gp = text_of(dir + "/fig/robots.gp");
  EXPECT_NE(gp.find("set object circle at 0,2 size 0.3"), std::string::npos);  // the post
  EXPECT_NE(gp.find("title 'overlap'"), std::string::npos);  // the tunnelling is marked
  EXPECT_NE(gp.find(" w circles "), std::string::npos);      // the bodies
  const std::string gif = text_of(dir + "/fig/robots_0.gif");
  EXPECT_EQ(gif.substr(0, 6), "GIF89a");
  const std::string anim = text_of(dir + "/fig/robots_0.gp");
  size_t frames = 0;
  for (auto at = anim.find("\nplot "); at != std::string::npos; at = anim.find("\nplot ", at + 1))
    ++frames;
  EXPECT_EQ(frames, 4u);  // stages 1..T+1
  // Every non-rejected solution is drawn, six a page; what is left out is said.
  ASSERT_EQ(coordkit::test::run_shell(cli + " analyze " +
                                      coordkit::test::data_path("robots/four_drones_swap.yaml") +
                                      " --starts 20 --quiet --out " + dir + "/drones 2>&1")
                .exit_code,
            0);
  std::ifstream in(dir + "/drones/report.json");
  const auto report = nlohmann::json::parse(in);
  size_t drawn = 0, rejected = 0;
  for (const auto& s : report.at("solutions"))
    (s.at("class") == "rejected" ? rejected : drawn) += s.at("mirrors").empty() ? 1 : 0;
  const auto d = coordkit::test::run_shell(cli + " plot " + dir + "/drones/report.json --out " +
                                           dir + "/drones/fig 2>&1");
  ASSERT_EQ(d.exit_code, 0) << d.out;
  size_t panels = 0, pages = 0;
  for (size_t page = 0; page < 10; ++page) {
    const std::string path =
        dir + "/drones/fig/robots" + (page ? "_" + std::to_string(page + 1) : "") + ".gp";
    if (!std::filesystem::exists(path)) break;
    ++pages;
    const std::string text = text_of(path);
    for (auto at = text.find("set title '#"); at != std::string::npos;
         at = text.find("set title '#", at + 1))
      ++panels;
  }
  EXPECT_EQ(panels, 2 * drawn);  // each script renders the PNG, then the SVG
  EXPECT_EQ(pages, (drawn + 5) / 6);
  if (rejected) {
    EXPECT_NE(d.out.find("rejected (--solutions all draws them)"), std::string::npos) << d.out;
  }
  // --solutions IDS draws those only.
  const int first = report.at("solutions").at(0).at("id");
  const auto one =
      coordkit::test::run_shell(cli + " plot " + dir + "/drones/report.json --out " + dir +
                                "/drones/one --solutions " + std::to_string(first) + " 2>&1");
  ASSERT_EQ(one.exit_code, 0) << one.out;
  const std::string single = text_of(dir + "/drones/one/robots.gp");
  EXPECT_NE(single.find("set title '#" + std::to_string(first) + " "), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir + "/drones/one/robots_2.gp"));
}

TEST(RobotLanguage, BuiltInCostTermsAreTheirFormulas) {
  // goal, effort, track, lane and speed for one unicycle over three stages, against the same
  // sums written by hand.
  const std::string head =
      "horizon: 3\nparameters: {dt: 0.5}\ndata: {xr: [0, 1, 2, 3], yr: [0, 0.5, 0.5, 0]}\n"
      "agents:\n  - {name: a, model: unicycle, method: euler, parameters: {goal: [3, 1], w: 2},"
      " initial: {px: 0, py: 0.2, theta: 0.1, v: 1}}\nobjective:\n";
  const auto built = compile_text(
      head +
      "  - {term: goal, weight: w}\n  - {term: effort, weight: 0.1}\n"
      "  - {term: track, path: [xr, yr]}\n  - {term: lane, normal: [0, 1], centre: 0.3}\n"
      "  - {term: speed, speed: 1.5, weight: 3, agents: all}\n");
  const auto by_hand =
      compile_text(head +
                   "  - {over: final, expr: \"2 * ((a.px - 3)^2 + (a.py - 1)^2)\"}\n"
                   "  - {expr: \"0.1 * (a.accel^2 + a.omega^2)\"}\n"
                   "  - {over: states, expr: \"(a.px - xr[t])^2 + (a.py - yr[t])^2\"}\n"
                   "  - {over: states, expr: \"(a.py - 0.3)^2\"}\n"
                   "  - {over: states, expr: \"3 * (a.v - 1.5)^2\"}\n");
  auto wa = built.make_workspace();
  auto wb = by_hand.make_workspace();
  std::vector<double> fa(1), fb(1), none;
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto u = coordkit::test::random_point(built.num_variables(), seed, 1.0);
    built.evaluate(u, fa, none, wa);
    by_hand.evaluate(u, fb, none, wb);
    EXPECT_NEAR(fa[0], fb[0], 1e-12 * (1 + std::abs(fb[0])));
  }
  expect_error(head + "  - {term: sprint, weight: 2}\n", "sprint", 0, "unknown term 'sprint'");
  expect_error(head + "  - {term: track, path: [xr]}\n", "track", 0,
               "needs 'path': one data name per axis");
}
