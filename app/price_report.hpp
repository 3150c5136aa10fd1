#pragma once
// The report's `price_of_communication` sections (interval/price_of_communication.hpp) and the
// summary's line about them.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "coordkit/interval/price_of_communication.hpp"

namespace coordkit::app {

// `set_json(k)` names the k-th set of the caller's list (price.sets holds those indices).
nlohmann::ordered_json price_json(const interval::PriceOfCommunication& price,
                                  const std::function<nlohmann::ordered_json(int)>& set_json);
std::string price_summary(const interval::PriceOfCommunication& price, double cost_scale);

}  // namespace coordkit::app
