// The figures of a sweep summary: against one parameter, p* of the intervals that lead somewhere
// on the grid and the solution counts by class; over two parameters, heatmaps of the solution
// count and of the p* of the interval that leads most often.
#include <algorithm>
#include <cstdio>
#include <map>

#include "command_failure.hpp"
#include "figures.hpp"
#include "sweep.hpp"

namespace coordkit::app {

namespace {

using json = nlohmann::json;

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", v);
  return text;
}

// The x range of a one-parameter sweep: its own, not gnuplot's rounded one.
std::string range(const json& s) {
  const json& a = s.at("axes")[0];
  const double from = a.at("from"), to = a.at("to");
  return from < to ? "set xrange [" + number(from) + ":" + number(to) + "]\n" : "";
}

double p_of(const json& point, const std::string& interval) {
  const json& p = point.at("p");
  return p.contains(interval) ? p.at(interval).get<double>() : 0.0;
}

// The intervals that lead (largest p*) at some point, most often first, at most `count`.
std::vector<std::string> leaders(const json& points, size_t count) {
  std::map<std::string, int> times;
  std::vector<std::string> order;
  for (const json& point : points) {
    const json& top = point.at("leading_intervals");
    if (top.empty() || !point.at("coordination_pays").get<bool>()) continue;
    const std::string name = interval_name(top[0].at("stages").get<std::vector<int>>());
    if (times[name]++ == 0) order.push_back(name);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](const auto& a, const auto& b) { return times[a] > times[b]; });
  if (order.size() > count) order.resize(count);
  return order;
}

Figure one_axis_p(const json& s, const std::string& axis, const std::vector<std::string>& shown) {
  Figure f{"sweep_p", 900, 520, "", false};
  std::string data = "$p << EOD\n";
  for (const json& point : s.at("points")) {
    data += number(point.at("parameters").at(axis).get<double>());
    for (const auto& I : shown) data += " " + number(p_of(point, I));
    data += "\n";
  }
  data += "EOD\n";
  f.body = data + "set title " + gnuplot_text("p* of the leading intervals against " + axis) +
           "\nset xlabel " + gnuplot_text(axis) +
           "\nset ylabel 'p*'\nset key outside right\nset grid\nset yrange [0:*]\n" + range(s) +
           "plot ";
  for (size_t k = 0; k < shown.size(); ++k)
    f.body += (k ? ", " : "") + std::string("$p using 1:") + std::to_string(k + 2) +
              " with linespoints pt 7 ps 0.6 lw 2 title " + gnuplot_text("[" + shown[k] + "]");
  if (shown.empty()) f.body += "0 title 'no interval has mass'";
  f.body += "\n";
  return f;
}

Figure one_axis_counts(const json& s, const std::string& axis) {
  Figure f{"sweep_solutions", 900, 520, "", false};
  std::string data = "$n << EOD\n";
  for (const json& point : s.at("points")) {
    const json& c = point.at("by_class");
    data += number(point.at("parameters").at(axis).get<double>()) + " " +
            std::to_string(point.at("solutions").get<int>()) + " " +
            std::to_string(c.at("coordinated").get<int>()) + " " +
            std::to_string(c.at("uncoordinated").get<int>()) + " " +
            std::to_string(c.at("rejected").get<int>()) + "\n";
  }
  data += "EOD\n";
  f.body = data + "set title " + gnuplot_text("distinct solutions against " + axis) +
           "\nset xlabel " + gnuplot_text(axis) +
           "\nset ylabel 'solutions'\nset key outside right\nset grid\nset yrange [0:*]\n" +
           range(s) +
           "plot $n using 1:2 with linespoints pt 7 ps 0.6 lw 2 lc rgb 'black' title 'all', "
           "$n using 1:3 with linespoints pt 7 ps 0.6 lc rgb '#2ca02c' title 'coordinated', "
           "$n using 1:4 with linespoints pt 7 ps 0.6 lc rgb '#d62728' title 'uncoordinated', "
           "$n using 1:5 with linespoints pt 7 ps 0.6 lc rgb '#7f7f7f' title 'rejected'\n";
  return f;
}

// A heatmap over two axes of `value(point)`.
template <class Value>
Figure two_axes(const json& s, const std::string& name, const std::string& title,
                const Value& value) {
  const json& axes = s.at("axes");
  const std::string x = axes[1].at("name"), y = axes[0].at("name");
  Figure f{name, 800, 640, "", false};
  std::string data = "$m << EOD\n";
  for (const json& point : s.at("points"))
    data += number(point.at("parameters").at(x).get<double>()) + " " +
            number(point.at("parameters").at(y).get<double>()) + " " + number(value(point)) + "\n";
  data += "EOD\n";
  f.body = data + "set title " + gnuplot_text(title) + "\nset xlabel " + gnuplot_text(x) +
           "\nset ylabel " + gnuplot_text(y) +
           "\nset palette rgbformulae 33,13,10\nset view map\nset key off\n"
           "plot $m using 1:2:3 with points pt 5 ps 3 palette\n";
  return f;
}

}  // namespace

std::vector<std::string> plot_sweep(const nlohmann::json& summary, const std::string& dir) {
  const std::string gnuplot = find_on_path("gnuplot");
  if (gnuplot.empty())
    throw CommandFailure("gnuplot not found on PATH: install the Debian package gnuplot-nox");
  const json& axes = summary.at("axes");
  std::vector<Figure> figures;
  const auto shown = leaders(summary.at("points"), 6);
  if (axes.size() == 1) {
    const std::string axis = axes[0].at("name");
    figures.push_back(one_axis_p(summary, axis, shown));
    figures.push_back(one_axis_counts(summary, axis));
  } else if (axes.size() == 2) {
    figures.push_back(two_axes(summary, "sweep_solutions", "distinct solutions",
                               [](const json& p) { return p.at("solutions").get<double>(); }));
    if (!shown.empty())
      figures.push_back(two_axes(summary, "sweep_p", "p* of [" + shown[0] + "]",
                                 [&](const json& p) { return p_of(p, shown[0]); }));
  }
  return figures.empty() ? std::vector<std::string>{} : render_figures(figures, dir, gnuplot);
}

}  // namespace coordkit::app
