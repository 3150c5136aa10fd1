# Hock-Schittkowski problem 71 (the Ipopt tutorial's example) as a one-agent team game:
#   min x1 x4 (x1 + x2 + x3) + x3  s.t.  x1 x2 x3 x4 >= 25,  x1^2 + x2^2 + x3^2 + x4^2 = 40,
#   1 <= x_i <= 5.
# Solution x* = (1, 4.742999, 3.821151, 1.379408), f* = 17.0140173; standard start (1, 5, 5, 1).
# Its KKT system is the MCP: x1 at its lower bound, both constraints active.
name: HS071
agents:
  - name: p
    controls:
      x1: {lower: 1, upper: 5}
      x2: {lower: 1, upper: 5}
      x3: {lower: 1, upper: 5}
      x4: {lower: 1, upper: 5}
objective:
  - expr: "p.x1 * p.x4 * (p.x1 + p.x2 + p.x3) + p.x3"
constraints:
  - {name: product, expr: "p.x1 * p.x2 * p.x3 * p.x4 >= 25"}
  - {name: sphere, expr: "p.x1^2 + p.x2^2 + p.x3^2 + p.x4^2 == 40"}
start: {p.x1: 1, p.x2: 5, p.x3: 5, p.x4: 1}
solutions:
  - {p.x1: 1, p.x2: 4.742999, p.x3: 3.821151, p.x4: 1.379408}
# until_stable: 300 starts find 8 of the 13 solutions and miss the vertex minimum of cost 129.485
# (the Good-Turing estimate 0.012 warns; analyze --checks lists it); rounds until none is new
# find all 13.
analysis: {starts: 300, seed: 1, scale: 3, multiplier_scale: 1, solution_tolerance: 1e-6, until_stable: true}
