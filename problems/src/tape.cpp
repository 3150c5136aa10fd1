#include "coordkit/problems/tape.hpp"

#include <algorithm>
#include <cstring>
#include <functional>
#include <numeric>
#include <queue>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "op_eval.hpp"

namespace coordkit::problems {

namespace {

using detail::TapeOutputRun;
using detail::TapeRun;

// One run of equal operators: a branch-free loop (the switch in eval_op folds away). Sequential:
// an instruction may read the result of an earlier one in the same run.
template <Op op>
[[gnu::always_inline]] inline void run_op(const double* r, double* out, const std::int32_t* a,
                                          const std::int32_t* b, std::int32_t n) {
  for (std::int32_t k = 0; k < n; ++k) out[k] = detail::eval_op(op, r[a[k]], r[b[k]]);
}

// A run whose operands advance by fixed strides and lie below its results (no instruction reads
// another of the run): no operand indices to load, and with unit or zero strides a loop the
// compiler vectorises. Each result is still the one operation on the same two values.
template <Op op>
[[gnu::always_inline]] inline void run_affine(const double* ra, const double* rb,
                                              double* __restrict out, std::int32_t sa,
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

// A chain: each instruction after the first reads the previous result as operand a (chain_a) or
// b. The value is carried in a register: reloading it from the store just made costs a
// store-to-load forwarding on top of the operation, about three times the operation's latency.
template <Op op, bool chain_a>
[[gnu::always_inline]] inline void run_chain(const double* r, double* out, const std::int32_t* a,
                                             const std::int32_t* b, std::int32_t n) {
  double last = detail::eval_op(op, r[a[0]], r[b[0]]);
  out[0] = last;
  for (std::int32_t k = 1; k < n; ++k) {
    last = chain_a ? detail::eval_op(op, last, r[b[k]]) : detail::eval_op(op, r[a[k]], last);
    out[k] = last;
  }
}

// Below this length a strided run saves less than its extra dispatch costs.
constexpr std::int32_t kMinAffineRun = 8;
// A chain of this length saves about a dispatch's cost.
constexpr std::int32_t kMinChain = 5;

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
  std::vector<int> instances;  // members per shape
  for (const NodeId id : members) {
    const auto s = static_cast<size_t>(shape[static_cast<size_t>(id)]);
    if (s >= instances.size()) instances.resize(s + 1, 0);
    ++instances[s];
  }
  // The longest chain of one operator from each member on, through its readers (ids are in
  // dependency order, so readers come later).
  std::vector<int> chain_from(graph.size(), 0);
  for (auto m = members.rbegin(); m != members.rend(); ++m) {
    int longest = 0;
    const Op op = graph.node(*m).op;
    for (int k = first_reader[static_cast<size_t>(*m)];
         k < first_reader[static_cast<size_t>(*m) + 1]; ++k) {
      const NodeId r = readers[static_cast<size_t>(k)];
      if (graph.node(r).op == op) longest = std::max(longest, chain_from[static_cast<size_t>(r)]);
    }
    chain_from[static_cast<size_t>(*m)] = longest + 1;
  }
  std::vector<NodeId> order;
  order.reserve(members.size());
  while (order.size() < members.size()) {
    size_t op = 0;
    for (size_t o = 1; o < kOps; ++o)
      if (ready[o].size() > ready[op].size()) op = o;
    MinHeap& run = ready[op];
    // Of the readers that the instruction just scheduled makes ready, the one with this run's
    // operator that continues the longest chain comes next, if the chain reaches kMinChain and
    // its shape has too few instances to make a strided run: a chain (a suffix sum) then lies
    // in consecutive instructions. Instances of a term at many stages stay together in shape
    // order instead, one strided run per step of their chains.
    NodeId chained = -1;
    int length = 0;  // of the chain that ends with the instruction scheduled
    while (chained >= 0 || !run.empty()) {
      NodeId id = chained;
      if (id >= 0) {
        ++length;
      } else {
        id = run.top().second;
        run.pop();
        length = 1;
      }
      chained = -1;
      order.push_back(id);
      for (int k = first_reader[static_cast<size_t>(id)];
           k < first_reader[static_cast<size_t>(id) + 1]; ++k) {
        const NodeId r = readers[static_cast<size_t>(k)];
        if (--waiting[static_cast<size_t>(r)] != 0) continue;
        const auto ri = static_cast<size_t>(r);
        const bool continues = static_cast<size_t>(graph.node(r).op) == op &&
                               length + chain_from[ri] >= kMinChain &&
                               instances[static_cast<size_t>(shape[ri])] < kMinAffineRun;
        if (continues &&
            (chained < 0 || chain_from[ri] > chain_from[static_cast<size_t>(chained)])) {
          if (chained >= 0) make_ready(chained);
          chained = r;
        } else {
          make_ready(r);
        }
      }
    }
  }
  return order;
}

// The interpreter's loops, compiled for AVX-512, AVX2 and the baseline and chosen at load time
// (wider stores for the fills and copies of Hessians, wider strided runs). Every operation is one
// IEEE operation on the same two values in every clone (this file is compiled with
// -ffp-contract=off), so every clone gives the same bits.
#if defined(__SANITIZE_THREAD__)
#define COORDKIT_TAPE_CLONES
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define COORDKIT_TAPE_CLONES
#endif
#endif
#ifndef COORDKIT_TAPE_CLONES  // TSan cannot run the clones' load-time resolver (linear_solver.cpp)
#define COORDKIT_TAPE_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#endif

COORDKIT_TAPE_CLONES void run_code(const TapeRun* run, const TapeRun* last,
                                   const std::int32_t* a_all, const std::int32_t* b_all, double* r,
                                   std::int32_t first_result) {
  for (; run != last; ++run) {
    double* out = r + first_result + run->begin;
    const std::int32_t* a = a_all + run->begin;
    const std::int32_t* b = b_all + run->begin;
    const std::int32_t h = run->head, n = run->end - run->begin - h;
    const bool chain_a = run->stride_a == TapeRun::kChain,
               chain_b = run->stride_b == TapeRun::kChain;
    const bool affine = !chain_a && !chain_b && run->stride_a != TapeRun::kGather;
    switch (run->op) {
#define COORDKIT_TAPE_CASE(OP)                                                          \
  case Op::OP:                                                                          \
    if (h > 0) run_op<Op::OP>(r, out, a, b, h);                                         \
    if (affine)                                                                         \
      run_affine<Op::OP>(r + a[h], r + b[h], out + h, run->stride_a, run->stride_b, n); \
    else if (chain_a)                                                                   \
      run_chain<Op::OP, true>(r, out + h, a + h, b + h, n);                             \
    else if (chain_b)                                                                   \
      run_chain<Op::OP, false>(r, out + h, a + h, b + h, n);                            \
    else                                                                                \
      run_op<Op::OP>(r, out + h, a + h, b + h, n);                                      \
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

// Outputs [first, ...) of the runs [run, last) into out (output `first` at out[0]).
COORDKIT_TAPE_CLONES void copy_outputs(const TapeOutputRun* run, const TapeOutputRun* last,
                                       const std::int32_t* outputs, size_t first, const double* r,
                                       double* out_all) {
  for (; run != last; ++run) {
    double* out = out_all + (run->begin - first);
    const std::int32_t* o = outputs + run->begin;
#pragma GCC unroll 4
    for (size_t i = 0; i < run->head; ++i) out[i] = r[o[i]];
    const size_t n = run->end - run->begin - run->head;
    if (n == 0) continue;  // gathered outputs only
    out += run->head;
    o += run->head;
    const double* src = r + *o;
    if (run->stride == 0) {
      const double v = *src;
      for (size_t i = 0; i < n; ++i) out[i] = v;
    } else if (run->stride == 1) {
      for (size_t i = 0; i < n; ++i) out[i] = src[i];
    } else if (run->stride == -1) {  // a suffix sum's stages read backwards
      for (size_t i = 0; i < n; ++i) out[i] = *(src - i);
    } else {
      const std::ptrdiff_t stride = run->stride;
      for (size_t i = 0; i < n; ++i) out[i] = src[static_cast<std::ptrdiff_t>(i) * stride];
    }
  }
}

}  // namespace

// The cone of `outputs` (every node their values need), visited once each; `visit` returns false
// to stop at a node (its operands are not visited then).
template <class Visit>
void visit_cone(const Graph& graph, const std::vector<NodeId>& outputs, Visit&& visit) {
  std::vector<NodeId> stack(outputs.begin(), outputs.end());
  while (!stack.empty()) {
    const NodeId id = stack.back();
    stack.pop_back();
    if (!visit(id)) continue;
    const GraphNode& n = graph.node(id);
    if (n.op == Op::Const || n.op == Op::Input) continue;
    stack.push_back(n.a);
    if (n.b >= 0) stack.push_back(n.b);
  }
}

Tape::Tape(const Graph& graph, const std::vector<NodeId>& outputs) {
  *this = grouped(graph, {outputs});
}

Tape Tape::grouped(const Graph& graph, const std::vector<std::vector<NodeId>>& groups) {
  // The group of each node: the first group whose outputs need it.
  std::vector<int> group_of(graph.size(), -1);
  std::vector<std::uint64_t> needs;
  for (size_t g = 0; g < groups.size(); ++g) {
    visit_cone(graph, groups[g], [&](NodeId id) {
      int& group = group_of[static_cast<size_t>(id)];
      if (group >= 0) return false;
      group = static_cast<int>(g);
      return true;
    });
    needs.push_back(g == 0 ? 0 : (std::uint64_t{1} << g) - 1);
  }
  Tape t;
  t.build(graph, groups, group_of, std::move(needs));
  return t;
}

Tape Tape::sharing(const Graph& graph, const std::vector<std::vector<NodeId>>& sets) {
  // Each node in the cone of exactly one set goes to that set's group, the others to group 0.
  std::vector<int> group_of(graph.size(), -1);
  for (size_t k = 0; k < sets.size(); ++k)
    visit_cone(graph, sets[k], [&](NodeId id) {
      int& group = group_of[static_cast<size_t>(id)];
      const int mine = static_cast<int>(k) + 1;
      if (group == mine || group == 0) return false;
      group = group < 0 ? mine : 0;
      return true;
    });
  std::vector<std::vector<NodeId>> groups{{}};
  groups.insert(groups.end(), sets.begin(), sets.end());
  std::vector<std::uint64_t> needs(groups.size(), 1);
  needs[0] = 0;
  Tape t;
  t.build(graph, groups, group_of, std::move(needs));
  return t;
}

void Tape::build(const Graph& graph, const std::vector<std::vector<NodeId>>& groups,
                 const std::vector<int>& group_of, std::vector<std::uint64_t> needs) {
  if (groups.size() > 64) throw std::invalid_argument("Tape: more than 64 groups");
  requires_ = std::move(needs);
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
    std::pair<int, int> reads{INT_MAX, -1};
    for (size_t k = static_cast<size_t>(base); k < a_.size(); ++k)
      for (const std::int32_t operand : {a_[k], b_[k]})
        if (operand <= max_input_)
          reads = {std::min(reads.first, operand), std::max(reads.second, operand)};
    reads_.push_back(reads);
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
  std::vector<TapeRun> split;
  // Instruction k reads instruction k - 1's result as operand a (chained_a) or b.
  auto chained_a = [&](std::int32_t k) { return a_[k] == first_result_ + k - 1; };
  auto chained_b = [&](std::int32_t k) { return b_[k] == first_result_ + k - 1; };
  for (size_t r = first_run; r < runs_.size(); ++r) {
    const TapeRun run = runs_[r];
    std::int32_t gather_begin = run.begin;  // gathered instructions [gather_begin, k) pending
    // A strided stretch or chain [k, e), led by the pending gathered instructions (one dispatch
    // for both: short tapes have many single instructions before a stretch).
    auto emit = [&](std::int32_t k, std::int32_t e, std::int32_t sa, std::int32_t sb) {
      split.push_back({run.op, gather_begin, e, sa, sb, k - gather_begin});
      gather_begin = e;
    };
    // The pending gathered instructions up to `end`: chains of kMinChain or more apart.
    auto close_gather = [&](std::int32_t end) {
      std::int32_t k = gather_begin;
      while (k < end) {
        std::int32_t e = k + 1;
        const bool on_a = e < end && chained_a(e);
        const auto chained = [&](std::int32_t i) { return on_a ? chained_a(i) : chained_b(i); };
        while (e < end && chained(e)) ++e;
        if (e - k >= kMinChain)
          emit(k, e, on_a ? TapeRun::kChain : TapeRun::kGather,
               on_a ? TapeRun::kGather : TapeRun::kChain);
        k = e;
      }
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
          emit(k, e, sa, sb);
          k = e;
          continue;
        }
      }
      ++k;
    }
    close_gather(run.end);
    if (run.end > gather_begin) split.push_back({run.op, gather_begin, run.end});
  }
  runs_.resize(first_run);
  runs_.insert(runs_.end(), split.begin(), split.end());
}

void Tape::split_outputs(size_t first) {
  // Hessians and Jacobians repeat a register along a row or read a stretch of registers at a
  // fixed stride (a stage-structured derivative): a fill, a block copy or a strided copy there,
  // the gather elsewhere.
  constexpr size_t kMinStretch = 8;
  // The gathered outputs [gather_begin, k) lead the stretch that follows them (one dispatch).
  size_t gather_begin = first, k = first;
  while (k < outputs_.size()) {
    size_t e = k + 1;
    const std::int32_t step = e < outputs_.size() ? outputs_[e] - outputs_[k] : 0;
    while (e < outputs_.size() && outputs_[e] == outputs_[e - 1] + step) ++e;
    if (e - k >= kMinStretch) {
      output_runs_.push_back({gather_begin, e, step, k - gather_begin});
      gather_begin = k = e;
    } else {
      ++k;
    }
  }
  if (outputs_.size() > gather_begin)  // the rest gathered: all head
    output_runs_.push_back(
        {gather_begin, outputs_.size(), TapeOutputRun::kGather, outputs_.size() - gather_begin});
}

namespace {
bool chained(const TapeRun& run) {
  return run.stride_a == TapeRun::kChain || run.stride_b == TapeRun::kChain;
}
bool strided(const TapeRun& run) { return !chained(run) && run.stride_a != TapeRun::kGather; }
// The instructions after the heads of the runs that `kind` selects.
template <class Kind>
size_t instructions(const std::vector<TapeRun>& runs, Kind kind) {
  size_t n = 0;
  for (const TapeRun& run : runs)
    if (kind(run)) n += static_cast<size_t>(run.end - run.begin - run.head);
  return n;
}
}  // namespace

size_t Tape::num_strided_instructions() const { return instructions(runs_, strided); }
size_t Tape::num_chained_instructions() const { return instructions(runs_, chained); }

TapeWorkspace Tape::make_workspace() const {
  TapeWorkspace ws;
  ws.registers_.assign(std::max<size_t>(num_registers_, 1), 0.0);
  for (const auto& [r, v] : constants_) ws.registers_[static_cast<size_t>(r)] = v;
  return ws;
}

void Tape::set_inputs(size_t first_slot, std::span<const double> values, TapeWorkspace& ws) const {
  if (ws.registers_.size() != std::max<size_t>(num_registers_, 1))
    throw std::invalid_argument("Tape::set_inputs: workspace was made for another tape");
  const auto slots = static_cast<size_t>(max_input_ + 1);  // the tape reads no slot beyond
  values = values.first(first_slot >= slots ? 0 : std::min(values.size(), slots - first_slot));
  double* r = ws.registers_.data() + first_slot;
  if (values.empty() || std::memcmp(r, values.data(), values.size() * sizeof(double)) == 0) return;
  std::copy(values.begin(), values.end(), r);
  // The groups that read a changed slot: each group reads one range of slots, so the changed
  // range is enough (a finer test would cost a pass over the values).
  const auto first = static_cast<int>(first_slot),
             last = first + static_cast<int>(values.size()) - 1;
  std::uint64_t stale = 0;
  for (size_t g = 0; g < reads_.size(); ++g)
    if (reads_[g].first <= last && reads_[g].second >= first) stale |= std::uint64_t{1} << g;
  for (size_t g = 0; g < requires_.size(); ++g)  // requirements point to earlier groups
    if (requires_[g] & stale) stale |= std::uint64_t{1} << g;
  ws.done_ &= ~stale;
}

void Tape::compute(size_t g, double* r) const {
  run_code(runs_.data() + group_runs_[g], runs_.data() + group_runs_[g + 1], a_.data(), b_.data(),
           r, first_result_);
}

void Tape::run(size_t g, std::span<double> outputs, TapeWorkspace& ws) const {
  if (ws.registers_.size() != std::max<size_t>(num_registers_, 1))
    throw std::invalid_argument("Tape::run: workspace was made for another tape");
  if (g >= num_groups() || outputs.size() != num_outputs(g))
    throw std::invalid_argument("Tape::run: no group " + std::to_string(g) +
                                " or wrong number of outputs");
  double* r = ws.registers_.data();
  const std::uint64_t needed = requires_[g] | std::uint64_t{1} << g;
  for (size_t k = 0; k <= g; ++k)
    if ((needed >> k & 1) && !(ws.done_ >> k & 1)) {
      compute(k, r);
      ws.done_ |= std::uint64_t{1} << k;
    }
  copy_outputs(output_runs_.data() + group_output_runs_[g],
               output_runs_.data() + group_output_runs_[g + 1], outputs_.data(), group_outputs_[g],
               r, outputs.data());
}

void Tape::evaluate_group(size_t g, std::span<const double> inputs, std::span<double> outputs,
                          TapeWorkspace& ws) const {
  if (g == 0) {
    if (static_cast<long>(inputs.size()) <= max_input_)
      throw std::invalid_argument("Tape::evaluate: wrong number of inputs");
    set_inputs(0, inputs.first(static_cast<size_t>(max_input_ + 1)), ws);
  } else if (g < num_groups() && (requires_[g] & ~ws.done_) != 0) {
    throw std::logic_error("Tape::evaluate_group: group " + std::to_string(g) +
                           " needs the groups it needs evaluated first");
  }
  run(g, outputs, ws);
}

void Tape::evaluate(std::span<const double> inputs, std::span<double> outputs,
                    TapeWorkspace& ws) const {
  if (outputs.size() != outputs_.size() || static_cast<long>(inputs.size()) <= max_input_)
    throw std::invalid_argument("Tape::evaluate: wrong number of inputs or outputs");
  set_inputs(0, inputs.first(static_cast<size_t>(max_input_ + 1)), ws);
  for (size_t g = 0; g < num_groups(); ++g)
    run(g, outputs.subspan(group_outputs_[g], num_outputs(g)), ws);
}

}  // namespace coordkit::problems
