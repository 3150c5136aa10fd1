// coordkit: the command line. Thin: parses arguments, calls the libraries, writes JSON and maps
// every error to a documented exit code in one place.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "cli.hpp"
#include "command_failure.hpp"
#include "coordkit/problems/input_error.hpp"
#include "mpi_process_group.hpp"

namespace {
const char* kMainUsage =
    "usage: coordkit <command> [options]\n"
    "\n"
    "commands:\n"
    "  check FILE               load, validate and compile a problem file; print its structure\n"
    "  eval FILE --at POINT     objectives, gradients, constraints and Hessian at a point (JSON)\n"
    "  analyze FILE             first-order solutions, their classification, the intervals on\n"
    "                           which each is coordinated and the coordination problem (JSON)\n"
    "  plot REPORT.json         the paper's figures from a report (PNG and SVG, gnuplot)\n"
    "  verify REPORT.json       recompute every residual and verdict of a stored report\n"
    "  regress REPORT EXPECTED  compare an analysis with a stored expected outcome\n"
    "  solve FILE               a complementarity problem (kind: mcp, or a game's KKT\n"
    "                           system) from its standard start and random starts (JSON)\n"
    "  export REPORT.json       each solution as a CSV table (--csv DIR)\n"
    "  sweep FILE --param N=A:B:K  the analysis at every point of a parameter grid, a\n"
    "                           summary and its figures (resumable; shared under mpirun)\n"
    "\n"
    "`coordkit <command> --help` describes a command's options; `coordkit --version`.\n"
    "exit codes: 0 success, 1 bad input (problem, point or report file), 2 bad command line,\n"
    "            3 a computation or check failed, 4 internal error";
}

namespace {
// Classification allocates and frees many dense matrices of a few hundred kB. glibc maps each above
// its mmap threshold and unmaps it on free, and the page faults of that churn took half of
// `analyze` on the robot problems (three_robots: 0.83-1.06 s against 0.49-0.59 s with the memory
// kept in the heap). A CLI run is short-lived: keep freed memory for reuse.
void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  mallopt(M_TOP_PAD, 64 << 20);
#endif
}
}  // namespace

namespace {
// Under mpirun every process runs the command; only rank 0 prints and writes.
std::unique_ptr<coordkit::app::MpiProcessGroup> join_processes() {
  using namespace coordkit::app;
  auto group = MpiProcessGroup::from_environment();
  set_process_group(group.get());
  if (!is_writer()) {
    disable_writes();
    std::cout.setstate(std::ios::failbit);
    if (!std::freopen("/dev/null", "w", stdout)) std::cout.setstate(std::ios::badbit);
  }
  return group;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace coordkit::app;
  keep_freed_memory();
  std::unique_ptr<MpiProcessGroup> group;
  try {
    group = join_processes();
  } catch (const std::exception& e) {  // MPI's module or MPI_Init under a launcher
    std::cerr << "coordkit: " << e.what() << '\n';
    return kFailure;
  }
  // Prints an error and returns its exit code. Under mpirun an error that only some processes
  // meet (a write that fails on rank 0, say) would leave the others waiting in an exchange
  // forever, so any error ends the whole job. Rank 0 prints at once; another rank waits a second
  // first, so that an error every rank meets is printed once, by rank 0, before the job ends.
  auto fail = [&](int code, const std::string& message) {
    const bool shared = group && group->size() > 1;
    if (shared && !is_writer()) std::this_thread::sleep_for(std::chrono::seconds(1));
    std::cerr << (shared && !is_writer() ? "[rank " + std::to_string(group->rank()) + "] " : "")
              << message << '\n';
    if (shared) {
      std::cerr.flush();
      group->abort(code);
    }
    return code;
  };
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::cout << kMainUsage << '\n';
    return args.empty() ? kUsage : kOk;
  }
  if (args[0] == "--version" || args[0] == "-V" || args[0] == "version") {
    std::cout << "coordkit " << COORDKIT_VERSION << '\n';
    return kOk;
  }
  const std::string command = args[0];
  args.erase(args.begin());
  try {
    if (command == "check") return run_check(args);
    if (command == "eval") return run_eval(args);
    if (command == "analyze") return run_analyze(args);
    if (command == "plot") return run_plot(args);
    if (command == "verify") return run_verify(args);
    if (command == "regress") return run_regress(args);
    if (command == "solve") return run_solve(args);
    if (command == "export") return run_export(args);
    if (command == "sweep") return run_sweep(args);
    std::cerr << "coordkit: unknown command '" << command << "'\n\n" << kMainUsage << '\n';
    return kUsage;
  } catch (const UsageError& e) {
    return fail(kUsage, "coordkit " + command + ": " + e.what());
  } catch (const CommandFailure& e) {
    return fail(kFailure, "coordkit " + command + ": " + e.what());
  } catch (const coordkit::problems::InputError& e) {
    // Without a file the bad item came from the command line (--param, --start, an empty file
    // name): a usage error.
    if (e.file().empty()) {
      std::string what = e.what();
      if (what.rfind("error: ", 0) == 0) what.erase(0, 7);
      return fail(kUsage, "coordkit " + command + ": " + what);
    }
    return fail(kBadInput, e.what());
  } catch (const std::exception& e) {
    return fail(kInternal, "coordkit " + command + ": internal error: " + e.what());
  }
}
