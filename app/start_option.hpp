#pragma once
// --start for solve and analyze: `standard` (every start of the file's `start:` / `starts:`),
// `none`, the name of one of the file's starts, NAME=V,... (the rest 0; V may be V1:V2:... for
// the waypoints of a series), or the solutions of a
// previous report of the same problem (REPORT.json, or REPORT.json:K for solution K: a warm
// start); each point over the MCP's components, clamped to their bounds (the clamped components
// are named).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "coordkit/problems/game.hpp"
#include "coordkit/solvers/mcp.hpp"

namespace coordkit::app {

struct GivenStart {
  std::string name;                  // the file's name for it, or "command line"
  Eigen::VectorXd z;                 // over the MCP's components, within the bounds
  std::vector<std::string> clamped;  // components that were outside their bounds
};

// The given starts for `mode`; `labels` are the MCP's component labels. `explicit_mode`: the
// user asked for this mode (then `standard` without a start in `file` is a usage error). An
// analysis report of another `horizon` (or another size) is resampled series by series onto
// this problem's stages (NamedPoint's series): continuation in T.
std::vector<GivenStart> given_starts(const std::string& mode, bool explicit_mode,
                                     const std::vector<problems::NamedPoint>& file_starts,
                                     const std::vector<std::string>& labels,
                                     const solvers::Mcp& mcp, const std::string& file,
                                     int horizon = 1);

// The points alone, in order.
std::vector<Eigen::VectorXd> points_of(const std::vector<GivenStart>& starts);

}  // namespace coordkit::app
