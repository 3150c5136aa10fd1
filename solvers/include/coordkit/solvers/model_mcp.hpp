#pragma once
// A `kind: mcp` problem (problems::CompiledMcpModel) as a solvers::Mcp, and its multistart:
// seeded starts, duplicates merged, optional deflation from the first starts.
#include <atomic>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "coordkit/problems/mcp_model.hpp"
#include "coordkit/solvers/cancelled.hpp"
#include "coordkit/solvers/mcp.hpp"
#include "coordkit/solvers/process_group.hpp"
#include "coordkit/solvers/semismooth_newton.hpp"

namespace coordkit::solvers {

class ModelMcp final : public Mcp {
 public:
  explicit ModelMcp(const problems::CompiledMcpModel& m);  // one instance per thread
  int dimension() const override { return static_cast<int>(m_.dimension()); }
  const Eigen::VectorXd& lower() const override { return lower_; }
  const Eigen::VectorXd& upper() const override { return upper_; }
  void evaluate(const Eigen::VectorXd& z, Eigen::VectorXd& F) const override;
  void jacobian(const Eigen::VectorXd& z, Eigen::SparseMatrix<double>& J) const override;
  Eigen::SparseMatrix<double> jacobian_pattern() const override { return pattern_; }
  std::vector<std::string> component_labels() const override { return m_.names(); }

 private:
  const problems::CompiledMcpModel& m_;
  Eigen::VectorXd lower_, upper_;
  Eigen::SparseMatrix<double> pattern_;
  std::vector<int> to_csc_;  // CSR entry k of the model's pattern -> CSC value index
  mutable problems::CompiledMcpModel::Workspace ws_;
  mutable std::vector<double> values_;
};

struct McpSearchSettings {
  int starts = 100;
  std::uint64_t seed = 1;
  double scale = 1.0;        // normal(0, scale) starts, clamped to the bounds
  int deflation_starts = 0;  // deflated searches from the first starts (0: none)
  double duplicate_tolerance = 1e-6;
  SemismoothNewtonSettings newton;
  std::vector<Eigen::VectorXd> given_starts;  // solved first (e.g. the standard start)
  // When set and true, the search throws Cancelled before its next start (Ctrl-C in Python).
  const std::atomic<bool>* cancel = nullptr;
  // The processes that share the random starts (process_group.hpp; nullptr: this one alone).
  const ProcessGroup* processes = nullptr;
};

struct McpSolution {
  Eigen::VectorXd z;
  int hits = 0;
  std::string origin;  // "given start", "multistart" or "deflation"
  SemismoothNewtonResult solve;
};

struct GivenStartOutcome {
  SemismoothNewtonResult solve;
  int solution = -1;  // index into McpSearch::solutions when solved
};

struct McpSearch {
  std::vector<GivenStartOutcome> given;  // per given start, in order
  std::vector<McpSolution> solutions;
  std::map<std::string, int> failures_by_status;
  int converged = 0, solves = 0;
};

// Any MCP (a kind: mcp model, a game's KKT system): the given starts, then seeded random starts
// normal(0, scale) clamped to the bounds, then deflation; duplicates merged.
McpSearch search_mcp(const Mcp& mcp, const McpSearchSettings& s);
McpSearch search_mcp(const problems::CompiledMcpModel& model, const McpSearchSettings& s);

}  // namespace coordkit::solvers
