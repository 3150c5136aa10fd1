agents:
  - {name: a, controls: [x]}
  - {name: b, controls: [y]}
objective: [{expr: "(a.x^2 + b.y"}]
