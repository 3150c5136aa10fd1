agents:
  - {name: a, controls: [x]}
  - {name: b, controls: [y]}
objective: [{expr: "a.z^2 + b.y^2"}]
