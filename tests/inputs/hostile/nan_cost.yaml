agents:
  - {name: a, controls: [x]}
objective: [{expr: "(a.x - 2)^2 + 1e-9 * log(a.x - 1e6)"}]
analysis: {starts: 8}
