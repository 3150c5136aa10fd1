#pragma once
// A compiled game as an MCP: the KKT system of all agents with shared multipliers for shared
// constraints (a variational equilibrium). z = (x, y) with one multiplier y_j per constraint:
//   F = ( grad_{x_i} L_i  for the variables of each agent i ,  c_j(x) for each constraint j )
//   L_i = f_{objective of i} - sum over j shared or private to i of y_j c_j,
// x within its variable bounds, y_j in [0, inf) for inequalities and free for equalities. For a
// team game without constraints this is exactly F = grad f. F and J come from the game's compiled
// MCP tape (CompiledGame::mcp_function), J at the last F's point at the cost of what F has not
// computed.
#include <memory>

#include "coordkit/problems/compiled_game.hpp"
#include "coordkit/solvers/mcp.hpp"

namespace coordkit::solvers {

// The bounds of a game's MCP z = (x, y): x within its variable bounds, y >= 0 for inequalities
// and free for equalities; `extra` free components after them (a partial game's adjoints).
void game_mcp_bounds(const problems::CompiledGame& game, int extra, Eigen::VectorXd& lower,
                     Eigen::VectorXd& upper);

class GameMcp final : public Mcp {
 public:
  // Keeps a reference to `game`, which must outlive this object. One instance per thread.
  explicit GameMcp(const problems::CompiledGame& game);

  int dimension() const override { return n_ + m_; }
  const Eigen::VectorXd& lower() const override { return lower_; }
  const Eigen::VectorXd& upper() const override { return upper_; }
  void evaluate(const Eigen::VectorXd& z, Eigen::VectorXd& F) const override;
  void jacobian(const Eigen::VectorXd& z, Eigen::SparseMatrix<double>& J) const override;
  Eigen::SparseMatrix<double> jacobian_pattern() const override { return shared_->pattern; }
  std::vector<std::string> condition_names() const override { return shared_->condition_names; }
  int condition_of(int i) const override { return shared_->condition[static_cast<size_t>(i)]; }
  // Variables by label ("a.u[3]"), multipliers as "y." + the constraint's label; with one stage
  // the "[1]" is left out ("p1.x", "y.capacity").
  std::vector<std::string> component_labels() const override;

  const problems::CompiledGame& game() const { return game_; }
  int num_variables() const { return n_; }
  int num_multipliers() const { return m_; }

 private:
  // What every copy for another thread can share.
  struct Shared {
    Eigen::SparseMatrix<double> pattern;  // of J, column-major: the tape writes its values
    std::vector<std::string> condition_names;
    std::vector<int> condition;
  };
  std::shared_ptr<const Shared> build() const;

  const problems::CompiledGame& game_;
  int n_ = 0, m_ = 0;
  Eigen::VectorXd lower_, upper_;
  std::shared_ptr<const Shared> shared_;
  mutable problems::CompiledGame::Workspace ws_;
};

}  // namespace coordkit::solvers
