#pragma once
// The built-in robot models of problem files (`model:` in a type) and the discretisation of
// continuous-time dynamics (`rate:` of a state) into next-state expressions, by the explicit
// Euler step or the classical fourth-order Runge-Kutta step over one stage of length dt.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "coordkit/problems/expr.hpp"

namespace coordkit::problems {

struct RobotModel {
  std::string name;
  std::vector<std::string> controls;
  std::vector<std::pair<std::string, std::string>> states;  // name, rate (an expression)
  std::vector<std::pair<std::string, std::vector<std::string>>> vectors;
  std::string position;                                    // the vector collisions use
  std::vector<std::pair<std::string, double>> parameters;  // defaults; NaN: must be given
};

// The model of that name, or nullptr; model_names() lists them for messages.
const RobotModel* find_robot_model(const std::string& name);
std::string model_names();

enum class Discretization { Euler, RungeKutta4 };
std::optional<Discretization> discretization_from_string(const std::string& s);

// Next-state expressions of states with continuous-time rates: x + dt f(x, u) (Euler) or the RK4
// step, the controls held over the stage. A rate refers to its agent's states by bare name (`v`,
// `v[t]`); those references are what the intermediate steps replace.
std::vector<Expr> discretize(const std::vector<std::string>& states, const std::vector<Expr>& rates,
                             const Expr& dt, Discretization method);

}  // namespace coordkit::problems
