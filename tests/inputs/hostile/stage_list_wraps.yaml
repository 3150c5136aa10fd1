horizon: 3
agents:
  - {name: a, controls: [x]}
  - {name: b, controls: [y]}
objective: [{expr: "a.x^2", over: [4294967297]}]
