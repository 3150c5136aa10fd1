#include "sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "cli.hpp"

namespace coordkit::app {

std::optional<SweepAxis> parse_axis(const std::string& name, const std::string& text) {
  const auto first = text.find(':');
  if (first == std::string::npos) return std::nullopt;
  const auto second = text.find(':', first + 1);
  const std::string usage = "--param " + name + "=" + text +
                            ": a sweep range is FROM:TO:POINTS (tau=0.4:0.62:30), with numbers "
                            "FROM and TO and an integer POINTS >= 1";
  if (second == std::string::npos || text.find(':', second + 1) != std::string::npos)
    throw UsageError(usage);
  auto number = [&](const std::string& s) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != '\0' || !std::isfinite(v)) throw UsageError(usage);
    return v;
  };
  SweepAxis a;
  a.name = name;
  a.from = number(text.substr(0, first));
  a.to = number(text.substr(first + 1, second - first - 1));
  const double n = number(text.substr(second + 1));
  if (n < 1 || n != std::floor(n) || n > 1e6) throw UsageError(usage);
  a.points = static_cast<int>(n);
  return a;
}

SweepGrid::SweepGrid(std::vector<SweepAxis> axes) : axes_(std::move(axes)) {
  double size = 1;
  for (const auto& a : axes_) size *= a.points;
  if (size > 1e6) throw UsageError("a sweep of more than 10^6 points");
  size_ = static_cast<int>(size);
}

std::vector<double> SweepGrid::values(int index) const {
  std::vector<double> v(axes_.size());
  for (size_t k = axes_.size(); k-- > 0;) {
    v[k] = axes_[k].value(index % axes_[k].points);
    index /= axes_[k].points;
  }
  return v;
}

int SweepGrid::neighbour(int index) const {
  if (index <= 0) return -1;
  const int row = axes_.empty() ? 1 : axes_.back().points;
  return index % row != 0 ? index - 1 : index - row;
}

std::string point_report(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "points/%04d/report.json", index);
  return name;
}

std::vector<int> interval_stages(const nlohmann::json& interval) {
  if (interval.contains("stages")) return interval.at("stages").get<std::vector<int>>();
  std::vector<int> stages;
  for (int t = interval.at("start").get<int>(); t <= interval.at("end").get<int>(); ++t)
    stages.push_back(t);
  return stages;
}

std::string interval_name(const std::vector<int>& stages) {
  bool contiguous = !stages.empty();
  for (size_t k = 1; k < stages.size(); ++k)
    contiguous = contiguous && stages[k] == stages[k - 1] + 1;
  if (contiguous)
    return std::to_string(stages.front()) +
           (stages.size() > 1 ? "-" + std::to_string(stages.back()) : "");
  std::string out;
  for (int t : stages) out += (out.empty() ? "" : ",") + std::to_string(t);
  return out;
}

nlohmann::ordered_json point_summary(const nlohmann::json& report, int index,
                                     const std::vector<SweepAxis>& axes, int leading) {
  using json = nlohmann::ordered_json;
  json parameters = json::object();
  const auto& given = report.at("problem").at("parameters");
  for (const auto& a : axes) parameters[a.name] = given.at(a.name).get<double>();
  std::map<std::string, int> by_class{{"coordinated", 0}, {"uncoordinated", 0}, {"rejected", 0}};
  for (const auto& s : report.at("solutions")) ++by_class[s.at("class").get<std::string>()];
  // Coordination pays when p* differs from the nominal q (with one fbar everywhere, p* = q).
  bool pays = false;
  for (const auto& I : report.at("intervals"))
    if (!I.at("excluded").get<bool>())
      pays = pays || std::abs(I.at("p").get<double>() - I.at("q").get<double>()) > 1e-9;
  // Intervals by p*, largest first (ties in report order).
  std::vector<const nlohmann::json*> intervals;
  for (const auto& I : report.at("intervals"))
    if (!I.at("excluded").get<bool>() && I.at("p").get<double>() > 1e-12) intervals.push_back(&I);
  std::stable_sort(intervals.begin(), intervals.end(), [](const auto* x, const auto* y) {
    return x->at("p").template get<double>() > y->at("p").template get<double>();
  });
  json top = json::array();
  for (size_t k = 0; k < intervals.size() && static_cast<int>(k) < leading; ++k) {
    const auto& I = *intervals[k];
    top.push_back({{"stages", interval_stages(I)}, {"p", I.at("p")}, {"fbar", I.at("fbar")}});
  }
  // Every interval with mass, by its stages ("4-5", "1,3" when not contiguous): the figures
  // follow the leading ones across the grid.
  json p = json::object();
  for (const auto* I : intervals) p[interval_name(interval_stages(*I))] = I->at("p");
  const auto& gt = report.at("completeness").at("good_turing");
  return {{"index", index},
          {"parameters", parameters},
          {"report", point_report(index)},
          {"solutions", report.at("solutions").size()},
          {"by_class", by_class},
          {"good_turing", gt},
          {"coordination_pays", pays},
          {"leading_intervals", top},
          {"p", p}};
}

}  // namespace coordkit::app
