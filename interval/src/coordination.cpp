#include "coordkit/interval/coordination.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace coordkit::interval {

CoordinationSolution solve_coordination(const std::vector<double>& c, const std::vector<double>& q,
                                        const std::vector<double>& fbar) {
  const size_t k = c.size();
  if (k == 0 || q.size() != k || fbar.size() != k)
    throw std::invalid_argument("solve_coordination: c, q and fbar need the same nonzero size");
  for (size_t i = 0; i < k; ++i)
    if (!(c[i] > 0) || !std::isfinite(q[i]) || !std::isfinite(fbar[i]))
      throw std::invalid_argument("solve_coordination: c must be > 0 and q, fbar finite");
  // p_i > 0 exactly when nu > b_i = fbar_i - 2 c_i q_i.
  std::vector<size_t> order(k);
  std::iota(order.begin(), order.end(), 0);
  std::vector<double> b(k);
  for (size_t i = 0; i < k; ++i) b[i] = fbar[i] - 2 * c[i] * q[i];
  std::sort(order.begin(), order.end(), [&](size_t x, size_t y) { return b[x] < b[y]; });
  // With the active set A = first j breakpoints: sum_A q - fbar/(2c) + nu sum_A 1/(2c) = 1.
  double a0 = 0, a1 = 0, nu = 0;
  for (size_t j = 0; j < k; ++j) {
    const size_t i = order[j];
    a0 += q[i] - fbar[i] / (2 * c[i]);
    a1 += 1 / (2 * c[i]);
    nu = (1 - a0) / a1;
    if (j + 1 == k || nu <= b[order[j + 1]]) break;
  }
  CoordinationSolution s;
  s.multiplier = nu;
  s.p.resize(k);
  for (size_t i = 0; i < k; ++i) {
    s.p[i] = std::max(0.0, q[i] + (nu - fbar[i]) / (2 * c[i]));
    s.objective += c[i] * (s.p[i] - q[i]) * (s.p[i] - q[i]) + s.p[i] * fbar[i];
  }
  s.kkt_residual = coordination_kkt_residual(c, q, fbar, s.p, nu);
  return s;
}

double coordination_kkt_residual(const std::vector<double>& c, const std::vector<double>& q,
                                 const std::vector<double>& fbar, const std::vector<double>& p,
                                 double nu) {
  double r = std::abs(std::accumulate(p.begin(), p.end(), 0.0) - 1.0);
  for (size_t i = 0; i < p.size(); ++i) {
    // eta_i = 2 c_i (p_i - q_i) + fbar_i - nu is the multiplier of p_i >= 0: the natural
    // residual |min(p_i, eta_i)| is zero exactly when 0 <= p_i, 0 <= eta_i and p_i eta_i = 0.
    const double eta = 2 * c[i] * (p[i] - q[i]) + fbar[i] - nu;
    r = std::max(r, std::abs(std::min(p[i], eta)));
  }
  return r;
}

}  // namespace coordkit::interval
