# Harker's two-player generalized Nash game (1991): a shared constraint x1 + x2 <= 15, bounds
# 0 <= x_i <= 10; the variational equilibrium (one shared multiplier) is (5, 9).
name: Harker's game
agents:
  - {name: p1, controls: {x: {lower: 0, upper: 10}}}
  - {name: p2, controls: {x: {lower: 0, upper: 10}}}
objectives:
  p1: [{expr: "p1.x^2 + 8 / 3 * p1.x * p2.x - 34 * p1.x"}]
  p2: [{expr: "p2.x^2 + 5 / 4 * p1.x * p2.x - 24.25 * p2.x"}]
constraints:
  - {name: capacity, expr: "p1.x + p2.x <= 15"}
start: {p1.x: 0, p2.x: 0}
solutions:
  - {p1.x: 5, p2.x: 9, y.capacity: 0}
analysis: {starts: 50, seed: 1, multiplier_scale: 1}
