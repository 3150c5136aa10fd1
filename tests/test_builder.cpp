// The C++ builder and the YAML loader produce the same game; builder-side errors name the item.
#include <gtest/gtest.h>

#include "coordkit/problems/builder.hpp"
#include "coordkit/problems/compiled_game.hpp"
#include "coordkit/problems/loader.hpp"
#include "test_support.hpp"

namespace cp = coordkit::problems;

namespace {
cp::Game built_dynamic_game(int T) {
  using namespace cp::dsl;
  cp::Game game;
  game.horizon = T;
  game.set_parameter("tau", 0.5).set_parameter("gamma", 1.0).set_parameter("rho", 1.5);
  for (const char* name : {"a", "b"})
    game.add_agent(name, "robot").add_control("u").add_state("z", param("z") + param("u"), c(0));
  game.add_team_term(param("tau") * (sq(var("a", "u")) + sq(var("b", "u"))));
  game.add_team_term(param("gamma") * exp(-sq((var("a", "z") - var("b", "z")) / param("rho"))),
                     cp::StageSet::states());
  return game;
}
}  // namespace

TEST(Builder, SameGameAsTheProblemFile) {
  const cp::CompiledGame built = cp::compile(built_dynamic_game(10));
  const cp::CompiledGame loaded =
      cp::compile(cp::load_game(coordkit::test::data_path("paper/dynamic_T10.yaml")));
  ASSERT_EQ(built.num_variables(), loaded.num_variables());
  ASSERT_EQ(built.hessian_pattern().col, loaded.hessian_pattern().col);
  auto wb = built.make_workspace(), wl = loaded.make_workspace();
  for (unsigned s = 0; s < 5; ++s) {
    const auto x = coordkit::test::random_point(built.num_variables(), s, 2.0);
    std::vector<double> fb(1), fl(1), none, hb(built.hessian_pattern().nnz()), hl(hb.size());
    built.evaluate(x, fb, none, wb);
    loaded.evaluate(x, fl, none, wl);
    EXPECT_DOUBLE_EQ(fb[0], fl[0]);
    built.lagrangian_hessian(1, x, {}, hb, wb);
    loaded.lagrangian_hessian(1, x, {}, hl, wl);
    for (size_t k = 0; k < hb.size(); ++k) EXPECT_DOUBLE_EQ(hb[k], hl[k]);
  }
}

TEST(Builder, ParameterOverridesAtCompileTime) {
  cp::CompileOptions o;
  o.parameters = {{"gamma", 0.0}};
  const cp::CompiledGame g = cp::compile(built_dynamic_game(3), o);
  auto ws = g.make_workspace();
  const std::vector<double> x{1, 2, 3, -1, -2, -3};
  std::vector<double> f(1), none;
  g.evaluate(x, f, none, ws);
  EXPECT_DOUBLE_EQ(f[0], 0.5 * (1 + 4 + 9 + 1 + 4 + 9));
  o.parameters = {{"sigma", 1.0}};
  EXPECT_THROW(cp::compile(built_dynamic_game(3), o), cp::InputError);
}

TEST(Builder, ErrorsNameTheItem) {
  using namespace cp::dsl;
  cp::Game game = built_dynamic_game(3);
  game.add_team_term(var("c", "u"));
  try {
    cp::compile(game);
    FAIL() << "no error";
  } catch (const cp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("team objective term 3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unknown agent 'c'"), std::string::npos) << e.what();
  }
}

TEST(Builder, SharingIsPrivateForOneAgentAndSharedOtherwise) {
  using namespace cp::dsl;
  cp::Game game = built_dynamic_game(3);
  game.add_constraint("own", cp::Comparison{var("a", "u"), cp::Relation::LessEqual, c(1)});
  game.add_constraint("gap", cp::parse_comparison("a.z - b.z >= 0.5"), cp::StageSet::of({3, 4}));
  game.add_constraint("forced", cp::parse_comparison("b.u >= -1"), cp::StageSet::controls(),
                      cp::Sharing::Shared);
  game.add_constraint("gnep", cp::parse_comparison("a.u + b.u <= 2"), cp::StageSet::controls(),
                      cp::Sharing::Private, "b");
  const cp::CompiledGame g = cp::compile(game);
  int own = 0, gap = 0, forced = 0, gnep = 0;
  for (const auto& c : g.constraints()) {
    if (c.label.rfind("own", 0) == 0) own += c.owner == 0;
    if (c.label.rfind("gap", 0) == 0) gap += c.shared();
    if (c.label.rfind("forced", 0) == 0) forced += c.shared();
    if (c.label.rfind("gnep", 0) == 0) gnep += c.owner == 1;
  }
  EXPECT_EQ(own, 3);
  EXPECT_EQ(gap, 2);
  EXPECT_EQ(forced, 3);
  EXPECT_EQ(gnep, 3);
  // b's private constraint enters b's Lagrangian only.
  for (size_t j = 0; j < g.num_constraints(); ++j) {
    if (g.constraints()[j].label.rfind("gnep", 0) != 0) continue;
    EXPECT_FALSE(g.in_lagrangian(0, static_cast<int>(j)));
    EXPECT_TRUE(g.in_lagrangian(1, static_cast<int>(j)));
  }
}

TEST(Builder, GeneralSumGameHasOneObjectivePerAgent) {
  using namespace cp::dsl;
  cp::Game game;
  game.add_agent("a").add_control("x");
  game.add_agent("b").add_control("y");
  game.add_agent_term("a", sq(param("x") - var("b", "y")));  // a's own x: unqualified
  game.add_agent_term("b", sq(param("y")) + var("a", "x") * param("y"));
  const cp::CompiledGame g = cp::compile(game);
  ASSERT_EQ(g.num_objectives(), 2u);
  auto ws = g.make_workspace();
  std::vector<double> x{2.0, 3.0}, f(2), none, hv(g.hessian_pattern().nnz());
  g.evaluate(x, f, none, ws);
  EXPECT_DOUBLE_EQ(f[0], 1.0);
  EXPECT_DOUBLE_EQ(f[1], 9.0 + 6.0);
  g.lagrangian_hessian(1, x, {}, hv, ws);  // Hessian of f_b = y^2 + x y
  const Eigen::MatrixXd H = cp::to_dense(g.hessian_pattern(), hv, true);
  EXPECT_DOUBLE_EQ(H(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(H(1, 0), 1.0);
  EXPECT_DOUBLE_EQ(H(1, 1), 2.0);
}
