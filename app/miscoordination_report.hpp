#pragma once
// The report's `miscoordination` section (interval/miscoordination.hpp) and its summary line.
#include <nlohmann/json.hpp>
#include <string>

#include "coordkit/interval/analysis.hpp"

namespace coordkit::app {

nlohmann::ordered_json miscoordination_json(const problems::CompiledGame& game,
                                            const interval::Miscoordination& m);
std::string miscoordination_summary(const interval::Analysis& analysis);

}  // namespace coordkit::app
