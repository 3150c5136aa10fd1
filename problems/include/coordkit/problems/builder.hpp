#pragma once
// Operator overloading on Expr for building games in C++:
//   using namespace coordkit::problems::dsl;
//   Expr cost = tau * (sq(var("a", "u")) + sq(var("b", "u")));
//   Expr prev = var("a", "u", at_t(-1));   // a.u[t-1]
#include "coordkit/problems/expr.hpp"

namespace coordkit::problems::dsl {

inline StageRef at_t(int offset = 0) { return {StageRef::Base::Current, offset}; }
inline StageRef at(int stage) { return {StageRef::Base::Absolute, stage}; }
inline StageRef at_T(int offset = 0) { return {StageRef::Base::Horizon, offset}; }

// var("a", "u") is a.u[t]; var("a", "u", at_t(-1)) is a.u[t-1]; var("a", "z", at(1)) is a.z[1].
using problems::var;

inline Expr param(std::string name) { return symbol(std::move(name)); }
inline Expr t() { return stage_index(); }
inline Expr T() { return horizon(); }
inline Expr c(double v) { return number(v); }

Expr operator+(Expr a, Expr b);
Expr operator-(Expr a, Expr b);
Expr operator*(Expr a, Expr b);
Expr operator/(Expr a, Expr b);
Expr operator-(Expr a);
Expr operator+(double a, Expr b);
Expr operator+(Expr a, double b);
Expr operator-(double a, Expr b);
Expr operator-(Expr a, double b);
Expr operator*(double a, Expr b);
Expr operator*(Expr a, double b);
Expr operator/(double a, Expr b);
Expr operator/(Expr a, double b);

Expr pow(Expr a, Expr b);
Expr pow(Expr a, double b);
Expr exp(Expr a);
Expr log(Expr a);
Expr sqrt(Expr a);
Expr sin(Expr a);
Expr cos(Expr a);
Expr tan(Expr a);
Expr tanh(Expr a);
Expr atan(Expr a);
Expr atan2(Expr y, Expr x);
Expr sinh(Expr a);
Expr cosh(Expr a);
Expr sq(Expr a);
Expr hypot(Expr a, Expr b);
Expr abs(Expr a);
Expr min(Expr a, Expr b);
Expr max(Expr a, Expr b);

}  // namespace coordkit::problems::dsl
