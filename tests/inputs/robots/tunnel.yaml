# Two discs swap ends of a corridor in three long stages. Collisions are checked at the samples
# only, so the cheapest equilibria pass through each other between two samples; substeps: 4
# (--param substeps... see the test) enforces clearance on the segments too.
name: tunnelling swap
horizon: 3
formulation: constrained
parameters: {dt: 1}
types:
  disc: {model: single_integrator_2d, radius: 0.3, bounds: {vx: [-2, 2], vy: [-2, 2]}}
agents:
  - {name: a, type: disc, initial: {px: -1.5, py: 0.05}, parameters: {goal: [1.5, 0]}}
  - {name: b, type: disc, initial: {px: 1.5, py: -0.05}, parameters: {goal: [-1.5, 0]}}
objective:
  - {agents: all, expr: "0.1 * sq_norm(i.u)"}
  - {agents: all, over: final, expr: "10 * sq_norm(i.p - i.goal)"}
collisions: {pairs: all}
obstacles: [{name: post, shape: circle, centre: [0, 2], radius: 0.3}]   # off the corridor: drawn
analysis: {starts: 30, seed: 1}
