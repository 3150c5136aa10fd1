#include "interrupt_guard.hpp"

#include <signal.h>
#include <unistd.h>

#include <array>
#include <csignal>
#include <cstdlib>

namespace coordkit::app {

namespace {

constexpr std::array<int, 3> kSignals{SIGINT, SIGTERM, SIGHUP};
volatile std::sig_atomic_t received = 0;
volatile pid_t child_pid = 0;
std::array<struct sigaction, kSignals.size()> previous;

extern "C" void note_signal(int sig) {
  received = sig;
  if (child_pid > 0) kill(child_pid, SIGTERM);  // async-signal-safe
}

}  // namespace

InterruptGuard::InterruptGuard() {
  received = 0;
  child_pid = 0;
  struct sigaction action {};
  action.sa_handler = note_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: a wait for the child returns with EINTR
  for (size_t k = 0; k < kSignals.size(); ++k) sigaction(kSignals[k], &action, &previous[k]);
}

InterruptGuard::~InterruptGuard() {
  for (size_t k = 0; k < kSignals.size(); ++k) sigaction(kSignals[k], &previous[k], nullptr);
}

int InterruptGuard::interrupted() { return received; }

void InterruptGuard::set_child(pid_t child) {
  child_pid = child;
  if (child > 0 && received) kill(child, SIGTERM);
}

void InterruptGuard::reraise() {
  const int sig = received ? static_cast<int>(received) : SIGTERM;
  signal(sig, SIG_DFL);
  raise(sig);
  std::_Exit(128 + sig);  // not reached: the default action ends the process
}

}  // namespace coordkit::app
