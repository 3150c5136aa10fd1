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
  ws.derivatives = derivatives_->make_workspace();
  ws.states = states_tape_->make_workspace();
  ws.mcp = mcp_->make_workspace();
  if (rollout_) ws.rollout = rollout_->make_workspace();
  ws.weights.assign(num_objectives() + num_constraints(), 0.0);
  ws.outputs.assign(values_->num_outputs(), 0.0);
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
  derivatives_->set_inputs(0, x, ws.derivatives);
  derivatives_->run(1, gradient_values, ws.derivatives);
  derivatives_->run(2, jacobian_values, ws.derivatives);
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
  auto in = std::copy(objective_weights.begin(), objective_weights.end(), ws.weights.begin());
  std::copy(multipliers.begin(), multipliers.end(), in);
  hessian(x, values, ws);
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
  auto in = ws.weights.begin();
  for (size_t k = 0; k < num_objectives(); ++k)
    *in++ = static_cast<int>(k) == objective_of(agent) ? 1.0 : 0.0;
  for (size_t j = 0; j < num_constraints(); ++j)
    *in++ = in_lagrangian(agent, static_cast<int>(j)) ? multipliers[j] : 0.0;
  hessian(x, values, ws);
}

void CompiledGame::hessian(std::span<const double> x, std::span<double> values,
                           Workspace& ws) const {
  derivatives_->set_inputs(0, x, ws.derivatives);  // the weights' slots follow x's
  derivatives_->set_inputs(x.size(), ws.weights, ws.derivatives);
  derivatives_->run(3, values, ws.derivatives);
}

void CompiledGame::mcp_function(std::span<const double> z, std::span<double> F,
                                Workspace& ws) const {
  require_size(z, mcp_dimension(), "z");
  require_size(F, mcp_dimension(), "F");
  mcp_->set_inputs(0, z, ws.mcp);
  mcp_->run(0, F, ws.mcp);
}

void CompiledGame::mcp_jacobian(std::span<const double> z, std::span<double> values,
                                Workspace& ws) const {
  require_size(z, mcp_dimension(), "z");
  require_size(values, mcp_pattern_.nnz(), "MCP Jacobian values");
  mcp_->set_inputs(0, z, ws.mcp);  // F's registers kept at F's z
  mcp_->run(1, values, ws.mcp);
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
  std::vector<double>& rolled = ws.rolled;
  rolled.resize(rollout_slots_.size());
  rollout_->evaluate(x, rolled, ws.rollout);
  for (size_t k = 0; k < rolled.size(); ++k) x[static_cast<size_t>(rollout_slots_[k])] = rolled[k];
}

}  // namespace coordkit::problems
