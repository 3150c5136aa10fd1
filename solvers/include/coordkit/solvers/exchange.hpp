#pragma once
// Sharing items (starts, deflated searches) between the processes of a ProcessGroup: each
// process solves its share, then every process receives every result.
#include <stdexcept>
#include <string>
#include <vector>

#include "coordkit/solvers/process_group.hpp"
#include "coordkit/solvers/result_codec.hpp"

namespace coordkit::solvers {

// Every process's results of the items it solved, exchanged so that every process holds all of
// them: item k of [0, count) is number first + k of the deal (is_mine). `encode(w, k)` writes
// item k, `decode(r, k)` reads it back into place.
template <class Encode, class Decode>
void exchange(const ProcessGroup* d, size_t first, size_t count, const Encode& encode,
              const Decode& decode) {
  if (process_count(d) <= 1) return;
  const size_t size = static_cast<size_t>(d->size());
  ByteWriter w;
  for (size_t k = 0; k < count; ++k)
    if (is_mine(d, first + k)) encode(w, k);
  const std::vector<std::string> blocks = d->all_gather(w.take());
  for (size_t rank = 0; rank < size; ++rank) {
    ByteReader r(blocks[rank]);
    for (size_t k = (rank + size - first % size) % size; k < count; k += size) decode(r, k);
    if (!r.done()) throw std::runtime_error("a block from another process was longer than sent");
  }
}

// The indices in [0, count) this process solves: all of them, or its share of items numbered
// from `first` (so that the deal continues across chunks).
inline std::vector<size_t> my_share(const ProcessGroup* d, size_t first, size_t count) {
  std::vector<size_t> mine;
  for (size_t k = 0; k < count; ++k)
    if (is_mine(d, first + k)) mine.push_back(k);
  return mine;
}

}  // namespace coordkit::solvers
