#pragma once
// The partially coordinated game of a coalition C (a set of agents) on a set of stages S, as an
// MCP: during the stages of S the coalition chooses its members' controls jointly, minimising
//   F_C = sum_{k in C} w_k f_k   (a team game: its one objective f),
// and every other variable stays with its agent, who minimises its own cost. Shared constraints
// keep one multiplier for every player (a variational equilibrium), and so do the private
// constraints of C's members, which the coalition must respect as well.
//
// z = (x, y, nu). The rows of x: grad_v L_C for the controls v of C at S, grad_v L_i (agent i's
// own Lagrangian, the game's MCP) for every other variable; the rows of y: c(x). In the
// constrained formulation the coalition steers its members' states through their dynamics, which
// it sees with its own adjoints nu (one per dynamics constraint of a member; free), paired with
// the rows grad_s L_C of the members' states s:
//   L_C = F_C - sum_{j shared or private to C, not dynamics} y_j c_j - sum_{dynamics j of C} nu_j
//   c_j.
// So both formulations give the same equilibria, as the total derivative of F_C through the
// dynamics is what either sees. With C all agents and S all stages this is the team problem's KKT
// system; with S empty it is the game's MCP. For a team game every S gives the game's own KKT
// system: its equilibria are the game's first-order points.
#include <memory>
#include <vector>

#include "coordkit/problems/compiled_game.hpp"
#include "coordkit/solvers/mcp.hpp"

namespace coordkit::solvers {

class PartialGameMcp final : public Mcp {
 public:
  // `coalition`: agent indices; `stages`: 1-based. Both sorted and unique; throws
  // std::invalid_argument otherwise. Keeps a reference to `game`. One instance per thread.
  PartialGameMcp(const problems::CompiledGame& game, std::vector<int> coalition,
                 std::vector<int> stages);

  int dimension() const override { return n_ + m_ + k_; }
  const Eigen::VectorXd& lower() const override { return lower_; }
  const Eigen::VectorXd& upper() const override { return upper_; }
  void evaluate(const Eigen::VectorXd& z, Eigen::VectorXd& F) const override;
  void jacobian(const Eigen::VectorXd& z, Eigen::SparseMatrix<double>& J) const override;
  Eigen::SparseMatrix<double> jacobian_pattern() const override { return shared_->pattern; }
  std::vector<std::string> condition_names() const override { return shared_->condition_names; }
  int condition_of(int i) const override { return shared_->condition[static_cast<size_t>(i)]; }
  std::vector<std::string> component_labels() const override;

  const problems::CompiledGame& game() const { return game_; }
  const std::vector<int>& coalition() const { return coalition_; }
  const std::vector<int>& stages() const { return stages_; }
  int num_variables() const { return n_; }
  int num_multipliers() const { return m_; }
  int num_adjoints() const { return k_; }
  // The coalition's variables, ascending: C's controls at S, and C's states when it has adjoints.
  const std::vector<int>& coalition_variables() const { return shared_->coalition_vars; }
  // The coalition's constraints (shared or private to a member), ascending.
  const std::vector<int>& coalition_constraints() const { return shared_->coalition_cons; }
  // The weights of the objectives in F_C (CompiledGame::weighted_hessian's).
  const std::vector<double>& objective_weights() const { return shared_->weights; }
  // The multipliers of L_C per constraint at z: y_j, nu for C's dynamics, 0 for constraints
  // outside L_C.
  std::vector<double> coalition_multipliers(const Eigen::VectorXd& z) const;
  // A game MCP point (x, y) as a start of this one: nu from y (the members' own costates).
  Eigen::VectorXd from_game_point(const Eigen::VectorXd& xy) const;

 private:
  struct Shared {
    Eigen::SparseMatrix<double> pattern;
    std::vector<std::string> condition_names;
    std::vector<int> condition;
    std::vector<int> coalition_vars, coalition_cons;
    std::vector<double> weights;
    std::vector<int> row_of;      // per variable: its coalition row, or -1
    std::vector<int> adjoint_of;  // per constraint: its adjoint's index in nu, or -1
    std::vector<char> in_lc;      // per constraint: in L_C with multiplier y
    // Where each source entry lands in J's values (-1: dropped).
    std::vector<int> from_game, from_hessian_lower, from_hessian_upper, from_jacobian;
  };
  std::shared_ptr<const Shared> build() const;

  const problems::CompiledGame& game_;
  std::vector<int> coalition_, stages_;
  int n_ = 0, m_ = 0, k_ = 0;
  Eigen::VectorXd lower_, upper_;
  std::shared_ptr<const Shared> shared_;
  mutable problems::CompiledGame::Workspace ws_;
  mutable std::vector<double> game_values_, gradient_, jac_, hess_, mult_;
};

}  // namespace coordkit::solvers
