#include "coordkit/solvers/model_mcp.hpp"

#include <algorithm>
#include <random>

#include "coordkit/solvers/exchange.hpp"

namespace coordkit::solvers {

ModelMcp::ModelMcp(const problems::CompiledMcpModel& m) : m_(m), ws_(m.make_workspace()) {
  const int n = static_cast<int>(m.dimension());
  lower_.resize(n);
  upper_.resize(n);
  for (int i = 0; i < n; ++i) {
    lower_(i) = m.bounds()[static_cast<size_t>(i)].lower;
    upper_(i) = m.bounds()[static_cast<size_t>(i)].upper;
  }
  const auto& p = m.jacobian_pattern();
  std::vector<Eigen::Triplet<double>> t;
  for (int r = 0; r < p.rows; ++r)
    for (int e = p.row_start[static_cast<size_t>(r)]; e < p.row_start[static_cast<size_t>(r) + 1];
         ++e)
      t.emplace_back(r, p.col[static_cast<size_t>(e)], 0.0);
  pattern_.resize(n, n);
  pattern_.setFromTriplets(t.begin(), t.end());
  pattern_.makeCompressed();
  for (int r = 0; r < p.rows; ++r)
    for (int e = p.row_start[static_cast<size_t>(r)]; e < p.row_start[static_cast<size_t>(r) + 1];
         ++e) {
      const int c = p.col[static_cast<size_t>(e)];
      const int* begin = pattern_.innerIndexPtr() + pattern_.outerIndexPtr()[c];
      const int* end = pattern_.innerIndexPtr() + pattern_.outerIndexPtr()[c + 1];
      to_csc_.push_back(
          static_cast<int>(std::lower_bound(begin, end, r) - pattern_.innerIndexPtr()));
    }
  values_.resize(p.nnz());
}

void ModelMcp::evaluate(const Eigen::VectorXd& z, Eigen::VectorXd& F) const {
  F.resize(z.size());
  m_.evaluate(std::span<const double>(z.data(), static_cast<size_t>(z.size())),
              std::span<double>(F.data(), static_cast<size_t>(F.size())), ws_);
}

void ModelMcp::jacobian(const Eigen::VectorXd& z, Eigen::SparseMatrix<double>& J) const {
  if (J.nonZeros() != pattern_.nonZeros()) J = pattern_;
  m_.jacobian(std::span<const double>(z.data(), static_cast<size_t>(z.size())), values_, ws_);
  for (size_t k = 0; k < values_.size(); ++k) J.valuePtr()[to_csc_[k]] = values_[k];
}

McpSearch search_mcp(const problems::CompiledMcpModel& model, const McpSearchSettings& s) {
  return search_mcp(ModelMcp(model), s);
}

McpSearch search_mcp(const Mcp& mcp, const McpSearchSettings& s) {
  McpSearch out;
  const int n = mcp.dimension();
  auto add = [&](SemismoothNewtonResult&& r, const char* origin) {
    for (auto& sol : out.solutions)
      if ((sol.z - r.z).lpNorm<Eigen::Infinity>() <=
          s.duplicate_tolerance * std::max(1.0, sol.z.lpNorm<Eigen::Infinity>()))
        return &sol;
    out.solutions.push_back({r.z, 0, origin, std::move(r)});
    return static_cast<McpSolution*>(nullptr);
  };
  auto start = [&](int i) {
    std::seed_seq seq{static_cast<std::uint32_t>(s.seed), static_cast<std::uint32_t>(s.seed >> 32),
                      static_cast<std::uint32_t>(i), 0x6d637073u};
    std::mt19937_64 rng(seq);
    std::normal_distribution<double> nd(0.0, s.scale);
    Eigen::VectorXd z(n);
    for (int k = 0; k < n; ++k) z(k) = std::clamp(nd(rng), mcp.lower()(k), mcp.upper()(k));
    return z;
  };
  // Set up once (pattern, maps, symbolic factorisation) for every start; each solve is as from a
  // new solver.
  RestartingSolver restarting(mcp, random_start_settings(s.newton));
  SemismoothNewtonSolver plain(mcp, s.newton);
  for (const Eigen::VectorXd& z0 : s.given_starts) {
    auto r = RestartingSolver(mcp, s.newton).solve(z0);
    out.solves += r.attempts;
    GivenStartOutcome g{r, -1};
    if (r.status != SolveStatus::Solved) ++out.failures_by_status[to_string(r.status)];
    if (r.status == SolveStatus::Solved) {
      ++out.converged;
      McpSolution* known = add(std::move(r), "given start");
      if (!known) known = &out.solutions.back();
      known->hits++;
      g.solution = static_cast<int>(known - out.solutions.data());
    }
    out.given.push_back(std::move(g));
  }
  auto cancelled = [&] { return s.cancel && s.cancel->load(); };
  // The random starts in chunks (the results held at once stay bounded): each process solves
  // its share of a chunk, then all merge every result in start order.
  constexpr int kChunk = 4096;
  for (int first = 0; first < s.starts; first += kChunk) {
    std::vector<SemismoothNewtonResult> results(
        static_cast<size_t>(std::min(kChunk, s.starts - first)));
    for (size_t i : my_share(s.processes, static_cast<size_t>(first), results.size())) {
      if (cancelled()) throw Cancelled();
      results[i] = restarting.solve(start(first + static_cast<int>(i)));
    }
    exchange(
        s.processes, static_cast<size_t>(first), results.size(),
        [&](ByteWriter& w, size_t i) { w.put(results[i]); },
        [&](ByteReader& r, size_t i) { results[i] = r.get_result(); });
    for (auto& r : results) {
      out.solves += r.attempts;
      if (r.status != SolveStatus::Solved) {
        ++out.failures_by_status[to_string(r.status)];
        continue;
      }
      ++out.converged;
      McpSolution* known = add(std::move(r), "multistart");
      (known ? known : &out.solutions.back())->hits++;
    }
  }
  Deflation d;
  for (int i = 0; i < s.deflation_starts; ++i) {
    if (cancelled()) throw Cancelled();
    for (int k = 0; k < 50; ++k) {
      d.roots.clear();
      for (const auto& sol : out.solutions) d.roots.push_back(sol.z);
      auto r = plain.solve(start(i), &d);
      ++out.solves;
      if (r.status != SolveStatus::Solved) break;
      auto polished = plain.solve(r.z);
      ++out.solves;
      if (polished.status != SolveStatus::Solved || add(std::move(polished), "deflation")) break;
    }
  }
  return out;
}

}  // namespace coordkit::solvers
