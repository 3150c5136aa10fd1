#pragma once
// Processes that share one search (MPI ranks, app/mpi_process_group.hpp): each process solves its
// share of the starts, then every process receives every result and merges them all in start
// order. Every process so holds the same outcome, whatever their number: a report is the same
// for any rank count. The core library knows only this interface, not MPI.
#include <cstddef>
#include <string>
#include <vector>

namespace coordkit::solvers {

class ProcessGroup {
 public:
  virtual ~ProcessGroup() = default;
  virtual int rank() const = 0;  // 0 .. size() - 1
  virtual int size() const = 0;
  // Collective: every process passes its block and receives every process's, in rank order.
  virtual std::vector<std::string> all_gather(const std::string& block) const = 0;
};

// Whether item i (a start, a deflated search) is solved by this process: items are dealt out
// round-robin, so that rare expensive starts spread over the processes. No distribution: all.
inline bool is_mine(const ProcessGroup* d, std::size_t i) {
  return d == nullptr || d->size() <= 1 ||
         static_cast<int>(i % static_cast<std::size_t>(d->size())) == d->rank();
}

inline int process_count(const ProcessGroup* d) { return d ? d->size() : 1; }

}  // namespace coordkit::solvers
