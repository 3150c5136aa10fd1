#include <coordkit/problems/compiled_game.hpp>
#include <coordkit/problems/parse.hpp>
#include <iostream>

int main() {
  using namespace coordkit::problems;
  Game g;
  g.add_agent("a").add_control("x");
  g.add_agent("b").add_control("y");
  g.add_team_term(parse_expression("(a.x - 1)^2 + (b.y + 2)^2 + a.x * b.y"));
  const CompiledGame c = compile(g);
  auto ws = c.make_workspace();
  std::vector<double> x{1.0, -2.0}, f(1), none;
  c.evaluate(x, f, none, ws);
  std::cout << "f = " << f[0] << '\n';
  return f[0] == -2.0 ? 0 : 1;
}
