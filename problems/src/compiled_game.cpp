#include "coordkit/problems/compiled_game.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace coordkit::problems {

namespace {
void require_size(std::span<const double> s, size_t n, const char* what) {
  if (s.size() != n)
    throw std::invalid_argument(std::string("CompiledGame: ") + what + " has size " +
                                std::to_string(s.size()) + ", expected " + std::to_string(n));
}
}  // namespace

CompiledGame::Workspace CompiledGame::make_workspace() const {
  Workspace ws;
  ws.values = values_->make_workspace();
  ws.first = first_->make_workspace();
  ws.hessian = hessian_->make_workspace();
  ws.states = states_tape_->make_workspace();
  ws.mcp = mcp_->make_workspace();
  if (rollout_) ws.rollout = rollout_->make_workspace();
  ws.mcp_F.assign(mcp_dimension(), 0.0);
  ws.inputs.assign(num_variables() + num_objectives() + num_constraints(), 0.0);
  ws.outputs.assign(
      std::max({values_->num_outputs(), first_->num_outputs(), states_tape_->num_outputs()}), 0.0);
  return ws;
}

void CompiledGame::evaluate(std::span<const double> x, std::span<double> objectives,
                            std::span<double> constraints, Workspace& ws) const {
  require_size(x, num_variables(), "x");
  require_size(objectives, num_objectives(), "objectives");
  require_size(constraints, num_constraints(), "constraints");
  std::span<double> out(ws.outputs.data(), values_->num_outputs());
  values_->evaluate(x, out, ws.values);
  std::copy_n(out.begin(), num_objectives(), objectives.begin());
  std::copy(out.begin() + static_cast<long>(num_objectives()), out.end(), constraints.begin());
}

void CompiledGame::first_derivatives(std::span<const double> x, std::span<double> gradient_values,
                                     std::span<double> jacobian_values, Workspace& ws) const {
  require_size(x, num_variables(), "x");
  require_size(gradient_values, gradient_pattern_.nnz(), "gradient values");
  require_size(jacobian_values, jacobian_pattern_.nnz(), "jacobian values");
  std::span<double> out(ws.outputs.data(), first_->num_outputs());
  first_->evaluate(x, out, ws.first);
  std::copy_n(out.begin(), gradient_values.size(), gradient_values.begin());
  std::copy(out.begin() + static_cast<long>(gradient_values.size()), out.end(),
            jacobian_values.begin());
}

double CompiledGame::team_cost(std::span<const double> objectives) const {
  require_size(objectives, num_objectives(), "objective values");
  double sum = 0;
  for (size_t k = 0; k < objectives.size(); ++k) sum += team_weights_[k] * objectives[k];
  return sum;
}

void CompiledGame::weighted_hessian(std::span<const double> x,
                                    std::span<const double> objective_weights,
                                    std::span<const double> multipliers, std::span<double> values,
                                    Workspace& ws) const {
  require_size(x, num_variables(), "x");
  require_size(objective_weights, num_objectives(), "objective weights");
  require_size(multipliers, num_constraints(), "multipliers");
  require_size(values, hessian_pattern_.nnz(), "hessian values");
  auto in = ws.inputs.begin();
  in = std::copy(x.begin(), x.end(), in);
  in = std::copy(objective_weights.begin(), objective_weights.end(), in);
  std::copy(multipliers.begin(), multipliers.end(), in);
  hessian_->evaluate(ws.inputs, values, ws.hessian);
}

void CompiledGame::lagrangian_hessian(int agent, std::span<const double> x,
                                      std::span<const double> multipliers, std::span<double> values,
                                      Workspace& ws) const {
  require_size(x, num_variables(), "x");
  require_size(multipliers, num_constraints(), "multipliers");
  require_size(values, hessian_pattern_.nnz(), "hessian values");
  if (agent < 0 || static_cast<size_t>(agent) >= num_agents())
    throw std::invalid_argument("CompiledGame::lagrangian_hessian: no agent " +
                                std::to_string(agent));
  auto in = ws.inputs.begin();
  in = std::copy(x.begin(), x.end(), in);
  for (size_t k = 0; k < num_objectives(); ++k)
    *in++ = static_cast<int>(k) == objective_of(agent) ? 1.0 : 0.0;
  for (size_t j = 0; j < num_constraints(); ++j)
    *in++ = in_lagrangian(agent, static_cast<int>(j)) ? multipliers[j] : 0.0;
  hessian_->evaluate(ws.inputs, values, ws.hessian);
}

void CompiledGame::mcp_function(std::span<const double> z, std::span<double> F,
                                Workspace& ws) const {
  require_size(z, mcp_dimension(), "z");
  require_size(F, mcp_dimension(), "F");
  mcp_->evaluate_group(0, z, F, ws.mcp);
  ws.mcp_z.assign(z.begin(), z.end());
}

void CompiledGame::mcp_jacobian(std::span<const double> z, std::span<double> values,
                                Workspace& ws) const {
  require_size(z, mcp_dimension(), "z");
  require_size(values, mcp_pattern_.nnz(), "MCP Jacobian values");
  if (!std::equal(z.begin(), z.end(), ws.mcp_z.begin(), ws.mcp_z.end()))
    mcp_function(z, ws.mcp_F, ws);
  mcp_->evaluate_group(1, {}, values, ws.mcp);
}

void CompiledGame::state_trajectory(std::span<const double> x, std::span<double> values,
                                    Workspace& ws) const {
  require_size(x, num_variables(), "x");
  require_size(values, states_.size(), "state values");
  states_tape_->evaluate(x, values, ws.states);
}

void CompiledGame::follow_dynamics(std::span<double> x, Workspace& ws) const {
  require_size(x, num_variables(), "x");
  if (!rollout_ || rollout_slots_.empty()) return;
  std::vector<double> rolled(rollout_slots_.size());
  rollout_->evaluate(x, rolled, ws.rollout);
  for (size_t k = 0; k < rolled.size(); ++k) x[static_cast<size_t>(rollout_slots_[k])] = rolled[k];
}

}  // namespace coordkit::problems
