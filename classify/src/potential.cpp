#include "coordkit/classify/potential.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace coordkit::classify {

namespace {

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

PotentialTest potential_game_test(const problems::CompiledGame& g, int samples,
                                  std::uint64_t seed) {
  PotentialTest out;
  out.general_sum = !g.is_team_game();
  if (!out.general_sum) return out;
  const auto& vars = g.variables();
  const auto& p = g.hessian_pattern();
  const std::vector<double> none(g.num_constraints(), 0.0);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  auto ws = g.make_workspace();
  std::vector<std::vector<double>> h(g.num_agents(), std::vector<double>(p.nnz()));
  for (int k = 0; k < samples; ++k) {
    // A random point strictly inside the bounds (kinks of sqrt, log and powers sit on them).
    std::vector<double> x(vars.size());
    for (size_t v = 0; v < x.size(); ++v) {
      const auto& b = vars[v].bounds;
      double u = nd(rng);
      if (std::isfinite(b.lower) && std::isfinite(b.upper))
        u = b.lower + (b.upper - b.lower) * (0.1 + 0.8 / (1.0 + std::exp(-u)));
      else if (std::isfinite(b.lower))
        u = b.lower + 0.1 + std::abs(u);
      else if (std::isfinite(b.upper))
        u = b.upper - 0.1 - std::abs(u);
      x[v] = u;
    }
    for (size_t i = 0; i < g.num_agents(); ++i)
      g.lagrangian_hessian(static_cast<int>(i), x, none, h[i], ws);
    for (int r = 0; r < p.rows; ++r)
      for (int e = p.row_start[static_cast<size_t>(r)]; e < p.row_start[static_cast<size_t>(r) + 1];
           ++e) {
        const int c = p.col[static_cast<size_t>(e)];
        const auto i = static_cast<size_t>(vars[static_cast<size_t>(r)].agent),
                   j = static_cast<size_t>(vars[static_cast<size_t>(c)].agent);
        if (i == j) continue;
        const double a = g.team_weights()[i] * h[i][static_cast<size_t>(e)],
                     b = g.team_weights()[j] * h[j][static_cast<size_t>(e)];
        if (!std::isfinite(a) || !std::isfinite(b)) continue;
        const double d = std::abs(a - b) / std::max({1.0, std::abs(a), std::abs(b)});
        if (d <= out.asymmetry) continue;
        out.asymmetry = d;
        const std::string at = " / d " + vars[static_cast<size_t>(r)].label + " d " +
                               vars[static_cast<size_t>(c)].label;
        out.witness = "d2 f_" + g.agents()[i] + at + " = " + number(h[i][static_cast<size_t>(e)]) +
                      ", d2 f_" + g.agents()[j] + at + " = " + number(h[j][static_cast<size_t>(e)]);
      }
  }
  out.potential = out.asymmetry <= 1e-8;
  if (out.potential) out.witness.clear();
  return out;
}

}  // namespace coordkit::classify
