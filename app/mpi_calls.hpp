#pragma once
// The MPI calls the CLI makes, behind a table of function pointers that the MPI module
// (libcoordkit_mpi.so, app/mpi_module.cpp) exports. The CLI opens the module with dlopen only
// when a launcher started it: linked in, Open MPI's libraries (libmpi, open-rte, open-pal, hwloc,
// libevent, udev) took 1.6 ms of every command's start-up, runs with one process included.
#include <cstdint>

namespace coordkit::app {

struct MpiCalls {
  // MPI_Init_thread(MPI_THREAD_SERIALIZED) and this process' rank and the job's size; an
  // error message (MPI finalised again), or nullptr.
  const char* (*init)(int* rank, int* size);
  void (*finalize)();
  // Every process' `mine`, in rank order, into all[0 .. size).
  void (*all_gather_u64)(std::uint64_t mine, std::uint64_t* all);
  // n chars from rank `root` to every process.
  void (*broadcast)(char* data, int n, int root);
  void (*abort)(int exit_code);  // does not return
};

}  // namespace coordkit::app

// The module's one exported symbol.
extern "C" const coordkit::app::MpiCalls* coordkit_mpi_calls();
