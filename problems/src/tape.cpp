#include "coordkit/problems/tape.hpp"

#include <algorithm>
#include <functional>
#include <numeric>
#include <queue>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "op_eval.hpp"

namespace coordkit::problems {

namespace {

// One run of equal operators: a branch-free loop (the switch in eval_op folds away). Sequential:
// an instruction may read the result of an earlier one in the same run.
template <Op op>
void run_op(const double* r, double* out, const std::int32_t* a, const std::int32_t* b,
            std::int32_t n) {
  for (std::int32_t k = 0; k < n; ++k) out[k] = detail::eval_op(op, r[a[k]], r[b[k]]);
}

// A run whose operands advance by fixed strides and lie below its results (no instruction reads
// another of the run): no operand indices to load, and with unit or zero strides a loop the
// compiler vectorises. Each result is still the one operation on the same two values.
template <Op op>
void run_affine(const double* ra, const double* rb, double* __restrict out, std::int32_t sa,
                std::int32_t sb, std::int32_t n) {
  if (sa == 1 && sb == 1) {
    for (std::int32_t k = 0; k < n; ++k) out[k] = detail::eval_op(op, ra[k], rb[k]);
  } else if (sa == 1 && sb == 0) {
    const double b = *rb;
    for (std::int32_t k = 0; k < n; ++k) out[k] = detail::eval_op(op, ra[k], b);
  } else if (sa == 0 && sb == 1) {
    const double a = *ra;
    for (std::int32_t k = 0; k < n; ++k) out[k] = detail::eval_op(op, a, rb[k]);
  } else {
    for (std::int32_t k = 0; k < n; ++k) out[k] = detail::eval_op(op, ra[k * sa], rb[k * sb]);
  }
}

// Below this length a strided run saves less than its extra dispatch costs.
constexpr std::int32_t kMinAffineRun = 8;

// The shape of each node the tape needs (group_of >= 0; their operands are needed too): equal for
// nodes that apply the same operators to the same constants (a term's instances at each stage),
// numbered in order of first appearance. A run takes its instructions shape by shape, each
// shape in id order, so that the operands of a shape's instances are consecutive results of an
// earlier run or inputs at a fixed stride: strided runs (split_affine). Once per tape and only
// over its nodes: it was once per group over the whole graph, with an ordered map, which was a
// quarter of the compile time of a long product.
std::vector<int> node_shapes(const Graph& graph, const std::vector<int>& group_of) {
  struct Key {
    Op op;
    int a, b;
    double value;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const {
      size_t h = std::hash<double>()(k.value);
      for (const size_t part :
           {static_cast<size_t>(k.op), static_cast<size_t>(k.a), static_cast<size_t>(k.b)})
        h = h * 1000003u ^ part;
      return h;
    }
  };
  std::vector<int> shape(graph.size(), 0);
  std::unordered_map<Key, int, KeyHash> shapes;
  for (size_t id = 0; id < graph.size(); ++id) {
    if (group_of[id] < 0) continue;
    const GraphNode& n = graph.node(static_cast<NodeId>(id));
    const Key key = n.op == Op::Const   ? Key{n.op, 0, 0, n.value}
                    : n.op == Op::Input ? Key{n.op, 0, 0, 0.0}
                                        : Key{n.op, shape[static_cast<size_t>(n.a)],
                                              n.b >= 0 ? shape[static_cast<size_t>(n.b)] : -1, 0.0};
    shape[id] = shapes.emplace(key, static_cast<int>(shapes.size())).first->second;
  }
  return shape;
}

// Group g's instructions in an order that makes long runs of one operator: repeatedly the
// operator with the most ready instructions, and within it every instruction in id order, those
// that become ready on the way included (a run may read what it wrote earlier in the run: the
// interpreter's loop is sequential). Nodes of earlier groups count as computed. On a chain of
// alternating operators (the substituted form's states) this needs a fraction of the
// dispatches of a schedule by dependency level.
std::vector<NodeId> schedule(const Graph& graph, const std::vector<int>& shape,
                             const std::vector<int>& group_of, int g) {
  auto in_group = [&](NodeId id) {
    return id >= 0 && group_of[static_cast<size_t>(id)] == g && graph.node(id).op != Op::Const &&
           graph.node(id).op != Op::Input;
  };
  std::vector<NodeId> members;
  for (size_t id = 0; id < graph.size(); ++id)
    if (in_group(static_cast<NodeId>(id))) members.push_back(static_cast<NodeId>(id));
  // Unscheduled operands per member, and the members that read each member (compressed rows).
  std::vector<int> waiting(graph.size(), 0);
  std::vector<int> first_reader(graph.size() + 1, 0);
  auto operands = [&](NodeId id, auto&& visit) {
    const GraphNode& n = graph.node(id);
    if (in_group(n.a)) visit(n.a);
    if (n.b != n.a && in_group(n.b)) visit(n.b);
  };
  for (const NodeId id : members)
    operands(id, [&](NodeId c) {
      ++waiting[static_cast<size_t>(id)];
      ++first_reader[static_cast<size_t>(c) + 1];
    });
  for (size_t k = 1; k < first_reader.size(); ++k) first_reader[k] += first_reader[k - 1];
  std::vector<NodeId> readers(static_cast<size_t>(first_reader.back()));
  {
    std::vector<int> fill(first_reader.begin(), first_reader.end() - 1);
    for (const NodeId id : members)
      operands(
          id, [&](NodeId c) { readers[static_cast<size_t>(fill[static_cast<size_t>(c)]++)] = id; });
  }
  // Ready members per operator, by shape and then smallest id first.
  constexpr size_t kOps = static_cast<size_t>(Op::Gate) + 1;
  using Entry = std::pair<int, NodeId>;
  using MinHeap = std::priority_queue<Entry, std::vector<Entry>, std::greater<>>;
  std::vector<MinHeap> ready(kOps);
  auto make_ready = [&](NodeId id) {
    ready[static_cast<size_t>(graph.node(id).op)].push({shape[static_cast<size_t>(id)], id});
  };
  for (const NodeId id : members)
    if (waiting[static_cast<size_t>(id)] == 0) make_ready(id);
  std::vector<NodeId> order;
  order.reserve(members.size());
  while (order.size() < members.size()) {
    size_t op = 0;
    for (size_t o = 1; o < kOps; ++o)
      if (ready[o].size() > ready[op].size()) op = o;
    MinHeap& run = ready[op];
    while (!run.empty()) {
      const NodeId id = run.top().second;
      run.pop();
      order.push_back(id);
      for (int k = first_reader[static_cast<size_t>(id)];
           k < first_reader[static_cast<size_t>(id) + 1]; ++k) {
        const NodeId r = readers[static_cast<size_t>(k)];
        if (--waiting[static_cast<size_t>(r)] == 0) make_ready(r);
      }
    }
  }
  return order;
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

  const std::vector<int> shape = node_shapes(graph, group_of);
  for (size_t g = 0; g < groups.size(); ++g) {
    const std::vector<NodeId> code = schedule(graph, shape, group_of, static_cast<int>(g));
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
    split_affine(group_runs_.back());
    group_runs_.push_back(runs_.size());
    group_code_.push_back(a_.size());
    for (const NodeId id : groups[g]) outputs_.push_back(reg[static_cast<size_t>(id)]);
    split_outputs(group_outputs_.back());
    group_outputs_.push_back(outputs_.size());
    group_output_runs_.push_back(output_runs_.size());
  }
  num_registers_ = static_cast<size_t>(first_result_) + a_.size();
}

void Tape::split_affine(size_t first_run) {
  std::vector<Run> split;
  for (size_t r = first_run; r < runs_.size(); ++r) {
    const Run run = runs_[r];
    std::int32_t gather_begin = run.begin;
    auto close_gather = [&](std::int32_t end) {
      if (end > gather_begin) split.push_back({run.op, gather_begin, end});
    };
    std::int32_t k = run.begin;
    while (k < run.end) {
      // The longest strided stretch from k whose operands are all results of earlier runs or
      // inputs and constants.
      const std::int32_t out_begin = first_result_ + k;
      std::int32_t e = k + 1;
      if (a_[k] < out_begin && b_[k] < out_begin && k + 1 < run.end) {
        const std::int32_t sa = a_[k + 1] - a_[k], sb = b_[k + 1] - b_[k];
        while (e < run.end && a_[e] == a_[e - 1] + sa && b_[e] == b_[e - 1] + sb &&
               a_[e] < out_begin && b_[e] < out_begin)
          ++e;
        if (e - k >= kMinAffineRun) {
          close_gather(k);
          split.push_back({run.op, k, e, sa, sb});
          gather_begin = k = e;
          continue;
        }
      }
      ++k;
    }
    close_gather(run.end);
  }
  runs_.resize(first_run);
  runs_.insert(runs_.end(), split.begin(), split.end());
}

void Tape::split_outputs(size_t first) {
  // Hessians and Jacobians repeat a register along a row or read a stretch of registers at a
  // fixed stride (a stage-structured derivative): a fill, a block copy or a strided copy there,
  // the gather elsewhere.
  constexpr size_t kMinStretch = 16;
  size_t gather_begin = first, k = first;
  auto close_gather = [&](size_t end) {
    if (end > gather_begin) output_runs_.push_back({gather_begin, end, OutputRun::kGather});
  };
  while (k < outputs_.size()) {
    size_t e = k + 1;
    const std::int32_t step = e < outputs_.size() ? outputs_[e] - outputs_[k] : 0;
    while (e < outputs_.size() && outputs_[e] == outputs_[e - 1] + step) ++e;
    if (e - k >= kMinStretch) {
      close_gather(k);
      output_runs_.push_back({k, e, step});
      gather_begin = k = e;
    } else {
      ++k;
    }
  }
  close_gather(outputs_.size());
}

size_t Tape::num_strided_instructions() const {
  size_t n = 0;
  for (const Run& run : runs_)
    if (run.stride_a != Run::kGather) n += static_cast<size_t>(run.end - run.begin);
  return n;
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
    const bool affine = run.stride_a != Run::kGather;
    switch (run.op) {
#define COORDKIT_TAPE_CASE(OP)                                                    \
  case Op::OP:                                                                    \
    if (affine)                                                                   \
      run_affine<Op::OP>(r + a[0], r + b[0], out, run.stride_a, run.stride_b, n); \
    else                                                                          \
      run_op<Op::OP>(r, out, a, b, n);                                            \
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
  const size_t first = group_outputs_[g];
  for (size_t k = group_output_runs_[g]; k < group_output_runs_[g + 1]; ++k) {
    const OutputRun& run = output_runs_[k];
    double* out = outputs.data() + (run.begin - first);
    const size_t n = run.end - run.begin;
    if (run.stride == 0) {
      std::fill_n(out, n, r[outputs_[run.begin]]);
    } else if (run.stride == 1) {
      std::copy_n(r + outputs_[run.begin], n, out);
    } else if (run.stride == OutputRun::kGather) {
      const std::int32_t* o = outputs_.data() + run.begin;
      for (size_t i = 0; i < n; ++i) out[i] = r[o[i]];
    } else {
      const double* src = r + outputs_[run.begin];
      const std::ptrdiff_t stride = run.stride;
      for (size_t i = 0; i < n; ++i) out[i] = src[static_cast<std::ptrdiff_t>(i) * stride];
    }
  }
}

void Tape::evaluate(std::span<const double> inputs, std::span<double> outputs,
                    TapeWorkspace& ws) const {
  if (outputs.size() != outputs_.size())
    throw std::invalid_argument("Tape::evaluate: wrong number of inputs or outputs");
  for (size_t g = 0; g < num_groups(); ++g)
    evaluate_group(g, inputs, outputs.subspan(group_outputs_[g], num_outputs(g)), ws);
}

}  // namespace coordkit::problems
