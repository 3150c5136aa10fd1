horizon: 3
agents:
  - {name: d, count: 1e9, controls: [u]}
objective: [{agents: all, expr: "i.u^2"}]
