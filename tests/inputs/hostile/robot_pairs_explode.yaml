agents:
  - {name: d, count: 2000, model: single_integrator_2d, dt: 1, radius: 0.1, initial: {px: "k", py: 0}}
objective: [{agents: all, expr: "sq_norm(i.u)"}]
collisions: {pairs: all}
