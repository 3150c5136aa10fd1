// coordkit plot REPORT.json --out DIR: the paper's figures, drawn from a report.
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "figures.hpp"

namespace coordkit::app {

int run_plot(const std::vector<std::string>& args) {
  po::options_description d("coordkit plot options");
  d.add_options()("report", po::value<std::string>()->required(),
                  "report.json written by coordkit analyze")(
      "out,o", po::value<std::string>(), "output directory (default: the report's directory)")(
      "mirrors", "also draw the mirror image of each solution")(
      "rejected", "also draw rejected solutions (as --solutions all)")(
      "solutions", po::value<std::string>(),
      "which solutions: non-rejected (default), all, or a list of ids (3,7,12)")(
      "animate", po::value<std::string>(),
      "an animated GIF robots_ID.gif of each listed solution (ids: 3 or 3,7)");
  po::variables_map vm;
  if (!parse_command_line(
          args, d, "report",
          "usage: coordkit plot REPORT.json [--out DIR] [--solutions all|non-rejected|IDS]\n"
          "                                  [--mirrors] [--animate IDS]\n"
          "Writes PNG and SVG figures (and the gnuplot scripts) with gnuplot:\n"
          "landscape, slice, hessians (two-variable games), trajectories (12 solutions a\n"
          "page: trajectories_2, ...), p_heatmap, fbar_heatmap (contiguous family), robots\n"
          "(agents with 2-D positions: obstacles, bodies, overlaps between samples; 6 a page)\n"
          "and robots_ID.gif for --animate. What is left out is said on stderr.",
          vm))
    return kOk;
  const std::string report = vm["report"].as<std::string>();
  const std::string dir = vm.count("out") ? vm["out"].as<std::string>()
                                          : std::filesystem::path(report).parent_path().string();
  PlotOptions o;
  o.mirrors = vm.count("mirrors") > 0;
  o.rejected = vm.count("rejected") > 0;
  auto ids = [](const std::string& option, const std::string& text) {
    std::vector<int> out;
    std::stringstream ss(text);
    for (std::string item; std::getline(ss, item, ',');) {
      char* end = nullptr;
      const long v = std::strtol(item.c_str(), &end, 10);
      if (item.empty() || *end != '\0' || v < 0 || v > 1000000000)
        throw UsageError(option + " expects solution ids (3 or 3,7,12), got '" + text + "'");
      out.push_back(static_cast<int>(v));
    }
    return out;
  };
  if (vm.count("solutions")) {
    const std::string v = vm["solutions"].as<std::string>();
    if (v == "all") {
      o.rejected = true;
    } else if (v != "non-rejected") {
      o.ids = ids("--solutions", v);
    }
  }
  if (vm.count("animate")) o.animate = ids("--animate", vm["animate"].as<std::string>());
  for (const auto& f : plot_report(report, dir.empty() ? "." : dir, o)) std::cout << f << '\n';
  return kOk;
}

}  // namespace coordkit::app
