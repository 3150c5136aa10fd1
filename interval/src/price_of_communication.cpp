#include "coordkit/interval/price_of_communication.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "coordkit/interval/coordination.hpp"

namespace coordkit::interval {

PriceOfCommunication price_of_communication(const std::vector<double>& c,
                                            const std::vector<double>& q,
                                            const std::vector<double>& fbar, double threshold,
                                            double lo, double hi, int scales) {
  if (!(threshold > 0 && threshold < 1))
    throw std::invalid_argument("price of communication: the threshold must be in (0, 1)");
  if (!(lo > 0 && hi > lo) || scales < 2)
    throw std::invalid_argument("price of communication: scales need 0 < lo < hi, 2 or more");
  const double qsum = std::accumulate(q.begin(), q.end(), 0.0);
  if (c.empty() || !(qsum > 0) || q.size() != c.size() || fbar.size() != c.size())
    throw std::invalid_argument("price of communication: no set with members and nominal mass");
  PriceOfCommunication out;
  out.threshold = threshold;
  // The nominal distribution as the coordination problem sees it: p* as lambda -> infinity, the
  // point of the simplex nearest q in the c-weighted norm (fbar plays no part).
  const std::vector<double> zero(c.size(), 0.0);
  const std::vector<double> nominal = solve_coordination(c, q, zero).p;
  for (size_t k = 0; k < q.size(); ++k) out.nominal_cost += nominal[k] * fbar[k];
  out.attainable_saving = out.nominal_cost - *std::min_element(fbar.begin(), fbar.end());
  if (out.attainable_saving < 1e-14 * (1 + std::abs(out.nominal_cost))) out.attainable_saving = 0;
  auto at = [&](double lambda, std::vector<double>* p) {
    std::vector<double> cl(c.size());
    for (size_t k = 0; k < c.size(); ++k) cl[k] = lambda * c[k];
    const CoordinationSolution s = solve_coordination(cl, q, fbar);
    double expected = 0;
    for (size_t k = 0; k < c.size(); ++k) expected += s.p[k] * fbar[k];
    if (p) *p = s.p;
    return std::max(0.0, out.nominal_cost - expected);
  };
  for (int s = 0; s < scales; ++s) {
    const double lambda = lo * std::pow(hi / lo, static_cast<double>(s) / (scales - 1));
    std::vector<double> p;
    const double g = at(lambda, &p);
    out.scales.push_back(lambda);
    out.p.push_back(std::move(p));
    out.saving.push_back(g);
    out.share.push_back(out.attainable_saving > 0 ? g / out.attainable_saving : 0.0);
  }
  if (out.attainable_saving == 0) return out;
  // share(lambda) falls monotonically: bracket its crossing of the threshold, then bisect.
  auto share = [&](double lambda) { return at(lambda, nullptr) / out.attainable_saving; };
  double a = lo, b = hi;
  while (share(a) < threshold && a > 1e-300) a /= 1e3;
  while (share(b) > threshold && b < 1e300) b *= 1e3;
  for (int it = 0; it < 200 && b / a > 1 + 1e-9; ++it) {
    const double m = std::sqrt(a * b);
    (share(m) > threshold ? a : b) = m;
  }
  out.stops_paying_at = std::sqrt(a * b);
  return out;
}

}  // namespace coordkit::interval
