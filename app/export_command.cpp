// coordkit export REPORT.json --csv DIR: each solution of an analysis as a CSV table, one row per
// stage: t, the time where the problem has a parameter dt, every agent's states and controls and
// the multipliers of every constraint, by stage.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "cli.hpp"
#include "coordkit/problems/game.hpp"
#include "report_reader.hpp"

namespace coordkit::app {

namespace {

using nlohmann::json;

struct Table {
  std::vector<std::string> columns;
  std::map<std::string, std::map<int, double>> cells;  // column -> stage -> value
  void set(const std::string& column, int stage, double v) {
    if (!cells.count(column)) columns.push_back(column);
    cells[column][stage] = v;
  }
};

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A CSV field: quoted when it holds a comma, a quote or a space (constraint names do).
std::string field(const std::string& s) {
  if (s.find_first_of(",\" ") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string csv_of(const ReportReader& r, const json& solution, int horizon,
                   std::optional<double> dt) {
  Table t;
  const std::string w = "solutions";
  // States over 1..T+1 from `states`, then every control over 1..T from `variables` (the
  // constrained form's state variables are the states again).
  for (const auto& [agent, series] : r.at(solution, "states", w).items())
    for (const auto& [name, values] : series.items())
      for (size_t k = 0; k < values.size(); ++k)
        t.set(agent + "." + name, static_cast<int>(k) + 1, values[k].get<double>());
  const json& vars = r.at(r.at(r.document(), "problem", "report"), "variables", "problem");
  std::map<std::string, size_t> next;  // per label without stage: the next value's index
  for (const json& v : vars) {
    if (r.get<std::string>(v, "kind", "problem.variables") != "control") continue;
    const std::string agent = r.get<std::string>(v, "agent", "problem.variables");
    const std::string name = r.get<std::string>(v, "name", "problem.variables");
    const json& values = r.at(r.at(r.at(solution, "variables", w), agent, w), name, w);
    const size_t k = next[agent + "." + name]++;
    if (k >= values.size()) r.fail(w + ".variables", "fewer values than problem.variables says");
    t.set(agent + "." + name, r.get<int>(v, "stage", "problem.variables"), values[k].get<double>());
  }
  for (const auto& [label, value] : r.at(solution, "multipliers", w).items()) {
    const auto [base, stage] = problems::split_stage(label);
    t.set("y." + (base.empty() ? label : base), base.empty() ? 1 : stage, value.get<double>());
  }
  std::ostringstream os;
  os << 't' << (dt ? ",time" : "");
  for (const auto& c : t.columns) os << ',' << field(c);
  os << '\n';
  for (int s = 1; s <= horizon + 1; ++s) {
    os << s;
    if (dt) os << ',' << number((s - 1) * *dt);
    for (const auto& c : t.columns) {
      os << ',';
      const auto& col = t.cells[c];
      if (const auto it = col.find(s); it != col.end()) os << number(it->second);
    }
    os << '\n';
  }
  return os.str();
}

}  // namespace

int run_export(const std::vector<std::string>& args) {
  po::options_description d("coordkit export options");
  d.add_options()("report", po::value<std::string>()->required(), "an analysis report.json")(
      "csv", po::value<std::string>()->required(),
      "directory: one file solution_ID.csv per solution (created if needed)");
  po::variables_map vm;
  if (!parse_command_line(args, d, "report",
                          "usage: coordkit export REPORT.json --csv DIR\n"
                          "Writes each solution as DIR/solution_ID.csv: one row per stage t, the\n"
                          "time (t - 1) dt where the problem has a parameter dt, every state and\n"
                          "control (agent.name) and every constraint's multiplier (y.NAME).",
                          vm))
    return kOk;
  const ReportReader r(vm["report"].as<std::string>());
  const json& p = r.at(r.document(), "problem", "report");
  const int horizon = r.get<int>(p, "horizon", "problem");
  std::optional<double> dt;
  const auto params = r.get<std::map<std::string, double>>(p, "parameters", "problem");
  if (const auto it = params.find("dt"); it != params.end()) dt = it->second;
  const std::string dir = vm["csv"].as<std::string>();
  ensure_directory(dir);
  // Every table is made before any is written: a bad report leaves nothing behind.
  std::vector<std::pair<std::string, std::string>> files;
  for (const json& s : r.at(r.document(), "solutions", "report"))
    files.emplace_back((std::filesystem::path(dir) /
                        ("solution_" + std::to_string(r.get<int>(s, "id", "solutions")) + ".csv"))
                           .string(),
                       csv_of(r, s, horizon, dt));
  for (const auto& [path, text] : files) write_output(path, text);
  std::cout << files.size() << " solution" << (files.size() == 1 ? "" : "s") << " written to "
            << dir << '\n';
  return kOk;
}

}  // namespace coordkit::app
