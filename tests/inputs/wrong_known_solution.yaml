# Harker's game with a wrong "known" solution: coordkit solve --check must fail.
name: Harker's game, wrong known solution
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
  - {p1.x: 6, p2.x: 9}
analysis: {starts: 5, seed: 1}
