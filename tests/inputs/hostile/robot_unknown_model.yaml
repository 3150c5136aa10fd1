horizon: 3
agents:
  - {name: a, model: hovercraft, initial: {px: 0}}
objective: [{expr: "a.u^2"}]
