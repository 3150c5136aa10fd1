parameters: {tau: log(-1)}
agents:
  - {name: a, controls: [x]}
  - {name: b, controls: [y]}
objective: [{expr: "tau * a.x^2 + b.y^2"}]
