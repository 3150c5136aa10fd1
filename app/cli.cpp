#include "cli.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>

#include "coordkit/problems/input_error.hpp"

namespace coordkit::app {

void add_compile_options(po::options_description& d) {
  d.add_options()("param", po::value<std::vector<std::string>>()->composing(),
                  "override a parameter: NAME=VALUE, VALUE a number or an expression of T and the "
                  "parameters before NAME (dt=6/T; repeatable)")(
      "formulation", po::value<std::string>(),
      "override the file's formulation: substituted or constrained")(
      "horizon", po::value<int>(), "override the file's horizon T (>= 1)");
}

problems::CompileOptions compile_options(const po::variables_map& vm) {
  problems::CompileOptions o;
  if (vm.count("formulation")) {
    const auto f = problems::formulation_from_string(vm["formulation"].as<std::string>());
    if (!f) throw UsageError("--formulation must be 'substituted' or 'constrained'");
    o.formulation = *f;
  }
  return o;
}

problems::LoadOptions load_options(const po::variables_map& vm) {
  problems::LoadOptions o;
  if (vm.count("horizon")) {
    o.horizon = vm["horizon"].as<int>();
    if (*o.horizon < 1) throw UsageError("--horizon must be at least 1");
  }
  if (vm.count("param")) {
    for (const std::string& p : vm["param"].as<std::vector<std::string>>()) {
      const auto eq = p.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == p.size())
        throw UsageError(
            "--param expects NAME=VALUE (a number or an expression of T and "
            "other parameters: dt=6/T), got '" +
            p + "'");
      o.parameters.emplace_back(p.substr(0, eq), p.substr(eq + 1));
    }
  }
  return o;
}

bool parse_command_line(const std::vector<std::string>& args, const po::options_description& d,
                        const po::positional_options_description& pos, const std::string& usage,
                        po::variables_map& vm) {
  po::options_description all = d;
  all.add_options()("help,h", "show this help");
  try {
    po::store(po::command_line_parser(args).options(all).positional(pos).run(), vm);
    if (vm.count("help")) {
      std::cout << usage << "\n\n" << all << '\n';
      return false;
    }
    po::notify(vm);
  } catch (const po::error& e) {
    throw UsageError(std::string(e.what()) + "\n\n" + usage);
  }
  return true;
}

bool parse_command_line(const std::vector<std::string>& args, const po::options_description& d,
                        const char* positional, const std::string& usage, po::variables_map& vm) {
  po::positional_options_description pos;
  pos.add(positional, 1);
  return parse_command_line(args, d, pos, usage, vm);
}

namespace {
bool writes_enabled = true;
}  // namespace

void disable_writes() { writes_enabled = false; }

void ensure_directory(const std::string& dir) {
  if (!writes_enabled) return;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw problems::InputError(dir, 0, 0, "",
                               "cannot create the output directory: " + ec.message());
}

void write_output(const std::string& path, const std::string& text) {
  write_output(path, [&](std::ostream& out) { out << text; });
}

void write_json(const std::string& path, const nlohmann::ordered_json& json) {
  // operator<< with width 2 is dump(2), written straight into the stream's buffer.
  write_output(path, [&](std::ostream& out) { out << std::setw(2) << json << '\n'; });
}

void write_output(const std::string& path, const std::function<void(std::ostream&)>& write) {
  if (!writes_enabled) return;
  if (path == "-") {
    write(std::cout);
    std::cout.flush();
    return;
  }
  const std::filesystem::path target(path);
  std::filesystem::path tmp = target;
  tmp += ".tmp";
  {
    std::vector<char> buffer(1 << 16);  // fewer write calls than the default 8 KB
    std::ofstream out;
    out.rdbuf()->pubsetbuf(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    out.open(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw problems::InputError(target.string(), 0, 0, "",
                                 "cannot write the output file (through " + tmp.string() +
                                     "): does its directory exist and is it writable?");
    write(out);
    out.flush();
    if (!out) throw problems::InputError(tmp.string(), 0, 0, "", "writing the output file failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw problems::InputError(path, 0, 0, "",
                               "cannot move the output into place: " + ec.message());
  }
}

}  // namespace coordkit::app
