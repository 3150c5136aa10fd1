# The Nash-Cournot oligopoly of Murphy, Sherali and Soyster (1982; Harker's 5-firm test problem):
# firm i chooses its output q_i >= 0 and maximises q_i p(Q) - f_i(q_i) with Q = sum of outputs,
#   p(Q) = 5000^(1/gamma) Q^(-1/gamma), gamma = 1.1,
#   f_i(q) = c_i q + b_i / (b_i + 1) L_i^(-1/b_i) q^((b_i + 1)/b_i),
#   c = (10, 8, 6, 4, 2), L_i = 5, b = (1.2, 1.1, 1.0, 0.9, 0.8).
# Nash equilibrium (36.933, 41.818, 43.707, 42.659, 39.179); the standard start is q_i = 10.
# The cost's second derivative is infinite at q_i = 0 for b_i > 1: a start on that bound is moved
# a hair inside by the solver.
# Written here with max(q_i, 0)^p, the form that keeps the power real for any q: the second
# derivative of the flat branch is exactly 0 (not 0 * inf), so random starts at or below q_i = 0
# converge (200 of 200 at scale 1; 81 of 200 when the chain rule gave NaN there).
name: Nash-Cournot oligopoly, max(q, 0)^p costs
parameters: {gamma: 1.1}
agents:
  - {name: f1, controls: {q: {lower: 0}}}
  - {name: f2, controls: {q: {lower: 0}}}
  - {name: f3, controls: {q: {lower: 0}}}
  - {name: f4, controls: {q: {lower: 0}}}
  - {name: f5, controls: {q: {lower: 0}}}
objectives:
  f1: [{expr: "10 * f1.q + 1.2 / 2.2 * 5^(-1 / 1.2) * max(f1.q, 0)^(2.2 / 1.2) - f1.q * 5000^(1 / gamma) * (f1.q + f2.q + f3.q + f4.q + f5.q)^(-1 / gamma)"}]
  f2: [{expr: "8 * f2.q + 1.1 / 2.1 * 5^(-1 / 1.1) * max(f2.q, 0)^(2.1 / 1.1) - f2.q * 5000^(1 / gamma) * (f1.q + f2.q + f3.q + f4.q + f5.q)^(-1 / gamma)"}]
  f3: [{expr: "6 * f3.q + 1.0 / 2.0 * 5^(-1 / 1.0) * max(f3.q, 0)^(2.0 / 1.0) - f3.q * 5000^(1 / gamma) * (f1.q + f2.q + f3.q + f4.q + f5.q)^(-1 / gamma)"}]
  f4: [{expr: "4 * f4.q + 0.9 / 1.9 * 5^(-1 / 0.9) * max(f4.q, 0)^(1.9 / 0.9) - f4.q * 5000^(1 / gamma) * (f1.q + f2.q + f3.q + f4.q + f5.q)^(-1 / gamma)"}]
  f5: [{expr: "2 * f5.q + 0.8 / 1.8 * 5^(-1 / 0.8) * max(f5.q, 0)^(1.8 / 0.8) - f5.q * 5000^(1 / gamma) * (f1.q + f2.q + f3.q + f4.q + f5.q)^(-1 / gamma)"}]
start: {f1.q: 10, f2.q: 10, f3.q: 10, f4.q: 10, f5.q: 10}
solutions:
  - {f1.q: 36.933, f2.q: 41.818, f3.q: 43.707, f4.q: 42.659, f5.q: 39.179}
# The solution is known to 3 decimals: matched to a relative 1e-4.
analysis: {starts: 200, seed: 1, solution_tolerance: 1e-4}
