#include "coordkit/solvers/partial_game_mcp.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "coordkit/solvers/game_mcp.hpp"

namespace coordkit::solvers {

namespace {
using problems::ConstraintOrigin;
using problems::VariableInfo;

bool sorted_unique(const std::vector<int>& v) {
  return std::adjacent_find(v.begin(), v.end(), std::greater_equal<>()) == v.end();
}
bool contains(const std::vector<int>& sorted, int v) {
  return std::binary_search(sorted.begin(), sorted.end(), v);
}

// J's entries collected as (column, row) keys; the position of each key in the sorted set is its
// place in J's compressed-column values.
struct EntryIndex {
  std::vector<std::pair<int, int>> keys;
  int add(int row, int col) {
    keys.emplace_back(col, row);
    return static_cast<int>(keys.size()) - 1;
  }
};
}  // namespace

PartialGameMcp::PartialGameMcp(const problems::CompiledGame& game, std::vector<int> coalition,
                               std::vector<int> stages)
    : game_(game),
      coalition_(std::move(coalition)),
      stages_(std::move(stages)),
      ws_(game.make_workspace()) {
  if (!sorted_unique(coalition_) || !sorted_unique(stages_))
    throw std::invalid_argument("PartialGameMcp: coalition and stages must be sorted and unique");
  for (int i : coalition_)
    if (i < 0 || static_cast<size_t>(i) >= game.num_agents())
      throw std::invalid_argument("PartialGameMcp: no agent " + std::to_string(i));
  for (int t : stages_)
    if (t < 1 || t > game.horizon())
      throw std::invalid_argument("PartialGameMcp: no stage " + std::to_string(t));
  n_ = static_cast<int>(game.num_variables());
  m_ = static_cast<int>(game.num_constraints());
  shared_ = build();
  k_ = static_cast<int>(std::count_if(shared_->adjoint_of.begin(), shared_->adjoint_of.end(),
                                      [](int a) { return a >= 0; }));
  game_mcp_bounds(game, k_, lower_, upper_);
  game_values_.resize(game.mcp_jacobian_pattern().nnz());
  gradient_.resize(game.gradient_pattern().nnz());
  jac_.resize(game.jacobian_pattern().nnz());
  hess_.resize(game.hessian_pattern().nnz());
  mult_.resize(static_cast<size_t>(m_));
}

std::shared_ptr<const PartialGameMcp::Shared> PartialGameMcp::build() const {
  auto s = std::make_shared<Shared>();
  const auto& vars = game_.variables();
  const auto& cons = game_.constraints();
  const bool any = !coalition_.empty() && !stages_.empty();
  s->row_of.assign(static_cast<size_t>(n_), -1);
  s->adjoint_of.assign(static_cast<size_t>(m_), -1);
  s->in_lc.assign(static_cast<size_t>(m_), 0);
  s->weights.assign(game_.num_objectives(), 0.0);
  if (game_.is_team_game())
    s->weights[0] = 1.0;
  else
    for (int i : coalition_)
      s->weights[static_cast<size_t>(game_.objective_of(i))] =
          game_.team_weights()[static_cast<size_t>(game_.objective_of(i))];

  // The coalition's controls keep their rows; its members' states get adjoint rows after y.
  std::vector<int> states;
  for (int v = 0; v < n_ && any; ++v) {
    const auto& info = vars[static_cast<size_t>(v)];
    if (!contains(coalition_, info.agent)) continue;
    if (info.kind == VariableInfo::Kind::Control && contains(stages_, info.stage)) {
      s->row_of[static_cast<size_t>(v)] = v;
      s->coalition_vars.push_back(v);
    } else if (info.kind == VariableInfo::Kind::State) {
      states.push_back(v);
    }
  }
  int adjoints = 0;
  for (int j = 0; j < m_; ++j) {
    const auto& c = cons[static_cast<size_t>(j)];
    const bool member = c.shared() || contains(coalition_, c.owner);
    if (!member || !any) continue;
    s->coalition_cons.push_back(j);
    if (c.origin == ConstraintOrigin::Dynamics)
      s->adjoint_of[static_cast<size_t>(j)] = adjoints++;
    else
      s->in_lc[static_cast<size_t>(j)] = 1;
  }
  if (adjoints != static_cast<int>(states.size()))
    throw std::invalid_argument("PartialGameMcp: the coalition's " + std::to_string(states.size()) +
                                " states and " + std::to_string(adjoints) +
                                " dynamics constraints do not pair up");
  for (size_t k = 0; k < states.size(); ++k) {
    s->row_of[static_cast<size_t>(states[k])] = n_ + m_ + static_cast<int>(k);
    s->coalition_vars.push_back(states[k]);
  }
  std::sort(s->coalition_vars.begin(), s->coalition_vars.end());

  // J's entries: the game MCP's outside the coalition's control rows, then the coalition rows
  // from the Hessian of L_C (both triangles) and the constraint Jacobian.
  EntryIndex e;
  const auto& gp = game_.mcp_jacobian_pattern();
  for (int col = 0; col < gp.cols; ++col)
    for (int k = gp.col_start[static_cast<size_t>(col)];
         k < gp.col_start[static_cast<size_t>(col) + 1]; ++k) {
      const int row = gp.row[static_cast<size_t>(k)];
      const bool replaced = row < n_ && s->row_of[static_cast<size_t>(row)] == row;
      s->from_game.push_back(replaced ? -1 : e.add(row, col));
    }
  const auto& hp = game_.hessian_pattern();
  for (int r = 0; r < hp.rows; ++r)
    for (int k = hp.row_start[static_cast<size_t>(r)]; k < hp.row_start[static_cast<size_t>(r) + 1];
         ++k) {
      const int c = hp.col[static_cast<size_t>(k)];
      const int rr = s->row_of[static_cast<size_t>(r)], rc = s->row_of[static_cast<size_t>(c)];
      s->from_hessian_lower.push_back(rr >= 0 ? e.add(rr, c) : -1);
      s->from_hessian_upper.push_back(c != r && rc >= 0 ? e.add(rc, r) : -1);
    }
  const auto& jp = game_.jacobian_pattern();
  for (int j = 0; j < jp.rows; ++j)
    for (int k = jp.row_start[static_cast<size_t>(j)]; k < jp.row_start[static_cast<size_t>(j) + 1];
         ++k) {
      const int v = jp.col[static_cast<size_t>(k)];
      const int row = s->row_of[static_cast<size_t>(v)];
      const int a = s->adjoint_of[static_cast<size_t>(j)];
      const int col = a >= 0 ? n_ + m_ + a : s->in_lc[static_cast<size_t>(j)] ? n_ + j : -1;
      s->from_jacobian.push_back(row >= 0 && col >= 0 ? e.add(row, col) : -1);
    }
  // Sort the keys; map every source entry to its key's place among the unique keys.
  const int dim = n_ + m_ + adjoints;
  std::vector<int> order(e.keys.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return e.keys[static_cast<size_t>(a)] < e.keys[static_cast<size_t>(b)];
  });
  std::vector<int> place(e.keys.size());
  std::vector<Eigen::Triplet<double>> triplets;
  for (size_t i = 0; i < order.size(); ++i) {
    const auto& key = e.keys[static_cast<size_t>(order[i])];
    if (triplets.empty() || key != e.keys[static_cast<size_t>(order[i - 1])])
      triplets.emplace_back(key.second, key.first, 0.0);
    place[static_cast<size_t>(order[i])] = static_cast<int>(triplets.size()) - 1;
  }
  for (auto* list :
       {&s->from_game, &s->from_hessian_lower, &s->from_hessian_upper, &s->from_jacobian})
    for (int& p : *list)
      if (p >= 0) p = place[static_cast<size_t>(p)];
  s->pattern.resize(dim, dim);
  s->pattern.setFromTriplets(triplets.begin(), triplets.end());
  s->pattern.makeCompressed();

  // Conditions: each agent's stationarity, the coalition's (its controls and adjoint rows), the
  // constraints as in the game's MCP.
  for (const auto& a : game_.agents()) s->condition_names.push_back("stationarity " + a);
  const int coalition_group = static_cast<int>(s->condition_names.size());
  s->condition_names.push_back("stationarity coalition");
  bool has_ineq = false, has_eq = false;
  for (const auto& c : cons)
    (c.kind == problems::ConstraintKind::Inequality ? has_ineq : has_eq) = true;
  const int ineq_group = has_ineq ? coalition_group + 1 : -1;
  const int eq_group = has_eq ? coalition_group + 1 + (has_ineq ? 1 : 0) : -1;
  if (has_ineq)
    s->condition_names.push_back("inequality constraints (feasibility, complementarity)");
  if (has_eq) s->condition_names.push_back("equality constraints");
  for (int v = 0; v < n_; ++v)
    s->condition.push_back(s->row_of[static_cast<size_t>(v)] == v
                               ? coalition_group
                               : vars[static_cast<size_t>(v)].agent);
  for (const auto& c : cons)
    s->condition.push_back(c.kind == problems::ConstraintKind::Inequality ? ineq_group : eq_group);
  for (int k = 0; k < adjoints; ++k) s->condition.push_back(coalition_group);
  return s;
}

std::vector<double> PartialGameMcp::coalition_multipliers(const Eigen::VectorXd& z) const {
  std::vector<double> m(static_cast<size_t>(m_), 0.0);
  for (int j = 0; j < m_; ++j) {
    const int a = shared_->adjoint_of[static_cast<size_t>(j)];
    if (a >= 0)
      m[static_cast<size_t>(j)] = z(n_ + m_ + a);
    else if (shared_->in_lc[static_cast<size_t>(j)])
      m[static_cast<size_t>(j)] = z(n_ + j);
  }
  return m;
}

Eigen::VectorXd PartialGameMcp::from_game_point(const Eigen::VectorXd& xy) const {
  if (xy.size() != n_ + m_)
    throw std::invalid_argument("PartialGameMcp: a game point has " + std::to_string(n_ + m_) +
                                " components, got " + std::to_string(xy.size()));
  Eigen::VectorXd z(n_ + m_ + k_);
  z.head(n_ + m_) = xy;
  for (int j = 0; j < m_; ++j)
    if (const int a = shared_->adjoint_of[static_cast<size_t>(j)]; a >= 0)
      z(n_ + m_ + a) = xy(n_ + j);
  return z;
}

void PartialGameMcp::evaluate(const Eigen::VectorXd& z, Eigen::VectorXd& F) const {
  F.resize(n_ + m_ + k_);
  const std::span<const double> zz(z.data(), static_cast<size_t>(n_ + m_));
  game_.mcp_function(zz, std::span<double>(F.data(), static_cast<size_t>(n_ + m_)), ws_);
  const auto& rows = shared_->coalition_vars;
  if (rows.empty()) return;
  // grad_v L_C for the coalition's variables.
  const std::span<const double> x(z.data(), static_cast<size_t>(n_));
  game_.first_derivatives(x, gradient_, jac_, ws_);
  const auto& s = *shared_;
  for (int v : rows) F(s.row_of[static_cast<size_t>(v)]) = 0.0;
  const auto& gp = game_.gradient_pattern();
  for (int k = 0; k < gp.rows; ++k) {
    const double w = s.weights[static_cast<size_t>(k)];
    if (w == 0.0) continue;
    for (int e = gp.row_start[static_cast<size_t>(k)]; e < gp.row_start[static_cast<size_t>(k) + 1];
         ++e)
      if (const int r = s.row_of[static_cast<size_t>(gp.col[static_cast<size_t>(e)])]; r >= 0)
        F(r) += w * gradient_[static_cast<size_t>(e)];
  }
  const std::vector<double> m = coalition_multipliers(z);
  const auto& jp = game_.jacobian_pattern();
  for (int j = 0; j < jp.rows; ++j) {
    const double y = m[static_cast<size_t>(j)];
    if (y == 0.0) continue;
    for (int e = jp.row_start[static_cast<size_t>(j)]; e < jp.row_start[static_cast<size_t>(j) + 1];
         ++e)
      if (const int r = s.row_of[static_cast<size_t>(jp.col[static_cast<size_t>(e)])]; r >= 0)
        F(r) -= y * jac_[static_cast<size_t>(e)];
  }
}

void PartialGameMcp::jacobian(const Eigen::VectorXd& z, Eigen::SparseMatrix<double>& J) const {
  const auto& s = *shared_;
  if (J.nonZeros() != s.pattern.nonZeros() || !J.isCompressed()) J = s.pattern;
  double* values = J.valuePtr();
  std::fill(values, values + J.nonZeros(), 0.0);
  const std::span<const double> zz(z.data(), static_cast<size_t>(n_ + m_));
  game_.mcp_jacobian(zz, game_values_, ws_);
  for (size_t k = 0; k < game_values_.size(); ++k)
    if (const int p = s.from_game[k]; p >= 0) values[p] += game_values_[k];
  if (s.coalition_vars.empty()) return;
  const std::span<const double> x(z.data(), static_cast<size_t>(n_));
  const std::vector<double> m = coalition_multipliers(z);
  game_.weighted_hessian(x, s.weights, m, hess_, ws_);
  for (size_t k = 0; k < hess_.size(); ++k) {
    if (const int p = s.from_hessian_lower[k]; p >= 0) values[p] += hess_[k];
    if (const int p = s.from_hessian_upper[k]; p >= 0) values[p] += hess_[k];
  }
  game_.first_derivatives(x, gradient_, jac_, ws_);
  for (size_t k = 0; k < jac_.size(); ++k)
    if (const int p = s.from_jacobian[k]; p >= 0) values[p] -= jac_[k];
}

std::vector<std::string> PartialGameMcp::component_labels() const {
  std::vector<std::string> labels;
  for (const auto& v : game_.variables()) labels.push_back(v.label);
  for (const auto& c : game_.constraints()) labels.push_back("y." + c.label);
  for (int j = 0; j < m_; ++j)
    if (shared_->adjoint_of[static_cast<size_t>(j)] >= 0)
      labels.push_back("nu." + game_.constraints()[static_cast<size_t>(j)].label);
  return labels;
}

}  // namespace coordkit::solvers
