#include "ipopt_c_api.hpp"

#include <dlfcn.h>

#include <string>
#include <type_traits>

namespace coordkit::solvers::detail {

namespace {

IpoptCApi load() {
  IpoptCApi api;
  // The library found when coordkit was configured (its soname), then the name on the loader's
  // path that Debian's runtime package gives.
  void* lib = nullptr;
  for (const char* name : {COORDKIT_IPOPT_SONAME, "libipopt.so.1"})
    if ((lib = dlopen(name, RTLD_NOW | RTLD_LOCAL))) break;
  if (!lib) {
    const char* why = dlerror();
    api.error = std::string("cannot load Ipopt (") + COORDKIT_IPOPT_SONAME +
                "): " + (why ? why : "unknown error");
    return api;
  }
  auto symbol = [&](auto& f, const char* name) {
    f = reinterpret_cast<std::remove_reference_t<decltype(f)>>(dlsym(lib, name));
    if (!f && api.error.empty()) api.error = std::string("Ipopt's library lacks ") + name;
  };
  symbol(api.create_problem, "CreateIpoptProblem");
  symbol(api.free_problem, "FreeIpoptProblem");
  symbol(api.add_str_option, "AddIpoptStrOption");
  symbol(api.add_num_option, "AddIpoptNumOption");
  symbol(api.add_int_option, "AddIpoptIntOption");
  symbol(api.set_intermediate_callback, "SetIntermediateCallback");
  symbol(api.solve, "IpoptSolve");
  return api;
}

}  // namespace

const IpoptCApi& ipopt_c_api() {
  static const IpoptCApi api = load();
  return api;
}

}  // namespace coordkit::solvers::detail
