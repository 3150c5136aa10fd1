#include "coordkit/problems/graph.hpp"

#include <algorithm>
#include <cstring>

#include "op_eval.hpp"

namespace coordkit::problems {

namespace {
std::uint64_t bits_of(double v) {
  if (v == 0.0) v = 0.0;  // -0 and +0 are one constant
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
bool commutative(Op op) {
  return op == Op::Add || op == Op::Mul || op == Op::Hypot || op == Op::Min || op == Op::Max;
}
}  // namespace

size_t Graph::KeyHash::operator()(const Key& k) const {
  std::uint64_t h = static_cast<std::uint64_t>(k.op) * 0x9E3779B97F4A7C15ull;
  h ^= (static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.a)) + 0x7F4A7C15ull) + (h << 6) +
       (h >> 2);
  h ^= (static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.b)) + 0x9E3779B9ull) + (h << 6) +
       (h >> 2);
  h ^= k.bits + (h << 6) + (h >> 2);
  return static_cast<size_t>(h);
}

Graph::Graph() {
  zero_ = constant(0.0);
  one_ = constant(1.0);
}

NodeId Graph::intern(const GraphNode& n) {
  const Key key{n.op, n.a, n.b, n.op == Op::Const ? bits_of(n.value) : 0};
  auto it = index_.find(key);
  if (it != index_.end()) return it->second;
  const auto id = static_cast<NodeId>(nodes_.size());
  nodes_.push_back(n);
  index_.emplace(key, id);
  return id;
}

NodeId Graph::constant(double v) {
  GraphNode n;
  n.op = Op::Const;
  n.value = v == 0.0 ? 0.0 : v;
  return intern(n);
}

NodeId Graph::input(int slot) {
  GraphNode n;
  n.op = Op::Input;
  n.a = slot;
  return intern(n);
}

NodeId Graph::make(Op op, NodeId a, NodeId b) {
  return arity(op) == 1 ? unary(op, a) : binary(op, a, b);
}

NodeId Graph::unary(Op op, NodeId a) {
  const GraphNode& na = node(a);
  if (na.op == Op::Const) return constant(detail::eval_op(op, na.value, 0.0));
  if (op == Op::Neg && na.op == Op::Neg) return na.a;
  if (op == Op::Sq && na.op == Op::Neg) return unary(Op::Sq, na.a);
  if (op == Op::Sign && (na.op == Op::Exp || na.op == Op::Sqrt)) return one_;
  GraphNode n;
  n.op = op;
  n.a = a;
  return intern(n);
}

NodeId Graph::binary(Op op, NodeId a, NodeId b) {
  if (is_constant(a) && is_constant(b))
    return constant(detail::eval_op(op, node(a).value, node(b).value));
  // Constants first, then by id: one representative per commutative pair.
  if (commutative(op) && (is_constant(b) || (!is_constant(a) && a > b))) std::swap(a, b);
  switch (op) {
    case Op::Add:
      if (is_constant(a, 0.0)) return b;
      if (node(b).op == Op::Neg) return binary(Op::Sub, a, node(b).a);
      if (node(a).op == Op::Neg) return binary(Op::Sub, b, node(a).a);
      break;
    case Op::Sub:
      if (is_constant(b, 0.0)) return a;
      if (is_constant(a, 0.0)) return unary(Op::Neg, b);
      if (a == b) return zero_;
      if (node(b).op == Op::Neg) return binary(Op::Add, a, node(b).a);
      if (node(a).op == Op::Neg) return unary(Op::Neg, binary(Op::Add, node(a).a, b));
      // One of a - b and b - a, the other its negative (the operand with the smaller id first).
      if (a > b && !is_constant(a) && !is_constant(b)) return unary(Op::Neg, binary(Op::Sub, b, a));
      break;
    case Op::Mul:
      if (is_constant(a, 0.0)) return zero_;
      if (is_constant(a, 1.0)) return b;
      if (is_constant(a, -1.0)) return unary(Op::Neg, b);
      if (is_constant(a) && node(b).op == Op::Mul && is_constant(node(b).a))
        return binary(Op::Mul, constant(node(a).value * node(node(b).a).value), node(b).b);
      if (is_constant(a) && node(a).value < 0.0)
        return unary(Op::Neg, binary(Op::Mul, constant(-node(a).value), b));
      if (is_constant(a) && node(b).op == Op::Neg)
        return unary(Op::Neg, binary(Op::Mul, a, node(b).a));
      if (a == b) return unary(Op::Sq, a);
      // Hoist negations so that they meet and cancel: (-a) b = -(a b).
      if (node(a).op == Op::Neg) return unary(Op::Neg, binary(Op::Mul, node(a).a, b));
      if (node(b).op == Op::Neg) return unary(Op::Neg, binary(Op::Mul, a, node(b).a));
      break;
    case Op::Div:
      if (is_constant(a, 0.0)) return zero_;
      if (is_constant(b, 1.0)) return a;
      if (is_constant(b, -1.0)) return unary(Op::Neg, a);
      if (node(a).op == Op::Neg) return unary(Op::Neg, binary(Op::Div, node(a).a, b));
      if (node(b).op == Op::Neg) return unary(Op::Neg, binary(Op::Div, a, node(b).a));
      if (is_constant(a) && node(a).value < 0.0)
        return unary(Op::Neg, binary(Op::Div, constant(-node(a).value), b));
      if (is_constant(b) && node(b).value < 0.0)
        return unary(Op::Neg, binary(Op::Div, a, constant(-node(b).value)));
      break;
    case Op::Gate:
      if (is_constant(a)) return node(a).value == 0.0 ? zero_ : binary(Op::Mul, a, b);
      if (is_constant(b, 0.0)) return zero_;
      if (node(b).op == Op::Neg) return unary(Op::Neg, binary(Op::Gate, a, node(b).a));
      break;
    case Op::Pow:
      if (is_constant(b, 0.0)) return one_;
      if (is_constant(b, 1.0)) return a;
      if (is_constant(b, 2.0)) return unary(Op::Sq, a);
      if (is_constant(b, 0.5)) return unary(Op::Sqrt, a);
      break;
    default:
      break;
  }
  GraphNode n;
  n.op = op;
  n.a = a;
  n.b = b;
  return intern(n);
}

NodeId Graph::sum(std::vector<NodeId> terms) {
  if (terms.empty()) return zero_;
  while (terms.size() > 1) {
    std::vector<NodeId> next;
    next.reserve((terms.size() + 1) / 2);
    for (size_t i = 0; i + 1 < terms.size(); i += 2) next.push_back(add(terms[i], terms[i + 1]));
    if (terms.size() % 2) next.push_back(terms.back());
    terms.swap(next);
  }
  return terms.front();
}

// ---------------------------------------------------------------------------------------------

void Differentiator::accumulate(NodeId child, NodeId contribution) {
  if (g_.is_constant(contribution, 0.0)) return;
  NodeId& slot = adjoint_[static_cast<size_t>(child)];
  if (slot < 0) {
    slot = contribution;
    touched_.push_back(child);
  } else {
    slot = g_.add(slot, contribution);
  }
}

void Differentiator::push_adjoint(NodeId id, NodeId adj) {
  // Copy: the graph grows below, which may move its storage.
  const GraphNode n = g_.node(id);
  Graph& g = g_;
  const NodeId a = n.a, b = n.b;
  switch (n.op) {
    case Op::Const:
    case Op::Input:
    case Op::Sign:
    case Op::Le:
      return;
    case Op::Add:
      accumulate(a, adj);
      accumulate(b, adj);
      return;
    case Op::Sub:
      accumulate(a, adj);
      accumulate(b, g.neg(adj));
      return;
    case Op::Mul:
      accumulate(a, g.mul(adj, b));
      accumulate(b, g.mul(adj, a));
      return;
    case Op::Div:
      accumulate(a, g.div(adj, b));
      accumulate(b, g.neg(g.div(g.mul(adj, id), b)));
      return;
    case Op::Pow:
      if (g.is_constant(b)) {
        const double c = g.node(b).value;
        accumulate(a, g.mul(adj, g.mul(b, g.binary(Op::Pow, a, g.constant(c - 1.0)))));
      } else {
        accumulate(a, g.mul(adj, g.mul(b, g.binary(Op::Pow, a, g.sub(b, g.one())))));
        accumulate(b, g.mul(adj, g.mul(g.unary(Op::Log, a), id)));
      }
      return;
    case Op::Neg:
      accumulate(a, g.neg(adj));
      return;
    case Op::Exp:
      accumulate(a, g.mul(adj, id));
      return;
    case Op::Log:
      accumulate(a, g.div(adj, a));
      return;
    case Op::Sqrt:
      accumulate(a, g.div(g.mul(g.constant(0.5), adj), id));
      return;
    case Op::Sin:
      accumulate(a, g.mul(adj, g.unary(Op::Cos, a)));
      return;
    case Op::Cos:
      accumulate(a, g.neg(g.mul(adj, g.unary(Op::Sin, a))));
      return;
    case Op::Tan:
      accumulate(a, g.mul(adj, g.add(g.one(), g.unary(Op::Sq, id))));
      return;
    case Op::Tanh:
      accumulate(a, g.mul(adj, g.sub(g.one(), g.unary(Op::Sq, id))));
      return;
    case Op::Atan:
      accumulate(a, g.div(adj, g.add(g.one(), g.unary(Op::Sq, a))));
      return;
    case Op::Atan2: {
      const NodeId r2 = g.add(g.unary(Op::Sq, a), g.unary(Op::Sq, b));
      accumulate(a, g.div(g.mul(adj, b), r2));
      accumulate(b, g.neg(g.div(g.mul(adj, a), r2)));
      return;
    }
    case Op::Sinh:
      accumulate(a, g.mul(adj, g.unary(Op::Cosh, a)));
      return;
    case Op::Cosh:
      accumulate(a, g.mul(adj, g.unary(Op::Sinh, a)));
      return;
    case Op::Sq:
      accumulate(a, g.mul(adj, g.mul(g.constant(2.0), a)));
      return;
    case Op::Hypot: {
      // (a, b) / hypot(a, b); at (0, 0) the element 0 of the generalised gradient (the unit
      // disc): the divisor is hypot + 1 there, where the numerators vanish.
      const NodeId safe = g.add(id, g.binary(Op::Le, id, g.zero()));
      accumulate(a, g.div(g.mul(adj, a), safe));
      accumulate(b, g.div(g.mul(adj, b), safe));
      return;
    }
    case Op::Abs:
      accumulate(a, g.binary(Op::Gate, g.unary(Op::Sign, a), adj));
      return;
    case Op::Min: {
      const NodeId first = g.binary(Op::Le, a, b);
      accumulate(a, g.binary(Op::Gate, first, adj));
      accumulate(b, g.binary(Op::Gate, g.sub(g.one(), first), adj));
      return;
    }
    case Op::Max: {
      const NodeId first = g.binary(Op::Le, b, a);
      accumulate(a, g.binary(Op::Gate, first, adj));
      accumulate(b, g.binary(Op::Gate, g.sub(g.one(), first), adj));
      return;
    }
    case Op::Gate:  // the branch factor a is piecewise constant
      accumulate(b, g.binary(Op::Gate, a, adj));
      return;
  }
}

std::vector<std::pair<int, NodeId>> Differentiator::gradient(NodeId root) {
  // The cone of `root`: node ids are topologically ordered (children before parents).
  std::vector<NodeId> cone;
  {
    if (mark_.size() < g_.size()) mark_.resize(g_.size(), 0);
    ++stamp_;
    std::vector<NodeId> stack{root};
    while (!stack.empty()) {
      const NodeId id = stack.back();
      stack.pop_back();
      if (mark_[static_cast<size_t>(id)] == stamp_) continue;
      mark_[static_cast<size_t>(id)] = stamp_;
      cone.push_back(id);
      const GraphNode& n = g_.node(id);
      if (n.op == Op::Const || n.op == Op::Input) continue;
      stack.push_back(n.a);
      if (n.b >= 0) stack.push_back(n.b);
    }
  }
  std::sort(cone.begin(), cone.end(), std::greater<>());
  if (adjoint_.size() < g_.size()) adjoint_.resize(g_.size(), -1);
  accumulate(root, g_.one());
  std::vector<std::pair<int, NodeId>> result;
  for (const NodeId id : cone) {
    const NodeId adj = adjoint_[static_cast<size_t>(id)];
    if (adj < 0) continue;
    if (g_.node(id).op == Op::Input) {
      result.emplace_back(g_.node(id).a, adj);
    } else {
      push_adjoint(id, adj);
    }
  }
  for (const NodeId id : touched_) adjoint_[static_cast<size_t>(id)] = -1;
  touched_.clear();
  std::sort(result.begin(), result.end());
  return result;
}

}  // namespace coordkit::problems
