#include "start_option.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli.hpp"
#include "coordkit/problems/input_error.hpp"
#include "report_reader.hpp"

namespace coordkit::app {

namespace {

// "name=value,name=v1:v2:...,..." into a point (the rest 0, clamped to the bounds later); a
// value list is the waypoints of a series (NamedPoint).
problems::NamedPoint parse_start(const std::string& text) {
  problems::NamedPoint p;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw UsageError("--start: expected name=value or name=v1:v2:..., got '" + item + "'");
    std::vector<double> values;
    std::stringstream list(item.substr(eq + 1));
    std::string number;
    while (std::getline(list, number, ':')) {
      char* end = nullptr;
      const double v = std::strtod(number.c_str(), &end);
      if (number.empty() || end != number.c_str() + number.size())
        throw UsageError("--start: expected name=value or name=v1:v2:..., got '" + item + "'");
      if (!std::isfinite(v)) throw UsageError("--start " + item + ": expected a finite number");
      values.push_back(v);
    }
    if (values.empty() || item.back() == ':')
      throw UsageError("--start: expected name=value or name=v1:v2:..., got '" + item + "'");
    const double first = values.front();
    p.add(item.substr(0, eq), first, values.size() > 1 ? values : std::vector<double>{},
          problems::SourceLocation::named("--start " + item.substr(0, eq)));
  }
  return p;
}

// An analysis report's solution k as series (variables by agent and name, multipliers by their
// constraint's label without the stage): for a problem of another horizon, each series is
// resampled onto this one's stages (continuation in T).
problems::NamedPoint series_of_report(const ReportReader& report, size_t k,
                                      const std::string& name) {
  using nlohmann::json;
  const std::string w = "solutions[" + std::to_string(k) + "]";
  const json& solution = report.at(report.document(), "solutions", "report")[k];
  problems::NamedPoint p;
  const json& vars = report.at(solution, "variables", w);
  if (!vars.is_object()) report.fail(w + ".variables", "is not a mapping");
  for (const auto& [agent, series] : vars.items()) {
    if (!series.is_object()) report.fail(w + ".variables." + agent, "is not a mapping");
    for (const auto& [var, values] : series.items()) {
      std::vector<double> v = values.get<std::vector<double>>();
      if (v.empty()) continue;
      const std::string label = agent + "." + var;
      const double first = v.front();
      p.add(label, first, std::move(v), problems::SourceLocation::named(name + " " + label));
    }
  }
  std::map<std::string, std::map<int, double>> multipliers;
  const json& ys = report.at(solution, "multipliers", w);
  if (!ys.is_object()) report.fail(w + ".multipliers", "is not a mapping");
  for (const auto& [label, value] : ys.items()) {
    const auto [base, stage] = problems::split_stage(label);
    if (base.empty())
      p.add("y." + label, value.get<double>(), {},
            problems::SourceLocation::named(name + " y." + label));
    else
      multipliers["y." + base][stage] = value.get<double>();
  }
  for (auto& [base, by_stage] : multipliers) {
    std::vector<double> v;
    for (const auto& [stage, value] : by_stage) v.push_back(value);
    const double first = v.front();
    p.add(base, first, std::move(v), problems::SourceLocation::named(name + " " + base));
  }
  return p;
}

GivenStart clamped(std::string name, const std::vector<double>& v, const solvers::Mcp& mcp,
                   const std::vector<std::string>& labels) {
  GivenStart s{std::move(name), Eigen::VectorXd(mcp.dimension()), {}};
  for (int i = 0; i < mcp.dimension(); ++i) {
    const double vi = v[static_cast<size_t>(i)];
    s.z(i) = std::clamp(vi, mcp.lower()(i), mcp.upper()(i));
    if (s.z(i) != vi) s.clamped.push_back(labels[static_cast<size_t>(i)]);
  }
  return s;
}

// Every solution of a previous report (or solution K with REPORT.json:K) as a start: a solve
// report (coordkit.mcp-report: values by component label) or an analysis report of the same game
// (variables and multipliers in problem order).
std::vector<GivenStart> report_starts_of(const std::string& mode,
                                         const std::vector<std::string>& labels,
                                         const solvers::Mcp& mcp, int horizon);

// A report of the wrong shape (a number where a list belongs) is bad input, not an internal
// error: nlohmann's type errors become InputErrors naming the report.
std::vector<GivenStart> report_starts(const std::string& mode,
                                      const std::vector<std::string>& labels,
                                      const solvers::Mcp& mcp, int horizon) {
  try {
    return report_starts_of(mode, labels, mcp, horizon);
  } catch (const nlohmann::json::exception& e) {
    const auto colon = mode.rfind(':');
    const std::string path =
        colon != std::string::npos && colon > mode.rfind(".json") ? mode.substr(0, colon) : mode;
    throw problems::InputError(path, 0, 0, "", std::string("malformed report: ") + e.what());
  }
}

std::vector<GivenStart> report_starts_of(const std::string& mode,
                                         const std::vector<std::string>& labels,
                                         const solvers::Mcp& mcp, int horizon) {
  std::string path = mode;
  long pick = -1;
  if (const auto colon = mode.rfind(':');
      colon != std::string::npos && colon > mode.rfind(".json")) {
    char* end = nullptr;
    pick = std::strtol(mode.c_str() + colon + 1, &end, 10);
    if (end == mode.c_str() + colon + 1 || *end != '\0' || pick < 0)
      throw UsageError("--start " + mode + ": expected REPORT.json or REPORT.json:K (K >= 0)");
    path = mode.substr(0, colon);
  }
  std::vector<GivenStart> out;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw problems::InputError(path, 0, 0, "", "cannot open the report");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw problems::InputError(path, 0, 0, "", std::string("not valid JSON: ") + e.what());
  }
  const bool mcp_report = j.is_object() && j.value("schema", "") == "coordkit.mcp-report";
  const std::vector<double> zeros(labels.size(), 0.0);
  size_t count = 0;
  std::optional<ReportReader> analysis;
  if (mcp_report) {
    if (!j.contains("solutions") || !j["solutions"].is_array())
      throw problems::InputError(path, 0, 0, "", "malformed report: no list 'solutions'");
    count = j["solutions"].size();
  } else {
    analysis.emplace(path);
    const auto& sols = analysis->at(analysis->document(), "solutions", "report");
    if (!sols.is_array()) analysis->fail("solutions", "is not a list");
    count = sols.size();
  }
  if (pick >= 0 && static_cast<size_t>(pick) >= count)
    throw UsageError("--start " + mode + ": the report has " + std::to_string(count) +
                     " solutions");
  for (size_t k = 0; k < count; ++k) {
    if (pick >= 0 && k != static_cast<size_t>(pick)) continue;
    const std::string name = path + ":" + std::to_string(k);
    std::vector<double> v;
    if (mcp_report) {
      problems::NamedPoint p;
      const auto& values = j["solutions"][k]["values"];
      if (!values.is_object())
        throw problems::InputError(path, 0, 0, "",
                                   "malformed report: solutions[" + std::to_string(k) + "].values");
      for (const auto& [label, value] : values.items()) {
        if (!value.is_number())
          throw problems::InputError(path, 0, 0, "",
                                     "malformed report: " + label + " is no number");
        p.add(label, value.get<double>(), {}, problems::SourceLocation::named(name + " " + label));
      }
      v = p.over(labels, zeros);
    } else {
      const auto& problem = analysis->at(analysis->document(), "problem", "report");
      const bool same_horizon = !problem.contains("horizon") ||
                                !problem["horizon"].is_number_integer() ||
                                problem["horizon"].get<long>() == horizon;
      if (same_horizon) {
        v = analysis->variables(k);
        const std::vector<double> y = analysis->multipliers(k);
        v.insert(v.end(), y.begin(), y.end());
      }
      if (!same_horizon || v.size() != labels.size())
        v = series_of_report(*analysis, k, name).over(labels, zeros);
    }
    out.push_back(clamped(name, v, mcp, labels));
  }
  return out;
}

}  // namespace

std::vector<GivenStart> given_starts(const std::string& mode, bool explicit_mode,
                                     const std::vector<problems::NamedPoint>& file_starts,
                                     const std::vector<std::string>& labels,
                                     const solvers::Mcp& mcp, const std::string& file,
                                     int horizon) {
  const std::vector<double> zeros(labels.size(), 0.0);
  if (mode == "none") return {};
  std::vector<GivenStart> out;
  if (mode == "standard") {
    if (file_starts.empty() && explicit_mode)
      throw UsageError(file + " has no start: or starts: (see --start)");
    for (const auto& p : file_starts)
      out.push_back(clamped(p.name, p.over(labels, zeros), mcp, labels));
    return out;
  }
  if (mode.size() > 5 &&
      (mode.rfind(".json") == mode.size() - 5 || mode.find(".json:") != std::string::npos))
    return report_starts(mode, labels, mcp, horizon);
  if (mode.find('=') != std::string::npos)
    return {clamped("command line", parse_start(mode).over(labels, zeros), mcp, labels)};
  std::string names;
  for (const auto& p : file_starts) {
    if (p.name == mode) return {clamped(p.name, p.over(labels, zeros), mcp, labels)};
    names += (names.empty() ? "" : ", ") + p.name;
  }
  throw UsageError("--start " + mode + ": " + file + " has no start of that name" +
                   (names.empty() ? std::string(" (it has none)") : " (it has: " + names + ")") +
                   "; expected standard, none, a start's name or NAME=V,...");
}

std::vector<Eigen::VectorXd> points_of(const std::vector<GivenStart>& starts) {
  std::vector<Eigen::VectorXd> z;
  for (const auto& s : starts) z.push_back(s.z);
  return z;
}

}  // namespace coordkit::app
