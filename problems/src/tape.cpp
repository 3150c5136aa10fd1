#include "coordkit/problems/tape.hpp"

#include <algorithm>
#include <cassert>
#include <stdexcept>

#include "op_eval.hpp"

namespace coordkit::problems {

Tape::Tape(const Graph& graph, const std::vector<NodeId>& outputs) {
  // Mark the cone of the outputs; ids are topologically ordered, so a sweep in id order is a
  // valid evaluation order.
  std::vector<char> needed(graph.size(), 0);
  std::vector<NodeId> stack(outputs.begin(), outputs.end());
  while (!stack.empty()) {
    const NodeId id = stack.back();
    stack.pop_back();
    if (needed[static_cast<size_t>(id)]) continue;
    needed[static_cast<size_t>(id)] = 1;
    const GraphNode& n = graph.node(id);
    if (n.op == Op::Const || n.op == Op::Input) continue;
    stack.push_back(n.a);
    if (n.b >= 0) stack.push_back(n.b);
  }
  // Registers: the inputs first (copied in one block per evaluation, no instruction each), then
  // constants (loaded once into the workspace), then one per computed node in order.
  for (size_t id = 0; id < graph.size(); ++id)
    if (needed[id] && graph.node(static_cast<NodeId>(id)).op == Op::Input)
      max_input_ = std::max(max_input_, graph.node(static_cast<NodeId>(id)).a);
  std::vector<std::int32_t> reg(graph.size(), -1);
  std::int32_t next = max_input_ + 1;
  for (size_t id = 0; id < graph.size(); ++id) {
    if (!needed[id]) continue;
    const GraphNode& n = graph.node(static_cast<NodeId>(id));
    if (n.op == Op::Input) {
      reg[id] = n.a;
      continue;
    }
    reg[id] = next;
    if (n.op == Op::Const) {
      constants_.emplace_back(next, n.value);
    } else {
      code_.push_back({n.op, next, reg[static_cast<size_t>(n.a)],
                       n.b >= 0 ? reg[static_cast<size_t>(n.b)] : 0});
    }
    ++next;
  }
  num_registers_ = static_cast<size_t>(next);
  outputs_.reserve(outputs.size());
  for (const NodeId id : outputs) outputs_.push_back(reg[static_cast<size_t>(id)]);
}

TapeWorkspace Tape::make_workspace() const {
  TapeWorkspace ws;
  ws.registers_.assign(num_registers_, 0.0);
  for (const auto& [r, v] : constants_) ws.registers_[static_cast<size_t>(r)] = v;
  return ws;
}

void Tape::evaluate(std::span<const double> inputs, std::span<double> outputs,
                    TapeWorkspace& ws) const {
  if (ws.registers_.size() != num_registers_)
    throw std::invalid_argument("Tape::evaluate: workspace was made for another tape");
  if (static_cast<long>(inputs.size()) <= max_input_ || outputs.size() != outputs_.size())
    throw std::invalid_argument("Tape::evaluate: wrong number of inputs or outputs");
  double* r = ws.registers_.data();
  std::copy_n(inputs.begin(), max_input_ + 1, r);
  // One switch: eval_op is inlined into a single jump table.
  for (const Instr& in : code_) r[in.dst] = detail::eval_op(in.op, r[in.a], r[in.b]);
  for (size_t k = 0; k < outputs_.size(); ++k) outputs[k] = r[outputs_[k]];
}

}  // namespace coordkit::problems
