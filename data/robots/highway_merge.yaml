# A highway on-ramp merge: car m drives in the lane (y = 0), car r joins from the ramp below; both
# keep their speed, r steers into the lane, and the lane's edges hold from stage 10 on. Who goes
# first is the coordination question (general-sum: each car has its own cost).
name: highway on-ramp merge
horizon: 20
formulation: constrained
parameters: {dt: 0.25, vref: 10, amax: 3, wmax: 0.6}
types:
  car: {model: unicycle, method: euler, radius: 1.0, initial: {v: 10},
        bounds: {accel: [-amax, amax], omega: [-wmax, wmax], v: [0, 15]}}
agents:
  - {name: m, type: car, initial: {px: 0, py: 0, theta: 0}}
  - {name: r, type: car, initial: {px: 1, py: -3.5, theta: 0.3}}
objectives:
  each:
    - {name: effort, expr: "dt * (accel^2 + 20 * omega^2)"}
    - {name: speed, over: states, expr: "dt * (v - vref)^2"}
    - {name: lane, over: states, expr: "dt * 2 * py^2"}
    - {name: heading, over: final, expr: "10 * theta^2"}
collisions: {pairs: all, substeps: 3}   # clearance between samples too
obstacles:
  - {name: lane, shape: lane, normal: [0, 1], lower: -1.8, upper: 1.8, over: 10..T+1}
analysis: {starts: 40, seed: 1}
