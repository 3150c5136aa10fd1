#pragma once
// A flat, straight-line program compiled from graph nodes: evaluated in one pass over an
// instruction array, `const` and thread-safe (all scratch lives in a caller-owned TapeWorkspace),
// allocation-free after set-up.
//
// The instructions are scheduled in runs of one operator (the operator with the most ready
// instructions next), so that the interpreter dispatches once per run and then loops without
// branches; results are written to consecutive registers. Within a run the instances of one
// term at successive stages come together, so their operands lie at fixed register strides:
// such stretches run without index loads, vectorised where the strides are 0 or 1. Outputs are
// copied the same way (fills, block and strided copies). Values are bit-for-bit those of
// evaluating each node on its own (the order changes, never an operation).
//
// Outputs come in groups: group g computes only the nodes that the groups before it have not,
// reading their results from the workspace. A Newton solver evaluates F (group 0) at every trial
// point and its Jacobian (group 1) only at the accepted one, without recomputing F's
// subexpressions (each transcendental once per node).
#include <climits>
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
  // Instructions in strided runs (operands at fixed register strides, no index loads).
  size_t num_strided_instructions() const;
  int max_input_slot() const { return max_input_; }

 private:
  struct Run {
    static constexpr std::int32_t kGather = INT32_MIN;
    Op op;
    std::int32_t begin, end;  // instructions [begin, end); instruction k writes first_result_ + k
    // Strided: instruction begin + k reads registers a_[begin] + k stride_a and
    // b_[begin] + k stride_b, all below the run's results. kGather: a_ and b_ per instruction.
    std::int32_t stride_a = kGather, stride_b = kGather;
  };
  void build(const Graph& graph, const std::vector<std::vector<NodeId>>& groups);
  // Splits the runs from first_run on into strided stretches and the gathered rest.
  void split_affine(size_t first_run);
  // Splits outputs_ from `first` on into fills, block copies and gathers (output_runs_).
  void split_outputs(size_t first);
  void run_group(size_t g, double* r) const;

  std::vector<std::int32_t> a_, b_;  // operand registers of each instruction
  std::vector<Run> runs_;
  std::vector<size_t> group_runs_{0};     // group g: runs [group_runs_[g], group_runs_[g + 1])
  std::vector<size_t> group_code_{0};     // group g: instructions [group_code_[g], ...[g + 1])
  std::vector<std::int32_t> outputs_;     // register of each output, groups one after another
  std::vector<size_t> group_outputs_{0};  // group g: outputs [group_outputs_[g], ...[g + 1])
  struct OutputRun {
    static constexpr std::int32_t kGather = INT32_MIN;
    size_t begin, end;    // outputs [begin, end)
    std::int32_t stride;  // registers outputs_[begin] + k stride (0: one repeated), or kGather
  };
  std::vector<OutputRun> output_runs_;
  std::vector<size_t> group_output_runs_{0};
  std::vector<std::pair<std::int32_t, double>> constants_;
  std::int32_t first_result_ = 0;
  size_t num_registers_ = 0;
  int max_input_ = -1;
};

}  // namespace coordkit::problems
