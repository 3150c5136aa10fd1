#include "start_option.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "cli.hpp"

namespace coordkit::app {

namespace {

// "name=value,name=value" into a point (the rest 0, clamped to the bounds later).
problems::NamedPoint parse_start(const std::string& text) {
  problems::NamedPoint p;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto eq = item.find('=');
    char* end = nullptr;
    const double v = eq == std::string::npos ? 0.0 : std::strtod(item.c_str() + eq + 1, &end);
    if (eq == std::string::npos || end == item.c_str() + eq + 1 || *end != '\0')
      throw UsageError("--start: expected name=value, got '" + item + "'");
    if (!std::isfinite(v)) throw UsageError("--start " + item + ": expected a finite number");
    p.names.push_back(item.substr(0, eq));
    p.values.push_back(v);
    p.where.push_back(problems::SourceLocation::named("--start " + item.substr(0, eq)));
  }
  return p;
}

Eigen::VectorXd clamped(const std::vector<double>& v, const solvers::Mcp& mcp) {
  Eigen::VectorXd z(mcp.dimension());
  for (int i = 0; i < mcp.dimension(); ++i)
    z(i) = std::clamp(v[static_cast<size_t>(i)], mcp.lower()(i), mcp.upper()(i));
  return z;
}

}  // namespace

std::vector<Eigen::VectorXd> given_starts(const std::string& mode, bool explicit_mode,
                                          const std::optional<problems::NamedPoint>& file_start,
                                          const std::vector<std::string>& labels,
                                          const solvers::Mcp& mcp, const std::string& file) {
  const std::vector<double> zeros(labels.size(), 0.0);
  if (mode == "none") return {};
  if (mode == "standard") {
    if (file_start) return {clamped(file_start->over(labels, zeros), mcp)};
    if (explicit_mode) throw UsageError(file + " has no start: (see --start)");
    return {};
  }
  return {clamped(parse_start(mode).over(labels, zeros), mcp)};
}

}  // namespace coordkit::app
