horizon: 3
agents:
  - {name: a, controls: [x]}
  - {name: b, controls: [y]}
objective: [{expr: "a.x[t+1]^2", over: controls}]
