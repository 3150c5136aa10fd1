#pragma once
// A game turned into numbers: decision variables with owner, name and stage; constraints with
// kind and owner; flat tapes for values, exact first derivatives and the Hessian of any agent's
// Lagrangian, each with a sparsity pattern fixed at compile time. Every evaluation is `const` and
// thread-safe: scratch lives in a caller-owned Workspace.
#include <memory>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "coordkit/problems/game.hpp"
#include "coordkit/problems/geometry.hpp"
#include "coordkit/problems/sparse_pattern.hpp"
#include "coordkit/problems/tape.hpp"

namespace coordkit::problems {

struct VariableInfo {
  enum class Kind { Control, State };
  int agent = 0;
  std::string name;
  int stage = 1;  // 1-based
  Kind kind = Kind::Control;
  Bounds bounds;
  std::string label;  // "a.u[3]"
};

enum class ConstraintKind { Inequality, Equality };  // g(x) >= 0, h(x) = 0
enum class ConstraintOrigin { User, StateBound, Dynamics };
const char* to_string(ConstraintKind k);
const char* to_string(ConstraintOrigin o);

struct ConstraintInfo {
  std::string label;  // "separation[3]"
  ConstraintKind kind = ConstraintKind::Inequality;
  int owner = -1;  // -1: shared by all agents (one multiplier); otherwise private to that agent
  int stage = 1;
  ConstraintOrigin origin = ConstraintOrigin::User;
  // User constraints: the index into Game::constraints as compile() lowered it (the file's
  // constraints, then collisions and obstacles, geometry.hpp) and that constraint's name.
  int spec = -1;
  std::string name;
  bool shared() const { return owner < 0; }
};

struct StateInfo {
  int agent = 0;
  std::string name;
  int stage = 1;
  std::string label;
};

struct CompileOptions {
  std::optional<Formulation> formulation;                  // overrides the game's
  std::vector<std::pair<std::string, double>> parameters;  // override the game's values
  std::optional<int> horizon;                              // overrides the game's T (>= 1)
};

struct CompileStats {
  size_t graph_nodes = 0;
  size_t value_instructions = 0, first_order_instructions = 0, hessian_instructions = 0;
  size_t mcp_function_instructions = 0, mcp_jacobian_instructions = 0;
  size_t constant_constraints_dropped = 0;  // instances that depend on no decision variable
};

class CompiledGame {
 public:
  class Workspace {
   public:
    Workspace() = default;

   private:
    friend class CompiledGame;
    TapeWorkspace values, derivatives, states, mcp, rollout;
    std::vector<double> weights, outputs;  // the Hessian's objective weights and multipliers
    std::vector<double> rolled;            // follow_dynamics' states
  };

  Workspace make_workspace() const;

  const std::string& name() const { return name_; }
  int horizon() const { return horizon_; }
  Formulation formulation() const { return formulation_; }
  const std::vector<std::string>& agents() const { return agents_; }
  const std::vector<VariableInfo>& variables() const { return variables_; }
  const std::vector<ConstraintInfo>& constraints() const { return constraints_; }
  const std::vector<StateInfo>& states() const { return states_; }
  const std::vector<std::pair<std::string, double>>& parameters() const { return parameters_; }
  size_t num_agents() const { return agents_.size(); }
  size_t num_variables() const { return variables_.size(); }
  size_t num_constraints() const { return constraints_.size(); }
  size_t num_objectives() const { return num_objectives_; }
  bool is_team_game() const { return num_objectives_ == 1; }
  // The weight of each objective in the team objective sum_k w_k f_k: {1} for a team game, the
  // agents' weights (default 1) for a general-sum game.
  const std::vector<double>& team_weights() const { return team_weights_; }
  // sum_k w_k f_k of the objective values f.
  double team_cost(std::span<const double> objectives) const;
  // Index of the objective agent i minimises.
  int objective_of(int agent) const { return is_team_game() ? 0 : agent; }
  // Indices of agent i's decision variables, ascending.
  const std::vector<int>& agent_variables(int agent) const {
    return agent_variables_[static_cast<size_t>(agent)];
  }
  // True when constraint j enters agent i's Lagrangian (shared, or private to i).
  bool in_lagrangian(int agent, int j) const {
    const int o = constraints_[static_cast<size_t>(j)].owner;
    return o < 0 || o == agent;
  }
  // Functions of the language that are not differentiable everywhere (abs, min, max).
  const std::set<std::string>& nonsmooth_functions() const { return nonsmooth_; }
  const CompileStats& stats() const { return stats_; }
  // The agents' bodies, collision pairs and obstacles (geometry.hpp), resolved at the horizon.
  const Geometry& geometry() const { return geometry_; }

  // Objective values (num_objectives) and constraint values (num_constraints) at x.
  void evaluate(std::span<const double> x, std::span<double> objectives,
                std::span<double> constraints, Workspace& ws) const;
  // Gradients of the objectives (one row per objective) and the constraint Jacobian, as values
  // in the order of gradient_pattern() and jacobian_pattern(). Asked for again at the same x (bit
  // for bit) with the same workspace, they are copied, not recomputed; likewise the Hessians
  // below and the MCP's F and Jacobian.
  void first_derivatives(std::span<const double> x, std::span<double> gradient_values,
                         std::span<double> jacobian_values, Workspace& ws) const;
  const SparsePattern& gradient_pattern() const { return gradient_pattern_; }
  const SparsePattern& jacobian_pattern() const { return jacobian_pattern_; }

  // Lower triangle of the Hessian in x of  sum_k w_k f_k - sum_j y_j c_j.
  void weighted_hessian(std::span<const double> x, std::span<const double> objective_weights,
                        std::span<const double> multipliers, std::span<double> values,
                        Workspace& ws) const;
  // Lower triangle of the Hessian in x of agent i's Lagrangian
  //   L_i = f_{objective_of(i)} - sum over constraints j in L_i of y_j c_j.
  void lagrangian_hessian(int agent, std::span<const double> x, std::span<const double> multipliers,
                          std::span<double> values, Workspace& ws) const;
  const SparsePattern& hessian_pattern() const { return hessian_pattern_; }

  // The game's mixed complementarity problem (solvers/game_mcp.hpp) compiled: z = (x, y) with one
  // multiplier per constraint, F(z) = (grad_{x_i} L_i for each agent's variables, c(x)) with
  //   L_i = f_{objective_of(i)} - sum over constraints j in L_i of y_j c_j,
  // and its Jacobian, from one tape: the Jacobian at the z of the last mcp_function() call reuses
  // every subexpression F computed. One code path for team and general-sum games and for
  // constraints owned by one agent.
  size_t mcp_dimension() const { return num_variables() + num_constraints(); }
  void mcp_function(std::span<const double> z, std::span<double> F, Workspace& ws) const;
  // Values in the order of mcp_jacobian_pattern() (compressed columns, as Eigen stores them).
  void mcp_jacobian(std::span<const double> z, std::span<double> values, Workspace& ws) const;
  const ColumnPattern& mcp_jacobian_pattern() const { return mcp_pattern_; }
  const Tape& mcp_tape() const { return *mcp_; }

  // Every state at every stage (states() order): the trajectory that x produces.
  void state_trajectory(std::span<const double> x, std::span<double> values, Workspace& ws) const;

  // Constrained formulation: x's state variables set, stage by stage from the initial states, to
  // the dynamics of x's controls, each clamped into its bounds; one pass over the stages (a tape
  // of the unrolled dynamics). Nothing for the substituted formulation.
  void follow_dynamics(std::span<double> x, Workspace& ws) const;

 private:
  friend class Compiler;
  // The Hessian of the weighted Lagrangian at x, with the weights set in ws.weights.
  void hessian(std::span<const double> x, std::span<double> values, Workspace& ws) const;
  std::string name_;
  int horizon_ = 1;
  Formulation formulation_ = Formulation::Substituted;
  std::vector<std::string> agents_;
  std::vector<VariableInfo> variables_;
  std::vector<ConstraintInfo> constraints_;
  std::vector<StateInfo> states_;
  std::vector<std::pair<std::string, double>> parameters_;
  std::vector<std::vector<int>> agent_variables_;
  size_t num_objectives_ = 1;
  std::vector<double> team_weights_{1.0};
  std::set<std::string> nonsmooth_;
  CompileStats stats_;
  Geometry geometry_;
  SparsePattern gradient_pattern_, jacobian_pattern_, hessian_pattern_;
  ColumnPattern mcp_pattern_;
  // Shared so that copies of a CompiledGame are cheap; tapes are immutable after compile().
  // derivatives_: the gradients (group 1), the constraint Jacobian (2) and the Hessian (3)
  // sharing their subexpressions (group 0), so that a Hessian at the x of the first derivatives
  // computes only its own part (Tape::sharing).
  std::shared_ptr<const Tape> values_, derivatives_, states_tape_, mcp_, rollout_;
  std::vector<int> rollout_slots_;  // the state variable of each roll-out output
};

// Validates `game`, resolves every reference at every stage and compiles it. Throws InputError
// (with file, line and column when the game came from a file).
CompiledGame compile(const Game& game, const CompileOptions& options = {});

}  // namespace coordkit::problems
