# Coalitions (README, "Beyond the paper"): the paper's static game between a and b, and a
# bystander c whose cost is its own,
#   f = tau (x^2 + y^2) + gamma exp(-((x - y) / rho)^2) + tau z^2.
# Only a and b have anything to coordinate: their block rules out the Nash point (0, 0, 0),
# f = 1; a block with c does not. So fbar(a+b) = fbar(a+b+c) = f* = 0.886142 (the coordinated
# points, in closed form in tests/test_beyond_the_paper.cpp) and fbar(a+c) = fbar(b+c) =
# (1 + 2 f*) / 3 = 0.924095: of the three pairs only a and b get more than their nominal mass.
name: static game with a bystander
horizon: 1
parameters: {tau: 0.5, gamma: 1.0, rho: 1.5}
agents:
  - {name: a, controls: [x]}
  - {name: b, controls: [y]}
  - {name: c, controls: [z]}
objective:
  - name: separation and a bystander
    over: controls
    expr: "tau * (a.x^2 + b.y^2) + gamma * exp(-((a.x - b.y) / rho)^2) + tau * c.z^2"
analysis: {starts: 60, seed: 1, coalitions: pairs}
