horizon: 3
agents:
  - {name: a, controls: [u], dt: 0.1, states: {x: {next: "x + u", rate: "u", initial: 0}}}
objective: [{expr: "a.u^2"}]
