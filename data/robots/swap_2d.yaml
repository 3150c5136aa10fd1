# Two 2-D double-integrator robots swap positions. Shared collision avoidance (one multiplier for
# both), private control bounds, the constrained formulation (states are variables and the
# dynamics are private equality constraints).
name: two robots swap positions
horizon: 20
formulation: constrained
parameters: {dt: 0.25, radius: 0.5, umax: 1.0, effort: 0.1}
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
  - name: a
    type: robot
    initial: {px: -2, py: 0.1}
  - name: b
    type: robot
    initial: {px: 2, py: -0.1}
objective:
  - name: control effort
    over: controls
    expr: "effort * (a.ax^2 + a.ay^2 + b.ax^2 + b.ay^2)"
  - name: reach the other side
    over: final
    expr: "(a.px - 2)^2 + a.py^2 + (b.px + 2)^2 + b.py^2 + a.vx^2 + a.vy^2 + b.vx^2 + b.vy^2"
constraints:
  - name: collision avoidance
    over: states
    expr: "(a.px - b.px)^2 + (a.py - b.py)^2 >= (2 * radius)^2"
analysis:
  starts: 100
  seed: 7
