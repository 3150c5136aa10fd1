#pragma once
// A search stopped from outside (the Python module's Ctrl-C): the searches check a cancel flag
// (MultistartSettings::cancel, McpSearchSettings::cancel) between starts and throw this.
#include <stdexcept>

namespace coordkit::solvers {

struct Cancelled : std::runtime_error {
  Cancelled() : std::runtime_error("the computation was cancelled") {}
};

}  // namespace coordkit::solvers
