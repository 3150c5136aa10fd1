#include "coordkit/problems/tape.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

#include "op_eval.hpp"

namespace coordkit::problems {

namespace {

// One run of equal operators: a branch-free loop (the switch in eval_op folds away).
template <Op op>
void run_op(const double* r, double* out, const std::int32_t* a, const std::int32_t* b,
            std::int32_t n) {
  for (std::int32_t k = 0; k < n; ++k) out[k] = detail::eval_op(op, r[a[k]], r[b[k]]);
}

}  // namespace

Tape::Tape(const Graph& graph, const std::vector<NodeId>& outputs) { build(graph, {outputs}); }

Tape Tape::grouped(const Graph& graph, const std::vector<std::vector<NodeId>>& groups) {
  Tape t;
  t.build(graph, groups);
  return t;
}

void Tape::build(const Graph& graph, const std::vector<std::vector<NodeId>>& groups) {
  // The group of each node: the first group whose outputs need it. Ids are topologically ordered
  // (children before parents), so a sweep in id order is a valid evaluation order.
  std::vector<int> group_of(graph.size(), -1);
  for (size_t g = 0; g < groups.size(); ++g) {
    std::vector<NodeId> stack(groups[g].begin(), groups[g].end());
    while (!stack.empty()) {
      const NodeId id = stack.back();
      stack.pop_back();
      if (group_of[static_cast<size_t>(id)] >= 0) continue;
      group_of[static_cast<size_t>(id)] = static_cast<int>(g);
      const GraphNode& n = graph.node(id);
      if (n.op == Op::Const || n.op == Op::Input) continue;
      stack.push_back(n.a);
      if (n.b >= 0) stack.push_back(n.b);
    }
  }
  // Registers: the inputs first (copied in one block per evaluation, no instruction each), then
  // constants (loaded once into the workspace), then one per instruction in schedule order.
  std::vector<std::int32_t> reg(graph.size(), -1);
  for (size_t id = 0; id < graph.size(); ++id)
    if (group_of[id] >= 0 && graph.node(static_cast<NodeId>(id)).op == Op::Input)
      max_input_ = std::max(max_input_, graph.node(static_cast<NodeId>(id)).a);
  std::int32_t next = max_input_ + 1;
  for (size_t id = 0; id < graph.size(); ++id) {
    if (group_of[id] < 0) continue;
    const GraphNode& n = graph.node(static_cast<NodeId>(id));
    if (n.op == Op::Input) {
      reg[id] = n.a;
    } else if (n.op == Op::Const) {
      reg[id] = next;
      constants_.emplace_back(next++, n.value);
    }
  }
  first_result_ = next;

  std::vector<int> level(graph.size(), 0);
  for (size_t g = 0; g < groups.size(); ++g) {
    // This group's instructions by dependency level (nodes of earlier groups are level 0), then
    // by operator: equal operators of a level form one run.
    std::vector<NodeId> code;
    for (size_t id = 0; id < graph.size(); ++id) {
      if (group_of[id] != static_cast<int>(g)) continue;
      const GraphNode& n = graph.node(static_cast<NodeId>(id));
      if (n.op == Op::Const || n.op == Op::Input) continue;
      auto level_of = [&](NodeId c) {
        return c >= 0 && group_of[static_cast<size_t>(c)] == static_cast<int>(g)
                   ? level[static_cast<size_t>(c)]
                   : 0;
      };
      level[id] = 1 + std::max(level_of(n.a), level_of(n.b));
      code.push_back(static_cast<NodeId>(id));
    }
    std::stable_sort(code.begin(), code.end(), [&](NodeId x, NodeId y) {
      const auto lx = level[static_cast<size_t>(x)], ly = level[static_cast<size_t>(y)];
      if (lx != ly) return lx < ly;
      return graph.node(x).op < graph.node(y).op;
    });
    const auto base = static_cast<std::int32_t>(a_.size());
    for (size_t k = 0; k < code.size(); ++k)
      reg[static_cast<size_t>(code[k])] = first_result_ + base + static_cast<std::int32_t>(k);
    for (size_t k = 0; k < code.size(); ++k) {
      const GraphNode& n = graph.node(code[k]);
      const std::int32_t ra = reg[static_cast<size_t>(n.a)];
      a_.push_back(ra);
      b_.push_back(n.b >= 0 ? reg[static_cast<size_t>(n.b)] : ra);
      const auto index = base + static_cast<std::int32_t>(k);
      if (runs_.size() > group_runs_.back() && runs_.back().op == n.op) {
        runs_.back().end = index + 1;
      } else {
        runs_.push_back({n.op, index, index + 1});
      }
    }
    group_runs_.push_back(runs_.size());
    group_code_.push_back(a_.size());
    for (const NodeId id : groups[g]) outputs_.push_back(reg[static_cast<size_t>(id)]);
    group_outputs_.push_back(outputs_.size());
  }
  num_registers_ = static_cast<size_t>(first_result_) + a_.size();
}

TapeWorkspace Tape::make_workspace() const {
  TapeWorkspace ws;
  ws.registers_.assign(std::max<size_t>(num_registers_, 1), 0.0);
  for (const auto& [r, v] : constants_) ws.registers_[static_cast<size_t>(r)] = v;
  return ws;
}

void Tape::run_group(size_t g, double* r) const {
  for (size_t k = group_runs_[g]; k < group_runs_[g + 1]; ++k) {
    const Run& run = runs_[k];
    double* out = r + first_result_ + run.begin;
    const std::int32_t* a = a_.data() + run.begin;
    const std::int32_t* b = b_.data() + run.begin;
    const std::int32_t n = run.end - run.begin;
    switch (run.op) {
#define COORDKIT_TAPE_CASE(OP)       \
  case Op::OP:                       \
    run_op<Op::OP>(r, out, a, b, n); \
    break;
      COORDKIT_TAPE_CASE(Add)
      COORDKIT_TAPE_CASE(Sub)
      COORDKIT_TAPE_CASE(Mul)
      COORDKIT_TAPE_CASE(Div)
      COORDKIT_TAPE_CASE(Pow)
      COORDKIT_TAPE_CASE(Neg)
      COORDKIT_TAPE_CASE(Exp)
      COORDKIT_TAPE_CASE(Log)
      COORDKIT_TAPE_CASE(Sqrt)
      COORDKIT_TAPE_CASE(Sin)
      COORDKIT_TAPE_CASE(Cos)
      COORDKIT_TAPE_CASE(Tan)
      COORDKIT_TAPE_CASE(Tanh)
      COORDKIT_TAPE_CASE(Atan)
      COORDKIT_TAPE_CASE(Atan2)
      COORDKIT_TAPE_CASE(Sinh)
      COORDKIT_TAPE_CASE(Cosh)
      COORDKIT_TAPE_CASE(Sq)
      COORDKIT_TAPE_CASE(Hypot)
      COORDKIT_TAPE_CASE(Abs)
      COORDKIT_TAPE_CASE(Min)
      COORDKIT_TAPE_CASE(Max)
      COORDKIT_TAPE_CASE(Sign)
      COORDKIT_TAPE_CASE(Le)
      COORDKIT_TAPE_CASE(Gate)
#undef COORDKIT_TAPE_CASE
      case Op::Const:
      case Op::Input:
        break;
    }
  }
}

void Tape::evaluate_group(size_t g, std::span<const double> inputs, std::span<double> outputs,
                          TapeWorkspace& ws) const {
  if (ws.registers_.size() != std::max<size_t>(num_registers_, 1))
    throw std::invalid_argument("Tape::evaluate: workspace was made for another tape");
  if (g >= num_groups() || outputs.size() != num_outputs(g))
    throw std::invalid_argument("Tape::evaluate: no group " + std::to_string(g) +
                                " or wrong number of outputs");
  double* r = ws.registers_.data();
  if (g == 0) {
    if (static_cast<long>(inputs.size()) <= max_input_)
      throw std::invalid_argument("Tape::evaluate: wrong number of inputs");
    std::copy_n(inputs.begin(), max_input_ + 1, r);
    ws.groups_done_ = -1;
  } else if (ws.groups_done_ < static_cast<int>(g) - 1) {
    throw std::logic_error("Tape::evaluate_group: group " + std::to_string(g) +
                           " needs groups 0.." + std::to_string(g - 1) + " evaluated first");
  }
  run_group(g, r);
  ws.groups_done_ = std::max(ws.groups_done_, static_cast<int>(g));
  const std::int32_t* o = outputs_.data() + group_outputs_[g];
  for (size_t k = 0; k < outputs.size(); ++k) outputs[k] = r[o[k]];
}

void Tape::evaluate(std::span<const double> inputs, std::span<double> outputs,
                    TapeWorkspace& ws) const {
  if (outputs.size() != outputs_.size())
    throw std::invalid_argument("Tape::evaluate: wrong number of inputs or outputs");
  for (size_t g = 0; g < num_groups(); ++g)
    evaluate_group(g, inputs, outputs.subspan(group_outputs_[g], num_outputs(g)), ws);
}

}  // namespace coordkit::problems
