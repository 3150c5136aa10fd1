#pragma once
// A `kind: mcp` problem (problems::CompiledMcpModel) as a solvers::Mcp, and its multistart:
// seeded starts, duplicates merged, optional deflation from the first starts.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "coordkit/problems/mcp_model.hpp"
#include "coordkit/solvers/mcp.hpp"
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
};

struct McpSolution {
  Eigen::VectorXd z;
  int hits = 0;
  std::string origin;  // "multistart" or "deflation"
  SemismoothNewtonResult solve;
};

struct McpSearch {
  std::vector<McpSolution> solutions;
  std::map<std::string, int> failures_by_status;
  int converged = 0, solves = 0;
};

McpSearch search_mcp(const problems::CompiledMcpModel& model, const McpSearchSettings& s);

}  // namespace coordkit::solvers
