// libFuzzer target: a report read back as verify, plot and regress read it (the schema check,
// then the figures' reader with a gnuplot that does not exist). Any input is a report or an
// InputError naming the field (or, past validation, the missing gnuplot); nothing else may
// escape, crash or hang (scripts/fuzz.sh).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "command_failure.hpp"
#include "coordkit/problems/input_error.hpp"
#include "figures.hpp"
#include "report_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("coordkit_fuzz_report_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto path = (dir / "report.json").string();
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    const coordkit::app::ReportReader reader(path);
    coordkit::app::PlotOptions options;
    options.gnuplot = "/nonexistent/gnuplot";
    coordkit::app::plot_report(path, (dir / "figures").string(), options);
  } catch (const coordkit::problems::InputError&) {
  } catch (const coordkit::app::CommandFailure&) {
  }
  return 0;
}
