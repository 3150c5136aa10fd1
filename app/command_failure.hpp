#pragma once
#include <stdexcept>

namespace coordkit::app {

// A command ran and could not do its job (gnuplot missing or failing, ...): main() prints it
// and exits with kFailure (3).
struct CommandFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace coordkit::app
