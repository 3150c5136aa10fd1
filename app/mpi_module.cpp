// The MPI module: Open MPI's C API behind app/mpi_calls.hpp's table, loaded by the CLI under an
// MPI launcher only.
#include <mpi.h>

#include <cstdlib>

#include "mpi_calls.hpp"

namespace {

const char* init(int* rank, int* size) {
  int provided = 0;
  // Serialized: only one thread at a time calls MPI (the one that runs the search, after its
  // worker threads have joined).
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    return "MPI does not support calls from a thread other than main";
  }
  MPI_Comm_rank(MPI_COMM_WORLD, rank);
  MPI_Comm_size(MPI_COMM_WORLD, size);
  return nullptr;
}

void finalize() { MPI_Finalize(); }

void all_gather_u64(std::uint64_t mine, std::uint64_t* all) {
  MPI_Allgather(&mine, 1, MPI_UINT64_T, all, 1, MPI_UINT64_T, MPI_COMM_WORLD);
}

void broadcast(char* data, int n, int root) { MPI_Bcast(data, n, MPI_CHAR, root, MPI_COMM_WORLD); }

[[noreturn]] void abort_job(int exit_code) {
  MPI_Abort(MPI_COMM_WORLD, exit_code);
  std::abort();
}

constexpr coordkit::app::MpiCalls kCalls{init, finalize, all_gather_u64, broadcast, abort_job};

}  // namespace

extern "C" __attribute__((visibility("default"))) const coordkit::app::MpiCalls*
coordkit_mpi_calls() {
  return &kCalls;
}
