#include "coordkit/problems/builder.hpp"

namespace coordkit::problems::dsl {

Expr operator+(Expr a, Expr b) { return apply(Op::Add, {std::move(a), std::move(b)}); }
Expr operator-(Expr a, Expr b) { return apply(Op::Sub, {std::move(a), std::move(b)}); }
Expr operator*(Expr a, Expr b) { return apply(Op::Mul, {std::move(a), std::move(b)}); }
Expr operator/(Expr a, Expr b) { return apply(Op::Div, {std::move(a), std::move(b)}); }
Expr operator-(Expr a) { return apply(Op::Neg, {std::move(a)}); }
Expr operator+(double a, Expr b) { return number(a) + std::move(b); }
Expr operator+(Expr a, double b) { return std::move(a) + number(b); }
Expr operator-(double a, Expr b) { return number(a) - std::move(b); }
Expr operator-(Expr a, double b) { return std::move(a) - number(b); }
Expr operator*(double a, Expr b) { return number(a) * std::move(b); }
Expr operator*(Expr a, double b) { return std::move(a) * number(b); }
Expr operator/(double a, Expr b) { return number(a) / std::move(b); }
Expr operator/(Expr a, double b) { return std::move(a) / number(b); }

Expr pow(Expr a, Expr b) { return apply(Op::Pow, {std::move(a), std::move(b)}); }
Expr pow(Expr a, double b) { return apply(Op::Pow, {std::move(a), number(b)}); }
Expr exp(Expr a) { return apply(Op::Exp, {std::move(a)}); }
Expr log(Expr a) { return apply(Op::Log, {std::move(a)}); }
Expr sqrt(Expr a) { return apply(Op::Sqrt, {std::move(a)}); }
Expr sin(Expr a) { return apply(Op::Sin, {std::move(a)}); }
Expr cos(Expr a) { return apply(Op::Cos, {std::move(a)}); }
Expr tan(Expr a) { return apply(Op::Tan, {std::move(a)}); }
Expr tanh(Expr a) { return apply(Op::Tanh, {std::move(a)}); }
Expr atan(Expr a) { return apply(Op::Atan, {std::move(a)}); }
Expr atan2(Expr y, Expr x) { return apply(Op::Atan2, {std::move(y), std::move(x)}); }
Expr sinh(Expr a) { return apply(Op::Sinh, {std::move(a)}); }
Expr cosh(Expr a) { return apply(Op::Cosh, {std::move(a)}); }
Expr sq(Expr a) { return apply(Op::Sq, {std::move(a)}); }
Expr hypot(Expr a, Expr b) { return apply(Op::Hypot, {std::move(a), std::move(b)}); }
Expr abs(Expr a) { return apply(Op::Abs, {std::move(a)}); }
Expr min(Expr a, Expr b) { return apply(Op::Min, {std::move(a), std::move(b)}); }
Expr max(Expr a, Expr b) { return apply(Op::Max, {std::move(a), std::move(b)}); }

}  // namespace coordkit::problems::dsl
