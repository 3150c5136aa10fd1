# A general-sum game small enough to solve by hand (README, "Beyond the paper"; the closed forms
# are in tests/test_beyond_the_paper.cpp). Two agents, two stages, scalar controls u_t (a) and
# v_t (b), positions p = u1 + u2 and q = v1 + v2:
#   f_a = (u1 - 1)^2 + (u2 - 1)^2 + g p q,   f_b = (v1 - 1)^2 + 2 (v2 - 1)^2.
# a dislikes both being far along, b does not care: the one Nash point (u = 1/2, v = 1) is no
# first-order point of the team, and coordinating on S moves b's controls of S towards the
# team's optimum. fbar per S in closed form: [1, 1] 1.428571, [2, 2] 1.466667, [1, 2] 1.384615
# (Nash: 1.5).
name: two-stage general-sum game
horizon: 2
formulation: substituted
parameters: {g: 0.5}
agents:
  - {name: a, controls: [u], states: {p: {next: "p + u", initial: 0}}}
  - {name: b, controls: [v], states: {q: {next: "q + v", initial: 0}}}
objectives:
  a:
    - {over: controls, expr: "(a.u - 1)^2"}
    - {over: final, expr: "g * a.p * b.q"}
  b:
    - {over: [1], expr: "(b.v - 1)^2"}
    - {over: [2], expr: "2 * (b.v - 1)^2"}
analysis: {starts: 10, seed: 1, coordinated_equilibria: true, coordinated_starts: 10}
