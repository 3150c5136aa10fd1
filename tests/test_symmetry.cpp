// Mirror images: agents are interchangeable only when their variables correspond (by name and
// stage) and the swap maps objectives and constraints onto each other, kinds and owners included.
#include <gtest/gtest.h>

#include <string>

#include "coordkit/problems/loader.hpp"
#include "coordkit/solvers/multistart.hpp"

namespace cp = coordkit::problems;
namespace cs = coordkit::solvers;

namespace {
cp::CompiledGame game_of(const std::string& yaml) {
  return cp::compile(cp::load_game_from_string(yaml));
}
}  // namespace

// a.x >= 0 (private to a) and b.x == 0 (private to b) take the same values under the swap, but
// one is an inequality and the other an equality: no symmetry. Both inequalities: a symmetry.
TEST(Symmetry, ConstraintKindsMustCorrespond) {
  const std::string base =
      "agents:\n  - {name: a, controls: [x]}\n  - {name: b, controls: [x]}\n"
      "objective: [{expr: \"a.x^2 + b.x^2\"}]\n"
      "constraints:\n  - {name: ca, expr: \"a.x >= 0\"}\n  - {name: cb, expr: \"b.x RELATION "
      "0\"}\n";
  std::string mixed = base, same = base;
  mixed.replace(mixed.find("RELATION"), 8, "==");
  same.replace(same.find("RELATION"), 8, ">=");
  EXPECT_TRUE(cs::interchangeable_agents(game_of(mixed)).empty());
  EXPECT_EQ(cs::interchangeable_agents(game_of(same)).size(), 1u);
}

// b declares its controls in the other order: the swap pairs a.u with b.u by name (by position it
// would pair a.u with b.v, which is no symmetry of this objective).
TEST(Symmetry, VariablesCorrespondByName) {
  const auto g = game_of(
      "agents:\n  - {name: a, controls: [u, v]}\n  - {name: b, controls: [v, u]}\n"
      "objective: [{expr: \"(a.u - 1)^2 + (b.u - 1)^2 + 3 * a.v^2 + 3 * b.v^2 + a.u * b.u\"}]\n");
  EXPECT_EQ(cs::interchangeable_agents(g).size(), 1u);
}

// The same constraint written twice: the constraint permutation is one to one (it used to map
// both copies onto the first, leaving a multiplier of the mirror image unset). Every mirror
// image is polished to a solution.
TEST(Symmetry, DuplicateConstraintsMirrorCleanly) {
  const auto g = game_of(
      "agents:\n  - {name: a, controls: [x]}\n  - {name: b, controls: [y]}\n"
      "objective: [{expr: \"0.5 * (a.x^2 + b.y^2) + exp(-((a.x - b.y) / 1.5)^2)\"}]\n"
      "constraints:\n  - {name: c1, expr: \"a.x + b.y <= 5\"}\n"
      "  - {name: c2, expr: \"a.x + b.y <= 5\"}\n");
  ASSERT_EQ(cs::interchangeable_agents(g).size(), 1u);
  cs::MultistartSettings s;
  s.starts = 3;
  s.threads = 1;
  const auto r = cs::run_multistart(g, s);
  ASSERT_EQ(r.solutions.size(), 3u);  // (+-c, -+c) and the origin
  for (const auto& sol : r.solutions) {
    EXPECT_LE(sol.solve.natural_residual, 1e-9);
    if (std::abs(sol.z(0)) > 0.1) {
      EXPECT_EQ(sol.mirrors.size(), 1u);
    }
  }
}
