agents:
  - {name: a, controls: [x]}
  - {name: a, controls: [y]}
objective: [{expr: "(a.x - 1)^2 + (b.y + 1)^2"}]
