#pragma once
// The processes an MPI launcher started (mpirun, mpiexec, srun): the starts of a search are
// shared between them (solvers/process_group.hpp) and rank 0 alone prints and writes. MPI is
// initialised only when the environment shows such a launcher, so a plain `coordkit analyze`
// never touches MPI: the MPI calls live in a module (app/mpi_calls.hpp) opened only then; a build
// without MPI (COORDKIT_WITH_MPI off or no MPI found) runs as one process.
#include <memory>
#include <string>
#include <vector>

#include "coordkit/solvers/process_group.hpp"

namespace coordkit::app {

struct MpiCalls;

class MpiProcessGroup : public solvers::ProcessGroup {
 public:
  // Initialises MPI when launched by an MPI launcher; nullptr otherwise.
  static std::unique_ptr<MpiProcessGroup> from_environment();
  ~MpiProcessGroup() override;  // MPI_Finalize
  MpiProcessGroup(const MpiProcessGroup&) = delete;
  MpiProcessGroup& operator=(const MpiProcessGroup&) = delete;

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  std::vector<std::string> all_gather(const std::string& block) const override;
  // What the exchanges cost so far: how many, the bytes received, and the seconds spent in them
  // (waiting for the slowest process included).
  struct Traffic {
    long exchanges = 0;
    double bytes = 0, seconds = 0;
  };
  Traffic traffic() const { return traffic_; }
  // Ends every process of the job (an error on one process only: the others would wait for it
  // in the next exchange forever).
  [[noreturn]] void abort(int exit_code) const;

 private:
  MpiProcessGroup(int rank, int size, const MpiCalls* mpi) : rank_(rank), size_(size), mpi_(mpi) {}
  int rank_ = 0, size_ = 1;
  const MpiCalls* mpi_ = nullptr;  // the MPI module's calls (app/mpi_calls.hpp)
  mutable Traffic traffic_;
};

// "2 ranks: 6 exchanges, 1.3 MB, 0.004 s in them" for this process ("" for a single one).
std::string traffic_note();

// The group this process belongs to (nullptr: a single process), set once by main().
const solvers::ProcessGroup* process_group();
void set_process_group(const solvers::ProcessGroup* group);
// Whether this process prints and writes: rank 0, or a single process.
bool is_writer();
// Rank 0's `text` on every process (what rank 0 read from disk, say); `text` itself alone.
std::string from_rank_zero(const std::string& text);

}  // namespace coordkit::app
