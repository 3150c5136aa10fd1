#include "coordkit/solvers/game_mcp.hpp"

#include <algorithm>
#include <limits>
#include <map>

namespace coordkit::solvers {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

GameMcp::GameMcp(const problems::CompiledGame& game) : game_(game), ws_(game.make_workspace()) {
  n_ = static_cast<int>(game.num_variables());
  m_ = static_cast<int>(game.num_constraints());
  lower_.resize(n_ + m_);
  upper_.resize(n_ + m_);
  for (int i = 0; i < n_; ++i) {
    lower_(i) = game.variables()[static_cast<size_t>(i)].bounds.lower;
    upper_(i) = game.variables()[static_cast<size_t>(i)].bounds.upper;
  }
  for (int j = 0; j < m_; ++j) {
    const bool ineq =
        game.constraints()[static_cast<size_t>(j)].kind == problems::ConstraintKind::Inequality;
    lower_(n_ + j) = ineq ? 0.0 : -kInf;
    upper_(n_ + j) = kInf;
  }
  f_.resize(game.num_objectives());
  c_.resize(static_cast<size_t>(m_));
  grad_.resize(game.gradient_pattern().nnz());
  jac_.resize(game.jacobian_pattern().nnz());
  hess_.resize(game.hessian_pattern().nnz());
  x_.resize(static_cast<size_t>(n_));
  y_.resize(static_cast<size_t>(m_));
  ones_.assign(game.num_objectives(), 1.0);
  shared_ = build();
}

std::shared_ptr<const GameMcp::Shared> GameMcp::build() const {
  auto s = std::make_shared<Shared>();
  const auto& vars = game_.variables();
  auto owner = [&](int v) { return vars[static_cast<size_t>(v)].agent; };
  const auto& hp = game_.hessian_pattern();
  const auto& jp = game_.jacobian_pattern();

  // One Hessian evaluation (the team Lagrangian) serves every agent when all agents minimise
  // the same objective and no private constraint touches another agent's variables; otherwise
  // each agent's rows come from its own Lagrangian.
  bool one_evaluation = game_.is_team_game();
  for (int j = 0; j < m_ && one_evaluation; ++j) {
    const int o = game_.constraints()[static_cast<size_t>(j)].owner;
    if (o < 0) continue;
    for (int k = jp.row_start[static_cast<size_t>(j)]; k < jp.row_start[static_cast<size_t>(j) + 1];
         ++k)
      if (owner(jp.col[static_cast<size_t>(k)]) != o) one_evaluation = false;
  }
  if (one_evaluation) {
    s->hess_agent = {-1};
  } else {
    for (int i = 0; i < static_cast<int>(game_.num_agents()); ++i) s->hess_agent.push_back(i);
  }

  std::vector<Eigen::Triplet<double>> t;
  for (int r = 0; r < hp.rows; ++r)
    for (int k = hp.row_start[static_cast<size_t>(r)]; k < hp.row_start[static_cast<size_t>(r) + 1];
         ++k) {
      const int c = hp.col[static_cast<size_t>(k)];
      t.emplace_back(r, c, 0.0);
      t.emplace_back(c, r, 0.0);
    }
  for (int j = 0; j < m_; ++j)
    for (int k = jp.row_start[static_cast<size_t>(j)]; k < jp.row_start[static_cast<size_t>(j) + 1];
         ++k) {
      const int v = jp.col[static_cast<size_t>(k)];
      t.emplace_back(n_ + j, v, 0.0);
      if (game_.in_lagrangian(owner(v), j)) t.emplace_back(v, n_ + j, 0.0);
    }
  s->pattern.resize(n_ + m_, n_ + m_);
  s->pattern.setFromTriplets(t.begin(), t.end());
  s->pattern.makeCompressed();
  const auto& P = s->pattern;
  auto index_of = [&P](int r, int c) {
    const int* begin = P.innerIndexPtr() + P.outerIndexPtr()[c];
    const int* end = P.innerIndexPtr() + P.outerIndexPtr()[c + 1];
    return static_cast<int>(std::lower_bound(begin, end, r) - P.innerIndexPtr());
  };

  for (const int agent : s->hess_agent) {
    std::vector<int> target(2 * hp.nnz(), -1);
    for (int r = 0; r < hp.rows; ++r)
      for (int k = hp.row_start[static_cast<size_t>(r)];
           k < hp.row_start[static_cast<size_t>(r) + 1]; ++k) {
        const int c = hp.col[static_cast<size_t>(k)];
        if (agent < 0 || owner(r) == agent) target[2 * static_cast<size_t>(k)] = index_of(r, c);
        if (r != c && (agent < 0 || owner(c) == agent))
          target[2 * static_cast<size_t>(k) + 1] = index_of(c, r);
      }
    s->hess_target.push_back(std::move(target));
  }
  s->jac_to_row_block.assign(jp.nnz(), -1);
  s->jac_to_col_block.assign(jp.nnz(), -1);
  for (int j = 0; j < m_; ++j)
    for (int k = jp.row_start[static_cast<size_t>(j)]; k < jp.row_start[static_cast<size_t>(j) + 1];
         ++k) {
      const int v = jp.col[static_cast<size_t>(k)];
      s->jac_to_row_block[static_cast<size_t>(k)] = index_of(n_ + j, v);
      if (game_.in_lagrangian(owner(v), j))
        s->jac_to_col_block[static_cast<size_t>(k)] = index_of(v, n_ + j);
    }

  for (const auto& a : game_.agents()) s->condition_names.push_back("stationarity " + a);
  const int agents = static_cast<int>(game_.num_agents());
  bool has_ineq = false, has_eq = false;
  for (const auto& c : game_.constraints())
    (c.kind == problems::ConstraintKind::Inequality ? has_ineq : has_eq) = true;
  const int ineq_group = has_ineq ? agents : -1;
  const int eq_group = has_eq ? agents + (has_ineq ? 1 : 0) : -1;
  if (has_ineq)
    s->condition_names.push_back("inequality constraints (feasibility, complementarity)");
  if (has_eq) s->condition_names.push_back("equality constraints");
  for (int v = 0; v < n_; ++v) s->condition.push_back(owner(v));
  for (int j = 0; j < m_; ++j)
    s->condition.push_back(game_.constraints()[static_cast<size_t>(j)].kind ==
                                   problems::ConstraintKind::Inequality
                               ? ineq_group
                               : eq_group);
  return s;
}

void GameMcp::evaluate(const Eigen::VectorXd& z, Eigen::VectorXd& F) const {
  std::copy(z.data(), z.data() + n_, x_.begin());
  std::copy(z.data() + n_, z.data() + n_ + m_, y_.begin());
  game_.evaluate_with_first_derivatives(x_, f_, c_, grad_, jac_, ws_);
  x_first_ = x_;  // jacobian() at the same point reuses grad_ and jac_
  F.setZero(n_ + m_);
  const auto& vars = game_.variables();
  const auto& gp = game_.gradient_pattern();
  for (int k = 0; k < gp.rows; ++k)
    for (int e = gp.row_start[static_cast<size_t>(k)]; e < gp.row_start[static_cast<size_t>(k) + 1];
         ++e) {
      const int v = gp.col[static_cast<size_t>(e)];
      if (game_.objective_of(vars[static_cast<size_t>(v)].agent) == k)
        F(v) += grad_[static_cast<size_t>(e)];
    }
  const auto& jp = game_.jacobian_pattern();
  for (int j = 0; j < m_; ++j) {
    for (int e = jp.row_start[static_cast<size_t>(j)]; e < jp.row_start[static_cast<size_t>(j) + 1];
         ++e)
      if (shared_->jac_to_col_block[static_cast<size_t>(e)] >= 0)
        F(jp.col[static_cast<size_t>(e)]) -=
            y_[static_cast<size_t>(j)] * jac_[static_cast<size_t>(e)];
    F(n_ + j) = c_[static_cast<size_t>(j)];
  }
}

void GameMcp::jacobian(const Eigen::VectorXd& z, Eigen::SparseMatrix<double>& J) const {
  if (J.nonZeros() != shared_->pattern.nonZeros()) J = shared_->pattern;
  std::copy(z.data(), z.data() + n_, x_.begin());
  std::copy(z.data() + n_, z.data() + n_ + m_, y_.begin());
  double* values = J.valuePtr();
  std::fill(values, values + J.nonZeros(), 0.0);
  for (size_t e = 0; e < shared_->hess_agent.size(); ++e) {
    const int agent = shared_->hess_agent[e];
    if (agent < 0) {
      game_.weighted_hessian(x_, ones_, y_, hess_, ws_);
    } else {
      game_.lagrangian_hessian(agent, x_, y_, hess_, ws_);
    }
    const auto& target = shared_->hess_target[e];
    for (size_t k = 0; k < hess_.size(); ++k) {
      if (target[2 * k] >= 0) values[target[2 * k]] += hess_[k];
      if (target[2 * k + 1] >= 0) values[target[2 * k + 1]] += hess_[k];
    }
  }
  // Newton solvers ask for J at the point they last evaluated F at: jac_ is current then.
  if (x_ != x_first_) {
    game_.first_derivatives(x_, grad_, jac_, ws_);
    x_first_ = x_;
  }
  for (size_t k = 0; k < jac_.size(); ++k) {
    values[shared_->jac_to_row_block[k]] += jac_[k];
    if (shared_->jac_to_col_block[k] >= 0) values[shared_->jac_to_col_block[k]] -= jac_[k];
  }
}

std::vector<std::string> GameMcp::component_labels() const {
  auto name = [&](const std::string& label) {
    const bool strip =
        game_.horizon() == 1 && label.size() > 3 && label.compare(label.size() - 3, 3, "[1]") == 0;
    return strip ? label.substr(0, label.size() - 3) : label;
  };
  std::vector<std::string> labels;
  for (const auto& v : game_.variables()) labels.push_back(name(v.label));
  for (const auto& c : game_.constraints()) labels.push_back("y." + name(c.label));
  return labels;
}

}  // namespace coordkit::solvers
