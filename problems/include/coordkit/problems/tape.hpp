#pragma once
// A flat, straight-line program compiled from graph nodes: evaluated in one pass over an
// instruction array, `const` and thread-safe (all scratch lives in a caller-owned TapeWorkspace),
// allocation-free after set-up.
#include <cstdint>
#include <span>
#include <vector>

#include "coordkit/problems/graph.hpp"

namespace coordkit::problems {

class TapeWorkspace {
 public:
  TapeWorkspace() = default;

 private:
  friend class Tape;
  std::vector<double> registers_;
};

class Tape {
 public:
  Tape() = default;
  // Compiles the cone of `outputs`; input slots are read from the span passed to evaluate().
  Tape(const Graph& graph, const std::vector<NodeId>& outputs);

  // A workspace sized for this tape, with its constants loaded.
  TapeWorkspace make_workspace() const;
  // Evaluates every output; `inputs` holds every input slot the tape reads.
  void evaluate(std::span<const double> inputs, std::span<double> outputs, TapeWorkspace& ws) const;

  size_t num_outputs() const { return outputs_.size(); }
  size_t num_instructions() const { return code_.size(); }
  int max_input_slot() const { return max_input_; }

 private:
  struct Instr {
    Op op;
    std::int32_t dst, a, b;
  };
  std::vector<Instr> code_;            // non-constant instructions in evaluation order
  std::vector<std::int32_t> outputs_;  // register of each output
  std::vector<std::pair<std::int32_t, double>> constants_;
  size_t num_registers_ = 0;
  int max_input_ = -1;
};

}  // namespace coordkit::problems
