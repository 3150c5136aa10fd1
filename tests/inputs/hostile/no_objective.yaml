agents:
  - {name: a, controls: [x]}
  - {name: b, controls: [y]}
