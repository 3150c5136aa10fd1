#pragma once
// The price of communication: the coordination problem's answer as the cost of communication is
// scaled, c -> lambda c. SOL_S, fbar and q do not depend on c, so one analysis gives the whole
// curve exactly.
//
// What coordinating buys at scale lambda: the expected solution cost it saves,
//   G(lambda) = sum p_inf fbar - sum p*(lambda) fbar,
// against p_inf = p* as lambda -> infinity (the point of the simplex nearest q in the c-weighted
// norm: q itself when every set has members). G falls monotonically from the attainable saving
// sum p_inf fbar - min fbar (lambda -> 0: all mass on the best set) to 0 (for lambda1 < lambda2
// optimality at each gives (lambda1 - lambda2)(D1 - D2) <= 0 for the deviation cost D, so
// sum p* fbar cannot fall as lambda grows). Coordinating stops paying where the share G / (the
// attainable saving) falls below a threshold (1 % by default); it never pays when every fbar is
// the same.
#include <vector>

namespace coordkit::interval {

struct PriceOfCommunication {
  std::vector<int> sets;  // the caller's indices of the sets (with members) the curve is over
  double threshold = 0.01;
  std::vector<double> scales;          // lambda, ascending (log-spaced)
  std::vector<std::vector<double>> p;  // p[s][k]: p*_k at scales[s]
  std::vector<double> saving, share;   // G and G / attainable, per scale
  double nominal_cost = 0.0;           // sum p_inf fbar
  double attainable_saving = 0.0;      // sum p_inf fbar - min fbar
  // The lambda at which the share falls to the threshold (bisection in log lambda to a relative
  // 1e-9); 0 when coordination never pays (attainable saving 0).
  double stops_paying_at = 0.0;
};

// Over the sets with members: their base costs c (> 0), nominal q (>= 0, not all 0) and fbar;
// `scales` lambdas from lo to hi, log-spaced. Throws std::invalid_argument for bad input.
PriceOfCommunication price_of_communication(const std::vector<double>& c,
                                            const std::vector<double>& q,
                                            const std::vector<double>& fbar,
                                            double threshold = 0.01, double lo = 1e-3,
                                            double hi = 1e3, int scales = 31);

}  // namespace coordkit::interval
