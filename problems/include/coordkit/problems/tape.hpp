#pragma once
// A flat, straight-line program compiled from graph nodes: evaluated in one pass over an
// instruction array, `const` and thread-safe (all scratch lives in a caller-owned TapeWorkspace),
// allocation-free after set-up.
//
// The instructions are scheduled by dependency level and, within a level, grouped by operator,
// so that the interpreter dispatches once per run of equal operators and then loops without
// branches; results are written to consecutive registers. Values are bit-for-bit those of
// evaluating each node on its own (the order changes, never an operation).
//
// Outputs come in groups: group g computes only the nodes that the groups before it have not,
// reading their results from the workspace. A Newton solver evaluates F (group 0) at every trial
// point and its Jacobian (group 1) only at the accepted one, without recomputing F's
// subexpressions (each transcendental once per node).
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
  int groups_done_ = -1;  // groups 0..groups_done_ hold values for the inputs last loaded
};

class Tape {
 public:
  Tape() = default;
  // Compiles the cone of `outputs` as one group; input slots are read from the span passed to
  // evaluate().
  Tape(const Graph& graph, const std::vector<NodeId>& outputs);
  // One group per entry of `groups`, in order.
  static Tape grouped(const Graph& graph, const std::vector<std::vector<NodeId>>& groups);

  // A workspace sized for this tape, with its constants loaded.
  TapeWorkspace make_workspace() const;
  // Evaluates every group; `inputs` holds every input slot the tape reads, `outputs` the outputs
  // of all groups one after another.
  void evaluate(std::span<const double> inputs, std::span<double> outputs, TapeWorkspace& ws) const;
  // Evaluates group g alone. Group 0 loads `inputs`; a later group ignores `inputs` and continues
  // from the registers that groups 0..g-1 left in `ws` (throws std::logic_error if they have not
  // been evaluated since the last load).
  void evaluate_group(size_t g, std::span<const double> inputs, std::span<double> outputs,
                      TapeWorkspace& ws) const;

  size_t num_groups() const { return group_outputs_.size() - 1; }
  size_t num_outputs() const { return outputs_.size(); }
  size_t num_outputs(size_t g) const { return group_outputs_[g + 1] - group_outputs_[g]; }
  size_t num_instructions() const { return a_.size(); }
  size_t num_instructions(size_t g) const { return group_code_[g + 1] - group_code_[g]; }
  // Dispatches per evaluation of all groups (runs of one operator).
  size_t num_runs() const { return runs_.size(); }
  int max_input_slot() const { return max_input_; }

 private:
  struct Run {
    Op op;
    std::int32_t begin, end;  // instructions [begin, end); instruction k writes first_result_ + k
  };
  void build(const Graph& graph, const std::vector<std::vector<NodeId>>& groups);
  void run_group(size_t g, double* r) const;

  std::vector<std::int32_t> a_, b_;  // operand registers of each instruction
  std::vector<Run> runs_;
  std::vector<size_t> group_runs_{0};     // group g: runs [group_runs_[g], group_runs_[g + 1])
  std::vector<size_t> group_code_{0};     // group g: instructions [group_code_[g], ...[g + 1])
  std::vector<std::int32_t> outputs_;     // register of each output, groups one after another
  std::vector<size_t> group_outputs_{0};  // group g: outputs [group_outputs_[g], ...[g + 1])
  std::vector<std::pair<std::int32_t, double>> constants_;
  std::int32_t first_result_ = 0;
  size_t num_registers_ = 0;
  int max_input_ = -1;
};

}  // namespace coordkit::problems
