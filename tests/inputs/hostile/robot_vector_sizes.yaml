horizon: 3
agents:
  - {name: a, model: double_integrator_2d, dt: 0.5, radius: 0.3, initial: {px: -1, py: 0, vx: 0, vy: 0}}
  - {name: b, model: double_integrator_2d, dt: 0.5, radius: 0.3, initial: {px: 1, py: 0, vx: 0, vy: 0}}
objective: [{agents: all, expr: "sq_norm(i.p - [1, 2, 3])", over: states}]
