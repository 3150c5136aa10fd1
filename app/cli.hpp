#pragma once
// Shared pieces of the coordkit command line: exit codes, common options, atomic output.
#include <boost/program_options.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "coordkit/problems/compiled_game.hpp"
#include "coordkit/problems/loader.hpp"

namespace coordkit::app {

// Documented exit codes (README, `coordkit --help`).
enum ExitCode : int {
  kOk = 0,
  kBadInput = 1,  // a problem file, point file or report that cannot be used
  kUsage = 2,     // bad command line
  kFailure = 3,   // the computation ran and failed (e.g. a check did not hold)
  kInternal = 4,  // a bug: please report it
};

// A usage error: printed with the command's help, exit code kUsage.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

namespace po = boost::program_options;

// --param NAME=VALUE (repeatable) and --formulation, shared by every command that compiles.
void add_compile_options(po::options_description& d);
// --formulation; --param and --horizon are applied when the file is loaded (load_options), so
// that bounds, ranges and derived parameters see them.
problems::CompileOptions compile_options(const po::variables_map& vm);
problems::LoadOptions load_options(const po::variables_map& vm);

// Parses argv for one command; `--help` prints `usage` and the options and returns false.
bool parse_command_line(const std::vector<std::string>& args, const po::options_description& d,
                        const po::positional_options_description& pos, const std::string& usage,
                        po::variables_map& vm);

// The same with one positional argument named `positional` (the file every command takes).
bool parse_command_line(const std::vector<std::string>& args, const po::options_description& d,
                        const char* positional, const std::string& usage, po::variables_map& vm);

// Creates `dir` (and its parents) or throws an InputError naming it.
void ensure_directory(const std::string& dir);

// Writes `text` to `path` through a temporary file and a rename, so a failure never leaves a
// half-written output; "-" writes to stdout.
void write_output(const std::string& path, const std::string& text);
// The same for what `write` puts on the stream it is given.
void write_output(const std::string& path, const std::function<void(std::ostream&)>& write);
// `json` as dump(2) gives it and a newline, the same way but streamed: a report's text (1 MB for
// the paper's T = 10 game) is never held in memory, whose first touches cost more than the
// formatting here (about 5 us a page in a VM).
void write_json(const std::string& path, const nlohmann::ordered_json& json);
// After this, write_output and ensure_directory do nothing: MPI ranks other than 0 compute the
// same results as rank 0, which alone writes them.
void disable_writes();

int run_check(const std::vector<std::string>& args);
int run_eval(const std::vector<std::string>& args);
int run_analyze(const std::vector<std::string>& args);
int run_plot(const std::vector<std::string>& args);
int run_verify(const std::vector<std::string>& args);
int run_regress(const std::vector<std::string>& args);
int run_solve(const std::vector<std::string>& args);
int run_export(const std::vector<std::string>& args);
int run_sweep(const std::vector<std::string>& args);

}  // namespace coordkit::app
