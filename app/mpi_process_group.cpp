#include "mpi_process_group.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#if COORDKIT_WITH_MPI
#include <mpi.h>
#endif

namespace coordkit::app {

namespace {
const solvers::ProcessGroup* current = nullptr;

// Launchers set these in every process they start: Open MPI's mpirun, PMI (MPICH, Slurm),
// PMIx (Slurm's srun --mpi=pmix).
[[maybe_unused]] bool launched_by_mpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(name)) return true;
  return false;
}
}  // namespace

const solvers::ProcessGroup* process_group() { return current; }
void set_process_group(const solvers::ProcessGroup* group) { current = group; }
bool is_writer() { return current == nullptr || current->rank() == 0; }

std::string from_rank_zero(const std::string& text) {
  if (!current || current->size() <= 1) return text;
  return current->all_gather(current->rank() == 0 ? text : std::string())[0];
}

std::string traffic_note() {
  const auto* mpi = dynamic_cast<const MpiProcessGroup*>(current);
  if (!mpi || mpi->size() <= 1) return {};
  const auto t = mpi->traffic();
  char text[160];
  std::snprintf(text, sizeof text, "%d ranks: %ld exchanges, %.2f MB, %.3f s in them on rank %d",
                mpi->size(), t.exchanges, t.bytes / 1e6, t.seconds, mpi->rank());
  return text;
}

#if COORDKIT_WITH_MPI

std::unique_ptr<MpiProcessGroup> MpiProcessGroup::from_environment() {
  if (!launched_by_mpi()) return nullptr;
  int provided = 0;
  // Serialized: only one thread at a time calls MPI (the one that runs the search, after its
  // worker threads have joined).
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    throw std::runtime_error("MPI does not support calls from a thread other than main");
  }
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return std::unique_ptr<MpiProcessGroup>(new MpiProcessGroup(rank, size));
}

MpiProcessGroup::~MpiProcessGroup() { MPI_Finalize(); }

std::vector<std::string> MpiProcessGroup::all_gather(const std::string& block) const {
  const auto begin = std::chrono::steady_clock::now();
  std::uint64_t mine = block.size();
  std::vector<std::uint64_t> sizes(static_cast<size_t>(size_));
  MPI_Allgather(&mine, 1, MPI_UINT64_T, sizes.data(), 1, MPI_UINT64_T, MPI_COMM_WORLD);
  std::vector<std::string> blocks(static_cast<size_t>(size_));
  // Each block broadcast from its owner, in pieces that fit MPI's int counts.
  constexpr std::uint64_t kPiece = 1u << 30;
  for (int r = 0; r < size_; ++r) {
    std::string& b = blocks[static_cast<size_t>(r)];
    b = r == rank_ ? block : std::string(sizes[static_cast<size_t>(r)], '\0');
    for (std::uint64_t at = 0; at < b.size(); at += kPiece) {
      const int n = static_cast<int>(std::min<std::uint64_t>(kPiece, b.size() - at));
      MPI_Bcast(b.data() + at, n, MPI_CHAR, r, MPI_COMM_WORLD);
    }
    traffic_.bytes += static_cast<double>(b.size());
  }
  ++traffic_.exchanges;
  traffic_.seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  return blocks;
}

void MpiProcessGroup::abort(int exit_code) const {
  MPI_Abort(MPI_COMM_WORLD, exit_code);
  std::abort();
}

#else

std::unique_ptr<MpiProcessGroup> MpiProcessGroup::from_environment() { return nullptr; }
MpiProcessGroup::~MpiProcessGroup() = default;
std::vector<std::string> MpiProcessGroup::all_gather(const std::string& block) const {
  return {block};
}
void MpiProcessGroup::abort(int exit_code) const { std::exit(exit_code); }

#endif

}  // namespace coordkit::app
