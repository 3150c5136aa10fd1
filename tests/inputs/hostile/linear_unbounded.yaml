# A linear team cost without bounds: its gradient is 1 everywhere, so no point is a solution
# (an Ipopt rescue ran to u = -1.8e20, where z - (z - F) rounds to 0 and the start "converged").
name: an unbounded team cost
horizon: 2
agents:
  - {name: a, controls: [u]}
objective:
  - {over: controls, expr: "a.u"}
analysis:
  starts: 10
