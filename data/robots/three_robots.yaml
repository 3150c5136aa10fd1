# Three 2-D double-integrator robots cross a triangle to the opposite side; pairwise shared
# collision avoidance and private control bounds, constrained formulation. Which way round they
# pass each other is the coordination question.
name: three robots cross
horizon: 10
formulation: constrained
parameters: {dt: 0.45, radius: 0.4, umax: 1.5, effort: 0.05}
types:
  robot:
    controls:
      ax: {lower: -umax, upper: umax}
      ay: {lower: -umax, upper: umax}
    states:
      px: {next: "px + dt * vx + 0.5 * dt^2 * ax"}
      py: {next: "py + dt * vy + 0.5 * dt^2 * ay"}
      vx: {next: "vx + dt * ax", initial: 0}
      vy: {next: "vy + dt * ay", initial: 0}
agents:
  - {name: a, type: robot, initial: {px: 0, py: 2}}
  - {name: b, type: robot, initial: {px: -1.732, py: -1}}
  - {name: c, type: robot, initial: {px: 1.732, py: -1}}
objective:
  - name: control effort
    over: controls
    expr: "effort * (a.ax^2 + a.ay^2 + b.ax^2 + b.ay^2 + c.ax^2 + c.ay^2)"
  - name: reach the opposite side
    over: final
    expr: "a.px^2 + (a.py + 2)^2 + (b.px - 1.732)^2 + (b.py - 1)^2 + (c.px + 1.732)^2 + (c.py - 1)^2 + a.vx^2 + a.vy^2 + b.vx^2 + b.vy^2 + c.vx^2 + c.vy^2"
constraints:
  - {name: ab apart, over: states, expr: "(a.px - b.px)^2 + (a.py - b.py)^2 >= (2 * radius)^2"}
  - {name: bc apart, over: states, expr: "(b.px - c.px)^2 + (b.py - c.py)^2 >= (2 * radius)^2"}
  - {name: ca apart, over: states, expr: "(c.px - a.px)^2 + (c.py - a.py)^2 >= (2 * radius)^2"}
analysis: {starts: 100, seed: 3}
