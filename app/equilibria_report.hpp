#pragma once
// The report's `coordinated_equilibria` section (general-sum coordination,
// interval/coordinated_equilibria.hpp) and its lines in the summary.
#include <nlohmann/json.hpp>
#include <string>

#include "coordkit/interval/analysis.hpp"

namespace coordkit::app {

nlohmann::ordered_json equilibria_json(const problems::CompiledGame& game,
                                       const interval::Analysis& analysis);
std::string equilibria_summary(const interval::Analysis& analysis);

}  // namespace coordkit::app
