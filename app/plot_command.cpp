// coordkit plot REPORT.json --out DIR: the paper's figures, drawn from a report.
#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "figures.hpp"

namespace coordkit::app {

int run_plot(const std::vector<std::string>& args) {
  po::options_description d("coordkit plot options");
  d.add_options()("report", po::value<std::string>()->required(),
                  "report.json written by coordkit analyze")(
      "out,o", po::value<std::string>(), "output directory (default: the report's directory)")(
      "mirrors", "also draw the mirror image of each solution")("rejected",
                                                                "also draw rejected solutions");
  po::variables_map vm;
  if (!parse_command_line(
          args, d, "report",
          "usage: coordkit plot REPORT.json [--out DIR] [--mirrors] [--rejected]\n"
          "Writes PNG and SVG figures (and the gnuplot scripts) with gnuplot:\n"
          "landscape, slice, hessians (two-variable games), trajectories, p_heatmap,\n"
          "fbar_heatmap (contiguous family), robots (agents with states px, py).",
          vm))
    return kOk;
  const std::string report = vm["report"].as<std::string>();
  const std::string dir = vm.count("out") ? vm["out"].as<std::string>()
                                          : std::filesystem::path(report).parent_path().string();
  PlotOptions o;
  o.mirrors = vm.count("mirrors") > 0;
  o.rejected = vm.count("rejected") > 0;
  for (const auto& f : plot_report(report, dir.empty() ? "." : dir, o)) std::cout << f << '\n';
  return kOk;
}

}  // namespace coordkit::app
