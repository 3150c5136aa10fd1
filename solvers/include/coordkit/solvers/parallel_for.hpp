#pragma once
// The one thread pool of coordkit: indices 0..count-1 handed out in order to up to `threads`
// threads (the calling thread is one of them). Each thread first makes its own state (a solver set
// up once, a workspace); results go where the body puts them by index, so the outcome does not
// depend on the thread count. An exception in any thread is rethrown on the calling thread, the
// first in index order, after every thread has finished (an exception leaving a std::thread would
// terminate the program). A thread the system cannot create (a process limit, no memory for its
// stack) is simply not used: the others do its share, with the same results. Returns the number
// of threads that ran. Callers clamp their requests with usable_threads().
#include <algorithm>
#include <atomic>
#include <exception>
#include <system_error>
#include <thread>
#include <vector>

namespace coordkit::solvers {

// The threads the machine has (at least 1).
inline int hardware_threads() {
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// Threads to use for a request: 0 means all the machine has; more than it has is clamped to that
// (more would only share the same cores, and results do not depend on the count).
inline int usable_threads(int requested) {
  return requested > 0 ? std::min(requested, hardware_threads()) : hardware_threads();
}

// make_state() -> the thread's state; body(state, i) for each index i.
template <class MakeState, class Body>
int parallel_for(size_t count, int threads, const MakeState& make_state, const Body& body) {
  std::vector<std::exception_ptr> errors(count);
  std::exception_ptr setup_error;
  std::atomic<size_t> next{0};
  std::atomic<bool> setup_failed{false};
  auto worker = [&] {
    try {
      auto state = make_state();
      for (size_t i; (i = next.fetch_add(1)) < count;) {
        try {
          body(state, i);
        } catch (...) {
          errors[i] = std::current_exception();
        }
      }
    } catch (...) {
      if (!setup_failed.exchange(true)) setup_error = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  const size_t extra = std::min(count, static_cast<size_t>(std::max(1, threads))) - (count ? 1 : 0);
  for (size_t t = 0; t < extra; ++t) {
    try {
      pool.emplace_back(worker);
    } catch (const std::system_error&) {
      break;  // fewer threads; a joinable thread left behind would terminate the program
    }
  }
  worker();
  for (auto& th : pool) th.join();
  if (setup_error) std::rethrow_exception(setup_error);
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  return static_cast<int>(pool.size()) + 1;
}

}  // namespace coordkit::solvers
