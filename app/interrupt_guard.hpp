#pragma once
// Ctrl-C, kill and a closed terminal during a command that runs a child process and writes into a
// temporary directory (plot: gnuplot): the guard notes SIGINT, SIGTERM and SIGHUP instead of
// ending the process at once, and stops the registered child. The command checks interrupted()
// where it can stop, removes what it half wrote, and calls reraise(): the process then ends by
// the same signal, as it would have without the guard, and leaves nothing behind.
#include <sys/types.h>

namespace coordkit::app {

class InterruptGuard {
 public:
  InterruptGuard();   // installs the handlers (one guard at a time)
  ~InterruptGuard();  // restores the handlers that were there before
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  // The signal received since the guard was made, 0 if none.
  static int interrupted();
  // The child to stop with SIGTERM when a signal arrives (0: none). A child registered after
  // the signal arrived is stopped at once.
  static void set_child(pid_t child);
  // Restores the default action of the signal received and raises it again.
  [[noreturn]] static void reraise();
};

}  // namespace coordkit::app
