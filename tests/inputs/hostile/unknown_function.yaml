agents:
  - {name: a, controls: [x]}
  - {name: b, controls: [y]}
objective: [{expr: "frobnicate(a.x) + b.y^2"}]
