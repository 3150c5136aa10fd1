#include "price_report.hpp"

#include <cstdio>
#include <utility>

namespace coordkit::app {

using json = nlohmann::ordered_json;

json price_json(const interval::PriceOfCommunication& price,
                const std::function<json(int)>& set_json) {
  json sets = json::array();
  for (size_t k = 0; k < price.sets.size(); ++k) {
    json s = set_json(price.sets[k]);
    std::vector<double> p;
    for (const auto& at : price.p) p.push_back(at[k]);
    s["p"] = std::move(p);
    sets.push_back(std::move(s));
  }
  return {{"threshold", price.threshold},
          {"stops_paying_at",
           price.attainable_saving > 0 ? json(price.stops_paying_at) : json(nullptr)},
          {"nominal_cost", price.nominal_cost},
          {"attainable_saving", price.attainable_saving},
          {"scales", price.scales},
          {"saving", price.saving},
          {"share", price.share},
          {"sets", std::move(sets)}};
}

std::string price_summary(const interval::PriceOfCommunication& price, double cost_scale) {
  char line[256];
  if (price.attainable_saving <= 0) return {};
  std::snprintf(line, sizeof line,
                "  price of communication: coordinating saves at most %.6f of the nominal "
                "expected cost %.6f; the saving falls below %.0f %% of that when c is scaled by "
                "%.4g (cost_scale %.4g)\n",
                price.attainable_saving, price.nominal_cost, 100 * price.threshold,
                price.stops_paying_at, price.stops_paying_at * cost_scale);
  return line;
}

}  // namespace coordkit::app
