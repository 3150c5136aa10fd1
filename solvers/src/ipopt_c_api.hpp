#pragma once
// Ipopt's C interface, opened with dlopen at the first interior-point solve. Linked in, Ipopt
// brought MUMPS, SCOTCH, BLAS, LAPACK and gfortran into every process: 2.6 ms of a command's
// 9.4 ms start-up on the build machine, for a solver that only the rescue of failed starts and the
// cross-checks call.
#include <IpStdCInterface.h>

#include <string>

namespace coordkit::solvers::detail {

struct IpoptCApi {
  decltype(&::CreateIpoptProblem) create_problem = nullptr;
  decltype(&::FreeIpoptProblem) free_problem = nullptr;
  decltype(&::AddIpoptStrOption) add_str_option = nullptr;
  decltype(&::AddIpoptNumOption) add_num_option = nullptr;
  decltype(&::AddIpoptIntOption) add_int_option = nullptr;
  decltype(&::SetIntermediateCallback) set_intermediate_callback = nullptr;
  decltype(&::IpoptSolve) solve = nullptr;
  std::string error;  // why the library could not be used; empty when it can
};

// Loaded once, on the first call (from any thread), and kept until the process ends.
const IpoptCApi& ipopt_c_api();

}  // namespace coordkit::solvers::detail
