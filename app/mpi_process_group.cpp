#include "mpi_process_group.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#if COORDKIT_WITH_MPI
#include <dlfcn.h>
#include <unistd.h>

#include "mpi_calls.hpp"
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

namespace {
// The MPI module (app/mpi_calls.hpp): next to the executable (a build tree, or a copy of both),
// then where `make install` put it.
const MpiCalls& load_mpi_module() {
  std::string tried;
  std::vector<std::string> paths;
  char exe[4096];
  if (const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1); n > 0) {
    std::string dir(exe, static_cast<size_t>(n));
    paths.push_back(dir.substr(0, dir.rfind('/') + 1) + COORDKIT_MPI_MODULE_NAME);
  }
  paths.push_back(COORDKIT_MPI_MODULE_INSTALLED);
  for (const std::string& path : paths) {
    if (void* module = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL)) {
      using Entry = const MpiCalls* (*)();
      if (auto entry = reinterpret_cast<Entry>(dlsym(module, "coordkit_mpi_calls")))
        return *entry();
      dlclose(module);
      tried += "; " + path + ": no coordkit_mpi_calls";
      continue;
    }
    const char* why = dlerror();
    tried += "; " + std::string(why ? why : path);
  }
  throw std::runtime_error("started by an MPI launcher, but the MPI module could not be loaded" +
                           tried);
}
}  // namespace

std::unique_ptr<MpiProcessGroup> MpiProcessGroup::from_environment() {
  if (!launched_by_mpi()) return nullptr;
  const MpiCalls& mpi = load_mpi_module();
  int rank = 0, size = 1;
  if (const char* error = mpi.init(&rank, &size)) throw std::runtime_error(error);
  return std::unique_ptr<MpiProcessGroup>(new MpiProcessGroup(rank, size, &mpi));
}

MpiProcessGroup::~MpiProcessGroup() { mpi_->finalize(); }

std::vector<std::string> MpiProcessGroup::all_gather(const std::string& block) const {
  const auto begin = std::chrono::steady_clock::now();
  std::vector<std::uint64_t> sizes(static_cast<size_t>(size_));
  mpi_->all_gather_u64(block.size(), sizes.data());
  std::vector<std::string> blocks(static_cast<size_t>(size_));
  // Each block broadcast from its owner, in pieces that fit MPI's int counts.
  constexpr std::uint64_t kPiece = 1u << 30;
  for (int r = 0; r < size_; ++r) {
    std::string& b = blocks[static_cast<size_t>(r)];
    b = r == rank_ ? block : std::string(sizes[static_cast<size_t>(r)], '\0');
    for (std::uint64_t at = 0; at < b.size(); at += kPiece) {
      const int n = static_cast<int>(std::min<std::uint64_t>(kPiece, b.size() - at));
      mpi_->broadcast(b.data() + at, n, r);
    }
    traffic_.bytes += static_cast<double>(b.size());
  }
  ++traffic_.exchanges;
  traffic_.seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  return blocks;
}

void MpiProcessGroup::abort(int exit_code) const {
  mpi_->abort(exit_code);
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
