agents:
  - {name: a, controls: [x]}
  - {name: b, controls: [y]}
objective: [{expr: "(a.x - 1)^2 + (b.y + 1)^2"}]
analysis: {tolerance: 1e999}
