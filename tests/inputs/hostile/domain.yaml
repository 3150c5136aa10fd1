agents:
  - {name: a, controls: [x]}
objective: [{expr: "log(a.x - 2) + a.x^2"}]
