#include "coordkit/solvers/game_mcp.hpp"

#include <algorithm>
#include <limits>

namespace coordkit::solvers {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

void game_mcp_bounds(const problems::CompiledGame& game, int extra, Eigen::VectorXd& lower,
                     Eigen::VectorXd& upper) {
  const auto n = static_cast<Eigen::Index>(game.num_variables());
  const auto m = static_cast<Eigen::Index>(game.num_constraints());
  lower.resize(n + m + extra);
  upper.resize(n + m + extra);
  for (Eigen::Index i = 0; i < n; ++i) {
    lower(i) = game.variables()[static_cast<size_t>(i)].bounds.lower;
    upper(i) = game.variables()[static_cast<size_t>(i)].bounds.upper;
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    const bool ineq =
        game.constraints()[static_cast<size_t>(j)].kind == problems::ConstraintKind::Inequality;
    lower(n + j) = ineq ? 0.0 : -kInf;
    upper(n + j) = kInf;
  }
  lower.tail(extra).setConstant(-kInf);
  upper.tail(extra).setConstant(kInf);
}

GameMcp::GameMcp(const problems::CompiledGame& game) : game_(game), ws_(game.make_workspace()) {
  n_ = static_cast<int>(game.num_variables());
  m_ = static_cast<int>(game.num_constraints());
  game_mcp_bounds(game, 0, lower_, upper_);
  shared_ = build();
}

std::shared_ptr<const GameMcp::Shared> GameMcp::build() const {
  auto s = std::make_shared<Shared>();
  const auto& p = game_.mcp_jacobian_pattern();
  // The compiled pattern is already Eigen's compressed-column layout: J's value array is the
  // tape's output.
  s->pattern = Eigen::Map<const Eigen::SparseMatrix<double>>(
      p.rows, p.cols, static_cast<Eigen::Index>(p.nnz()), p.col_start.data(), p.row.data(),
      std::vector<double>(p.nnz(), 0.0).data());
  s->pattern.makeCompressed();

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
  for (const auto& v : game_.variables()) s->condition.push_back(v.agent);
  for (const auto& c : game_.constraints())
    s->condition.push_back(c.kind == problems::ConstraintKind::Inequality ? ineq_group : eq_group);
  return s;
}

void GameMcp::evaluate(const Eigen::VectorXd& z, Eigen::VectorXd& F) const {
  F.resize(n_ + m_);
  game_.mcp_function(std::span<const double>(z.data(), static_cast<size_t>(z.size())),
                     std::span<double>(F.data(), static_cast<size_t>(F.size())), ws_);
}

void GameMcp::jacobian(const Eigen::VectorXd& z, Eigen::SparseMatrix<double>& J) const {
  if (J.nonZeros() != shared_->pattern.nonZeros() || !J.isCompressed()) J = shared_->pattern;
  game_.mcp_jacobian(std::span<const double>(z.data(), static_cast<size_t>(z.size())),
                     std::span<double>(J.valuePtr(), static_cast<size_t>(J.nonZeros())), ws_);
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
