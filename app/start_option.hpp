#pragma once
// --start for solve and analyze: `standard` (the file's `start:`), `none`, or NAME=V,... (the
// rest 0); the point over the MCP's components, clamped to their bounds.
#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

#include "coordkit/problems/game.hpp"
#include "coordkit/solvers/mcp.hpp"

namespace coordkit::app {

// The given starts for `mode`; `labels` are the MCP's component labels. `explicit_mode`: the
// user asked for this mode (then `standard` without a `start:` in `file` is a usage error).
std::vector<Eigen::VectorXd> given_starts(const std::string& mode, bool explicit_mode,
                                          const std::optional<problems::NamedPoint>& file_start,
                                          const std::vector<std::string>& labels,
                                          const solvers::Mcp& mcp, const std::string& file);

}  // namespace coordkit::app
