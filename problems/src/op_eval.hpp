#pragma once
// The numeric meaning of every operator, shared by constant folding and the tape interpreter.
#include <cmath>

#include "coordkit/problems/expr.hpp"

namespace coordkit::problems::detail {

inline double eval_op(Op op, double a, double b) {
  switch (op) {
    case Op::Add:
      return a + b;
    case Op::Sub:
      return a - b;
    case Op::Mul:
      return a * b;
    case Op::Div:
      return a / b;
    case Op::Pow:
      return std::pow(a, b);
    case Op::Neg:
      return -a;
    case Op::Exp:
      return std::exp(a);
    case Op::Log:
      return std::log(a);
    case Op::Sqrt:
      return std::sqrt(a);
    case Op::Sin:
      return std::sin(a);
    case Op::Cos:
      return std::cos(a);
    case Op::Tan:
      return std::tan(a);
    case Op::Tanh:
      return std::tanh(a);
    case Op::Atan:
      return std::atan(a);
    case Op::Atan2:
      return std::atan2(a, b);
    case Op::Sinh:
      return std::sinh(a);
    case Op::Cosh:
      return std::cosh(a);
    case Op::Sq:
      return a * a;
    case Op::Hypot:
      return std::hypot(a, b);
    case Op::Abs:
      return std::fabs(a);
    case Op::Min:
      return a <= b ? a : b;
    case Op::Max:
      return a >= b ? a : b;
    case Op::Sign:
      return a > 0.0 ? 1.0 : (a < 0.0 ? -1.0 : 0.0);
    case Op::Le:
      return a <= b ? 1.0 : 0.0;
    case Op::Gate:
      return a == 0.0 ? 0.0 : a * b;
    case Op::Const:
    case Op::Input:
      break;
  }
  return std::nan("");
}

}  // namespace coordkit::problems::detail
