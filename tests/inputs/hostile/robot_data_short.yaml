horizon: 3
data: {w: [1, 2]}
agents:
  - {name: a, controls: [u]}
objective: [{expr: "w[t] * a.u^2"}]
