// The paper's dynamic separation game built with the C++ API instead of a problem file, then
// evaluated with exact derivatives. Build: link against coordkit::coordkit.
#include <coordkit/problems/builder.hpp>
#include <coordkit/problems/compiled_game.hpp>
#include <iostream>
#include <vector>

int main() {
  using namespace coordkit::problems;
  using namespace coordkit::problems::dsl;

  Game game;
  game.name = "dynamic separation game, T = 6";
  game.horizon = 6;
  game.set_parameter("tau", 0.5).set_parameter("gamma", 1.0).set_parameter("rho", 1.5);
  for (const char* name : {"a", "b"}) {
    // z[t+1] = z[t] + u[t], z[1] = 0; unqualified names are the agent's own variables.
    game.add_agent(name, "robot").add_control("u").add_state("z", param("z") + param("u"), c(0));
  }
  const Expr ua = var("a", "u"), ub = var("b", "u"), za = var("a", "z"), zb = var("b", "z");
  game.add_team_term(param("tau") * (sq(ua) + sq(ub)), StageSet::controls());
  game.add_team_term(param("gamma") * exp(-sq((za - zb) / param("rho"))), StageSet::states());

  const CompiledGame compiled = compile(game);  // substituted formulation: x = (a.u, b.u)
  auto ws = compiled.make_workspace();
  std::vector<double> x(compiled.num_variables(), 0.1), f(1), g(compiled.gradient_pattern().nnz());
  std::vector<double> constraints, jacobian;
  compiled.evaluate(x, f, constraints, ws);
  compiled.first_derivatives(x, g, jacobian, ws);
  std::vector<double> h(compiled.hessian_pattern().nnz());
  compiled.lagrangian_hessian(0, x, {}, h, ws);
  std::cout << compiled.num_variables() << " variables, f = " << f[0] << ", Hessian nonzeros "
            << compiled.hessian_pattern().nnz() << '\n';
  return 0;
}
