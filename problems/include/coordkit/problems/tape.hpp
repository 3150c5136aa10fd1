#pragma once
// A flat, straight-line program compiled from graph nodes: evaluated in one pass over an
// instruction array, `const` and thread-safe (all scratch lives in a caller-owned TapeWorkspace),
// allocation-free after set-up.
//
// The instructions are scheduled in runs of one operator (the operator with the most ready
// instructions next), so that the interpreter dispatches once per run and then loops without
// branches; results are written to consecutive registers. An instruction that becomes ready
// within its run by reading the one just scheduled comes next, so that chains (suffix sums,
// running products) are consecutive and run with their value in a register. Within a run the
// instances of one term at successive stages come together, so their operands lie at fixed register
// strides: such stretches run without index loads, vectorised where the strides are 0 or 1. Outputs
// are copied the same way (fills, block and strided copies). Values are bit-for-bit those of
// evaluating each node on its own (the order changes, never an operation).
//
// Outputs come in groups: a group computes only the nodes that the groups it needs have not,
// reading their results from the workspace. A Newton solver evaluates F (group 0) at every trial
// point and its Jacobian (group 1) only at the accepted one, without recomputing F's
// subexpressions (each transcendental once per node). The workspace remembers which groups hold
// values for its inputs: setting inputs to the values they hold (bit for bit) keeps them, so a
// group asked for again at the same point only copies its outputs.
#include <climits>
#include <cstdint>
#include <span>
#include <vector>

#include "coordkit/problems/graph.hpp"

namespace coordkit::problems {

namespace detail {
// A run of instructions of one operator: instructions [begin, end); instruction k writes register
// first_result + k. The first `head` instructions are gathered (operands a[k] and b[k]); the
// others, from s = begin + head, are
// - strided: instruction s + k reads registers a[s] + k stride_a and b[s] + k stride_b, all below
//   the run's results;
// - gathered (both strides kGather);
// - a chain (kChain in stride_a or stride_b, the other kGather), such as a suffix sum: each
//   instruction after the first reads the one before as that operand, which the interpreter
//   keeps in a register instead of reloading it from the store it has just made.
struct TapeRun {
  static constexpr std::int32_t kGather = INT32_MIN;
  static constexpr std::int32_t kChain = INT32_MIN + 1;
  Op op;
  std::int32_t begin, end;
  std::int32_t stride_a = kGather, stride_b = kGather;
  std::int32_t head = 0;  // instructions [begin, begin + head) gathered before the rest
};
// Outputs [begin, end): the first `head` read registers outputs[k] (gathered); the others, from
// s = begin + head, registers outputs[s] + k stride (0: one repeated). kGather: all are head.
struct TapeOutputRun {
  static constexpr std::int32_t kGather = INT32_MIN;
  size_t begin, end;
  std::int32_t stride;
  size_t head = 0;
};
}  // namespace detail

class TapeWorkspace {
 public:
  TapeWorkspace() = default;

 private:
  friend class Tape;
  std::vector<double> registers_;
  std::uint64_t done_ = 0;  // bit g: group g holds values for the inputs in the registers
};

class Tape {
 public:
  Tape() = default;
  // Compiles the cone of `outputs` as one group; input slots are read from the span passed to
  // evaluate().
  Tape(const Graph& graph, const std::vector<NodeId>& outputs);
  // One group per entry of `groups`, in order; each needs the groups before it.
  static Tape grouped(const Graph& graph, const std::vector<std::vector<NodeId>>& groups);
  // Output sets that share subexpressions but are asked for apart (first derivatives, a
  // Hessian): group 0, without outputs, computes the nodes that two or more sets need; group
  // k + 1 the rest of set k's cone, and needs group 0 only.
  static Tape sharing(const Graph& graph, const std::vector<std::vector<NodeId>>& sets);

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

  // Input slots [first_slot, first_slot + values.size()) set to `values` (slots beyond
  // max_input_slot(), which no instruction reads, are left out). Where a value differs
  // from the register's (bitwise), the groups whose instructions read that slot, and the groups
  // that require them, no longer hold values.
  void set_inputs(size_t first_slot, std::span<const double> values, TapeWorkspace& ws) const;
  // Group g's outputs at the inputs set: its required groups and g itself evaluated unless they
  // hold values.
  void run(size_t g, std::span<double> outputs, TapeWorkspace& ws) const;

  size_t num_groups() const { return group_outputs_.size() - 1; }
  size_t num_outputs() const { return outputs_.size(); }
  size_t num_outputs(size_t g) const { return group_outputs_[g + 1] - group_outputs_[g]; }
  size_t num_instructions() const { return a_.size(); }
  size_t num_instructions(size_t g) const { return group_code_[g + 1] - group_code_[g]; }
  // Dispatches per evaluation of all groups (runs of one operator).
  size_t num_runs() const { return runs_.size(); }
  // Instructions in strided runs (operands at fixed register strides, no index loads).
  size_t num_strided_instructions() const;
  // Instructions in chains (each reads the one before, kept in a register).
  size_t num_chained_instructions() const;
  int max_input_slot() const { return max_input_; }

 private:
  // group_of: the group of each node the tape computes (-1: none); needs: each group's
  // required groups as a bit mask.
  void build(const Graph& graph, const std::vector<std::vector<NodeId>>& groups,
             const std::vector<int>& group_of, std::vector<std::uint64_t> needs);
  void compute(size_t g, double* r) const;
  // Splits the runs from first_run on into strided stretches, chains and the gathered rest.
  void split_affine(size_t first_run);
  // Splits outputs_ from `first` on into fills, block copies and gathers (output_runs_).
  void split_outputs(size_t first);

  std::vector<std::int32_t> a_, b_;  // operand registers of each instruction
  std::vector<detail::TapeRun> runs_;
  std::vector<size_t> group_runs_{0};     // group g: runs [group_runs_[g], group_runs_[g + 1])
  std::vector<size_t> group_code_{0};     // group g: instructions [group_code_[g], ...[g + 1])
  std::vector<std::int32_t> outputs_;     // register of each output, groups one after another
  std::vector<size_t> group_outputs_{0};  // group g: outputs [group_outputs_[g], ...[g + 1])
  std::vector<detail::TapeOutputRun> output_runs_;
  std::vector<size_t> group_output_runs_{0};
  std::vector<std::uint64_t> requires_;  // per group, as a bit mask
  // Per group: the input slots its own instructions read, [first, last] (first > last: none).
  std::vector<std::pair<int, int>> reads_;
  std::vector<std::pair<std::int32_t, double>> constants_;
  std::int32_t first_result_ = 0;
  size_t num_registers_ = 0;
  int max_input_ = -1;
};

}  // namespace coordkit::problems
