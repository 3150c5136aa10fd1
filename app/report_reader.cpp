#include "report_reader.hpp"

#include <fstream>

#include "coordkit/problems/input_error.hpp"
#include "report.hpp"
#include "report_schema.hpp"

namespace coordkit::app {

using nlohmann::json;

ReportReader::ReportReader(std::string path) : path_(std::move(path)) {
  std::ifstream in(path_, std::ios::binary);
  if (!in) throw problems::InputError(path_, 0, 0, "", "cannot open the report");
  try {
    j_ = json::parse(in);
  } catch (const json::parse_error& e) {
    throw problems::InputError(
        path_, 0, 0, "", std::string("the report is not valid JSON (truncated?): ") + e.what());
  } catch (const json::out_of_range& e) {
    throw problems::InputError(path_, 0, 0, "",
                               std::string("a number beyond the range of a double: ") + e.what());
  }
  if (get<std::string>(j_, "schema", "report") != "coordkit.report")
    fail("schema", "not a coordkit report");
  const int version = get<int>(j_, "schema_version", "report");
  if (version != kReportSchemaVersion)
    fail("schema_version", "version " + std::to_string(version) + " is not supported (expected " +
                               std::to_string(kReportSchemaVersion) + ")");
  // Every field's type and range before any command reads one (docs/report.schema.json).
  if (const auto v = report_schema().first_violation(j_)) fail(v->path, v->message);
}

void ReportReader::fail(const std::string& where, const std::string& what) const {
  throw problems::InputError(path_, 0, 0, "", "malformed report: " + where + ": " + what);
}

const json& ReportReader::at(const json& j, const std::string& key,
                             const std::string& where) const {
  if (!j.is_object() || !j.contains(key)) fail(where, "missing field '" + key + "'");
  return j[key];
}

std::vector<double> ReportReader::variables(size_t k) const {
  const json& vars = at(at(j_, "problem", "report"), "variables", "problem");
  const std::string w = "solutions[" + std::to_string(k) + "]";
  const json& values = at(at(j_, "solutions", "report")[k], "variables", w);
  std::vector<double> x(vars.size());
  for (size_t v = 0; v < vars.size(); ++v) {
    const std::string where = "problem.variables[" + std::to_string(v) + "]";
    const auto agent = get<std::string>(vars[v], "agent", where),
               name = get<std::string>(vars[v], "name", where);
    const int stage = get<int>(vars[v], "stage", where);
    // Controls are listed from stage 1, state variables (constrained form) from stage 2.
    const int first = get<std::string>(vars[v], "kind", where) == "control" ? 1 : 2;
    if (!values.contains(agent) || !values[agent].contains(name) || !values[agent][name].is_array())
      fail(w + ".variables", "missing " + agent + "." + name);
    const json& series = values[agent][name];
    const size_t pos = static_cast<size_t>(stage - first);
    if (pos >= series.size() || !series[pos].is_number())
      fail(w + ".variables",
           "no value for " + agent + "." + name + "[" + std::to_string(stage) + "]");
    x[v] = series[pos].get<double>();
  }
  return x;
}

std::vector<double> ReportReader::multipliers(size_t k) const {
  const json& cons = at(at(j_, "problem", "report"), "constraints", "problem");
  const std::string w = "solutions[" + std::to_string(k) + "]";
  const json& values = at(at(j_, "solutions", "report")[k], "multipliers", w);
  std::vector<double> y(cons.size());
  for (size_t c = 0; c < cons.size(); ++c)
    y[c] = get<double>(values, get<std::string>(cons[c], "name", "problem.constraints"),
                       w + ".multipliers");
  return y;
}

}  // namespace coordkit::app
