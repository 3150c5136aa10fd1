#pragma once
// Figures drawn from a report with gnuplot (pngcairo and svg terminals). The plotter reads the
// report only and never evaluates the model: whatever a figure needs is in the report.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace coordkit::app {

struct PlotOptions {
  bool mirrors = false;      // also draw the mirror image of each solution
  bool rejected = false;     // also draw rejected solutions
  std::vector<int> ids;      // draw these solutions only (empty: every one the flags allow)
  std::vector<int> animate;  // an animated GIF robots_ID.gif of each of these solutions
  std::string gnuplot = "gnuplot";
};

// Validates the whole report first (a malformed one is an InputError and nothing is written),
// renders into a temporary directory and moves the figures into `dir` only when every one
// rendered. Returns the files written. Throws CommandFailure when gnuplot is missing or fails.
std::vector<std::string> plot_report(const std::string& report_path, const std::string& dir,
                                     const PlotOptions& options = {});

// One figure as gnuplot draws it.
struct Figure {
  std::string name;  // the file name without extension
  int width = 800, height = 600;
  std::string body;       // gnuplot commands after the terminal is set
  bool animated = false;  // an animated GIF (each plot a frame) instead of PNG and SVG
};

// A heatmap over the contiguous intervals [start, end] (x: start, y: length) of `value`;
// excluded cells grey. `probability`: an orange scale from 0 with labels on nonzero cells.
struct HeatCell {
  int start = 1, end = 1;
  bool excluded = false;
  double value = 0.0;
};
Figure interval_heatmap(const std::string& file_name, const std::string& title, int horizon,
                        const std::vector<HeatCell>& cells, bool probability);

// The figures of the sections beyond the paper, read from a report's JSON: the price of
// communication, the cost of miscoordination, and p* of the partially coordinated games per
// coalition (beyond_figures.cpp).
class ReportReader;
std::vector<Figure> beyond_figures(const ReportReader& report);

// Renders every figure (PNG and SVG) into a temporary directory and moves them into `dir` only
// when all rendered; `gnuplot` is the executable's path. Returns the files written.
std::vector<std::string> render_figures(const std::vector<Figure>& figures, const std::string& dir,
                                        const std::string& gnuplot);

// `s` as a quoted gnuplot string, its enhanced-text characters (_ ^ { } @ & ~) escaped.
std::string gnuplot_text(std::string s);

// Where the gnuplot executable is on PATH; empty when it is not.
std::string find_on_path(const std::string& program);

}  // namespace coordkit::app
