# At least 1 apart and at most 0.5 apart at the last stage: no point satisfies both.
name: two robots told to be at least 1 apart and at most 0.5 apart
horizon: 3
formulation: constrained
types:
  robot:
    controls: [u]
    states:
      z: {next: "z + u", initial: 0}
agents:
  - {name: a, type: robot}
  - {name: b, type: robot}
objective:
  - {over: controls, expr: "a.u^2 + b.u^2"}
constraints:
  - {name: apart, over: [4], expr: "(a.z - b.z)^2 - 1 >= 0"}
  - {name: close, over: [4], expr: "0.25 - (a.z - b.z)^2 >= 0"}
analysis:
  starts: 20
