#pragma once
// coordkit sweep: the analysis at every point of a parameter grid. The grid, what a finished
// point looks like on disk and the summary of one point, apart from the command that runs them
// (sweep_command.cpp) and the figures (sweep_figures.cpp).
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace coordkit::app {

// --param NAME=A:B:N: N values from A to B, evenly spaced (N = 1: A alone).
struct SweepAxis {
  std::string name;
  double from = 0, to = 0;
  int points = 1;
  double value(int i) const {
    return points == 1 ? from : from + (to - from) * static_cast<double>(i) / (points - 1);
  }
};

// Parses A:B:N; std::nullopt when `text` has no colon (a plain parameter override).
// Throws UsageError for a malformed range.
std::optional<SweepAxis> parse_axis(const std::string& name, const std::string& text);

// The grid in row-major order: the last axis varies fastest.
class SweepGrid {
 public:
  explicit SweepGrid(std::vector<SweepAxis> axes);
  const std::vector<SweepAxis>& axes() const { return axes_; }
  int size() const { return size_; }
  // The value of every axis at point `index`.
  std::vector<double> values(int index) const;
  // The point a warm start comes from: the previous one along the last axis, at the start of a
  // row the previous row's first; -1 for the first point.
  int neighbour(int index) const;

 private:
  std::vector<SweepAxis> axes_;
  int size_ = 1;
};

// Where point `index`'s report lives inside the sweep directory: points/0007/report.json.
std::string point_report(int index);

// An interval's stages in a report (start..end, or its stage list), and its short name: "4-5",
// or "1,3" when the stages are not contiguous.
std::vector<int> interval_stages(const nlohmann::json& interval);
std::string interval_name(const std::vector<int>& stages);

// One line of the summary, from a point's report: its parameters, solutions by class, the
// completeness estimate, whether coordination pays (p* differs from q), the intervals with the
// most mass p* (at most `leading`) and p* of every interval that has mass, by name.
nlohmann::ordered_json point_summary(const nlohmann::json& report, int index,
                                     const std::vector<SweepAxis>& axes, int leading = 3);

// The figures of a summary (gnuplot, through render_figures): p* of the leading intervals and
// the solution counts against the parameter, heatmaps over a two-parameter grid.
std::vector<std::string> plot_sweep(const nlohmann::json& summary, const std::string& dir);

}  // namespace coordkit::app
