#pragma once
// A hash-consed expression DAG over numbered inputs. Building a node that already exists returns
// the existing one (common-subexpression elimination) and algebraic identities with constants are
// applied on construction (x*1, x+0, x*0, constant folding), so derivative graphs stay small and
// structural zeros are exact zeros. Negations are hoisted out of products, quotients, gates and
// differences and constants kept positive ((-a) - b = -(a + b), (-2) x = -(2 x)), so that an
// expression and its negative share their nodes: the derivatives of a - b in a and in b, the
// Hessian rows of the two. Rounding to nearest is symmetric in sign, so each rewrite gives the
// same value, up to the sign of a zero.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "coordkit/problems/expr.hpp"

namespace coordkit::problems {

using NodeId = std::int32_t;

struct GraphNode {
  Op op = Op::Const;
  NodeId a = -1, b = -1;  // children; inputs keep their slot in `a`
  double value = 0.0;     // Const only
};

class Graph {
 public:
  Graph();

  NodeId constant(double v);
  NodeId input(int slot);
  NodeId unary(Op op, NodeId a);
  NodeId binary(Op op, NodeId a, NodeId b);
  NodeId make(Op op, NodeId a, NodeId b = -1);

  NodeId add(NodeId a, NodeId b) { return binary(Op::Add, a, b); }
  NodeId sub(NodeId a, NodeId b) { return binary(Op::Sub, a, b); }
  NodeId mul(NodeId a, NodeId b) { return binary(Op::Mul, a, b); }
  NodeId div(NodeId a, NodeId b) { return binary(Op::Div, a, b); }
  NodeId neg(NodeId a) { return unary(Op::Neg, a); }
  // Sum of many terms as a balanced tree (short dependency chains, no deep recursion later).
  NodeId sum(std::vector<NodeId> terms);

  const GraphNode& node(NodeId id) const { return nodes_[static_cast<size_t>(id)]; }
  size_t size() const { return nodes_.size(); }
  bool is_constant(NodeId id, double v) const {
    return node(id).op == Op::Const && node(id).value == v;
  }
  bool is_constant(NodeId id) const { return node(id).op == Op::Const; }

  NodeId zero() const { return zero_; }
  NodeId one() const { return one_; }

 private:
  struct Key {
    Op op;
    NodeId a, b;
    std::uint64_t bits;
    bool operator==(const Key& o) const {
      return op == o.op && a == o.a && b == o.b && bits == o.bits;
    }
  };
  struct KeyHash {
    size_t operator()(const Key& k) const;
  };
  NodeId intern(const GraphNode& n);

  std::vector<GraphNode> nodes_;
  std::unordered_map<Key, NodeId, KeyHash> index_;
  NodeId zero_, one_;
};

// Symbolic reverse-mode differentiation on a Graph. The derivative nodes are added to the same
// graph, so they share subexpressions with the function and with each other.
class Differentiator {
 public:
  explicit Differentiator(Graph& g) : g_(g) {}

  // d root / d input for every input slot that `root` depends on, as (slot, node) pairs sorted by
  // slot; entries that simplify to the constant 0 are dropped (structural zeros).
  std::vector<std::pair<int, NodeId>> gradient(NodeId root);

 private:
  // Adds the partial derivatives of node `id` with respect to its children, times `adj`.
  void push_adjoint(NodeId id, NodeId adj);
  void accumulate(NodeId child, NodeId contribution);

  Graph& g_;
  std::vector<NodeId> adjoint_;  // indexed by node id, -1 when untouched
  std::vector<NodeId> touched_;
  // Visit marks by stamp, so one call costs the size of the cone, not of the whole graph.
  std::vector<unsigned> mark_;
  unsigned stamp_ = 0;
};

}  // namespace coordkit::problems
