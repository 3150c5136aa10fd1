agents:
  - {name: a, controls: [{name: x, lower: .nan}]}
objective: [{expr: "a.x^2"}]
