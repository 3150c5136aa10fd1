#include "dynamics_library.hpp"

#include <cmath>
#include <limits>

namespace coordkit::problems {

namespace {

constexpr double kRequired = std::numeric_limits<double>::quiet_NaN();

const std::vector<RobotModel>& models() {
  static const std::vector<RobotModel> all = {
      {"single_integrator_2d",
       {"vx", "vy"},
       {{"px", "vx"}, {"py", "vy"}},
       {{"p", {"px", "py"}}, {"u", {"vx", "vy"}}},
       "p",
       {}},
      {"single_integrator_3d",
       {"vx", "vy", "vz"},
       {{"px", "vx"}, {"py", "vy"}, {"pz", "vz"}},
       {{"p", {"px", "py", "pz"}}, {"u", {"vx", "vy", "vz"}}},
       "p",
       {}},
      {"double_integrator", {"a"}, {{"x", "v"}, {"v", "a"}}, {}, "", {}},
      {"double_integrator_2d",
       {"ax", "ay"},
       {{"px", "vx"}, {"py", "vy"}, {"vx", "ax"}, {"vy", "ay"}},
       {{"p", {"px", "py"}}, {"v", {"vx", "vy"}}, {"u", {"ax", "ay"}}},
       "p",
       {}},
      {"double_integrator_3d",
       {"ax", "ay", "az"},
       {{"px", "vx"}, {"py", "vy"}, {"pz", "vz"}, {"vx", "ax"}, {"vy", "ay"}, {"vz", "az"}},
       {{"p", {"px", "py", "pz"}}, {"v", {"vx", "vy", "vz"}}, {"u", {"ax", "ay", "az"}}},
       "p",
       {}},
      {"point_mass_2d",
       {"fx", "fy"},
       {{"px", "vx"},
        {"py", "vy"},
        {"vx", "fx / mass - drag * vx"},
        {"vy", "fy / mass - drag * vy"}},
       {{"p", {"px", "py"}}, {"v", {"vx", "vy"}}, {"u", {"fx", "fy"}}},
       "p",
       {{"mass", 1.0}, {"drag", 0.0}}},
      {"point_mass_3d",
       {"fx", "fy", "fz"},
       {{"px", "vx"},
        {"py", "vy"},
        {"pz", "vz"},
        {"vx", "fx / mass - drag * vx"},
        {"vy", "fy / mass - drag * vy"},
        {"vz", "fz / mass - drag * vz - gravity"}},
       {{"p", {"px", "py", "pz"}}, {"v", {"vx", "vy", "vz"}}, {"u", {"fx", "fy", "fz"}}},
       "p",
       {{"mass", 1.0}, {"drag", 0.0}, {"gravity", 0.0}}},
      {"unicycle",
       {"accel", "omega"},
       {{"px", "v * cos(theta)"}, {"py", "v * sin(theta)"}, {"theta", "omega"}, {"v", "accel"}},
       {{"p", {"px", "py"}}},
       "p",
       {}},
      {"kinematic_bicycle",
       {"accel", "steer"},
       {{"px", "v * cos(theta)"},
        {"py", "v * sin(theta)"},
        {"theta", "v * tan(steer) / wheelbase"},
        {"v", "accel"}},
       {{"p", {"px", "py"}}},
       "p",
       {{"wheelbase", kRequired}}},
  };
  return all;
}

bool is_state_reference(const ExprNode& n, const std::string& state) {
  if (n.name != state) return false;
  if (n.kind == ExprNode::Kind::Symbol) return true;
  return n.kind == ExprNode::Kind::Var && n.agent.empty() &&
         n.stage.base == StageRef::Base::Current && n.stage.offset == 0;
}

// The rates at x + h k: every bare reference to state s replaced by (s + h k_s).
std::vector<Expr> rates_at(const std::vector<std::string>& states, const std::vector<Expr>& rates,
                           const Expr& h, const std::vector<Expr>& k) {
  std::vector<Expr> shifted;
  for (size_t s = 0; s < states.size(); ++s)
    shifted.push_back(apply(Op::Add, {symbol(states[s]), apply(Op::Mul, {h, k[s]})}));
  std::vector<Expr> out;
  for (const Expr& r : rates)
    out.push_back(rewrite_leaves(r, [&](const ExprNode& n) -> Expr {
      for (size_t s = 0; s < states.size(); ++s)
        if (is_state_reference(n, states[s])) return shifted[s];
      return nullptr;
    }));
  return out;
}

}  // namespace

const RobotModel* find_robot_model(const std::string& name) {
  for (const auto& m : models())
    if (m.name == name) return &m;
  return nullptr;
}

std::string model_names() {
  std::string out;
  for (const auto& m : models()) out += (out.empty() ? "" : ", ") + m.name;
  return out;
}

std::optional<Discretization> discretization_from_string(const std::string& s) {
  if (s == "euler") return Discretization::Euler;
  if (s == "rk4") return Discretization::RungeKutta4;
  return std::nullopt;
}

std::vector<Expr> discretize(const std::vector<std::string>& states, const std::vector<Expr>& rates,
                             const Expr& dt, Discretization method) {
  std::vector<Expr> next;
  if (method == Discretization::Euler) {
    for (size_t s = 0; s < states.size(); ++s)
      next.push_back(apply(Op::Add, {symbol(states[s]), apply(Op::Mul, {dt, rates[s]})}));
    return next;
  }
  const Expr half = apply(Op::Div, {dt, number(2.0)});
  const std::vector<Expr> k1 = rates;
  const std::vector<Expr> k2 = rates_at(states, rates, half, k1);
  const std::vector<Expr> k3 = rates_at(states, rates, half, k2);
  const std::vector<Expr> k4 = rates_at(states, rates, dt, k3);
  const Expr sixth = apply(Op::Div, {dt, number(6.0)});
  for (size_t s = 0; s < states.size(); ++s) {
    const Expr two = number(2.0);
    const Expr sum =
        apply(Op::Add, {apply(Op::Add, {apply(Op::Add, {k1[s], apply(Op::Mul, {two, k2[s]})}),
                                        apply(Op::Mul, {two, k3[s]})}),
                        k4[s]});
    next.push_back(apply(Op::Add, {symbol(states[s]), apply(Op::Mul, {sixth, sum})}));
  }
  return next;
}

}  // namespace coordkit::problems
