# Ten drones on a circle fly to the opposite point through the centre (general-sum).
name: ten drones swap across a circle
horizon: 24
formulation: constrained
parameters: {dt: 6 / T, umax: 1.5, vmax: 0.8, R: 3.0, n: 10}
types:
  drone: {model: double_integrator_2d, radius: 0.35, initial: {vx: 0, vy: 0},
          bounds: {ax: [-umax, umax], ay: [-umax, umax], vx: [-vmax, vmax], vy: [-vmax, vmax]}}
agents:
  - {name: d, count: n, type: drone, initial: {px: "R * cos(2 * pi * k / n)", py: "R * sin(2 * pi * k / n)"},
     parameters: {goal: ["-R * cos(2 * pi * k / n)", "-R * sin(2 * pi * k / n)"], effort: 0.4, progress: 0.4, final: 2}}
objectives:
  each:
    - {name: effort, over: controls, expr: "dt * effort * sq_norm(u)"}
    - {name: progress, over: states, expr: "dt * progress * sq_norm(p - goal)"}
    - {name: goal, over: final, expr: "final * sq_norm(p - goal) + sq_norm(v)"}
collisions: {pairs: all}
analysis: {starts: 20, seed: 1}
