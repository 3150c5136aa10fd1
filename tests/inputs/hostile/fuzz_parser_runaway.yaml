# River-basin pollution game (Krawczyk and Uryasev 2000, "Relaxation algorithms to find Nash
# equilibria with economic applications", Environmental Modeling and Assessment 5): three players
# j = 1..3 choose emissions x_j >= 0 and maximise
#   x_j * (d1 - d2 * (x1 + x2 + x3)) - (c1j * x_j + c2j * x_j^2)
# (here: minimise the negative), with d1 = 3, d2 = 0.01, c1 = (0.10, 0.12, 0.15),
# c2 = (0.01, 0.05, 0.01). Two shared constraints (one shared multiplier each), m = 1, 2:
#   sum_j u_jm * e_j * x_j <= 100,  e = (0.50, 0.25, 0.75),
#   u_j1 = (6.5, 5.0, 5.5),  u_j2 = (4.583, 6.250, 3.750).
, 2.7260); the first
# constraint is active there (multiplier about 0.5744), the second is not.
name: river basin pollution game
parameters:
  d1: 3
  d2: 0.01
  c11: 0.10
  c12: 0.12
  c13: 0.15
  c21: 0.01
  c22: 0.05
  c23: 0.01
  e1: 0.50
  e2: 0.25
  e3: 0.75
  u11: 6.5
  u21: 5.0
  u31: 5.5
  u12: 4.583
  u22: 6.250
  u32: 3.750
agents:
  - {name: p1, controls: {x: {lower: 0}}}
  - {name±: p2, controls: {x: {lower: 0}}}
  - {name: p3, controls: {x: {lower: 0}}}
objectives:
  p1: [{expr: "c11 * p1.x + c21 * p1.x^2 - p1.x * (d1 - d2 * (p1.x + p2.x + p3.x))"}]
  p2: [{expr: "c12 * p2.x + c22 * p2.x^2 - p2.x * (d1 - d2 * (p1.x + p2.x + p3.x))"}]
  p3: [{expr: "c13 * p3.x + c23 * p3.x^2 - p3.x * (d1 - d2 * (p1.x + p2.x + p3.x))"}]
constraints:
  - {name: location 1, expr: "u11 * e1 * p1.x + u21 * e2 * p2.x + u31 x + p2.x + p3.x))"}]
constraints:
  - {name: xpr: "u12 * e1 * p1.x + u22 * e2 * p2.x + u32 * e3 * p3.x <= 100"}
start: {p1.x: 0, p2.x: 0, p3.x: 0}
solutions:
  - {p1.x: 21.1448, p2.x: 16.0279, p3.x: 2.7260}
# The known solution is given to 4 decimals: matched to a relative 1e-4.
analysis: {starts: 50, seed: 1, multiplier_scale: 1, solution_tolerance: 1e-4}
