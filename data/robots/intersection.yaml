# Two 2-D double-integrator robots whose straight paths cross at an intersection: robot a drives
# from (-2, 0.1) to (2, 0.1), robot b from (0, -2) to (0, 2). The 0.1 offset makes the problem
# generic (a's path to the crossing point (0, 0.1) is 2, b's is 2.1, so no reflection maps the
# robots onto each other). Shared collision avoidance over states (one multiplier for both),
# private control bounds, the constrained formulation (states are variables and the dynamics
# are private equality constraints), as in swap_2d.yaml. The coordination question is which
# robot goes through the intersection first.
name: two robots cross an intersection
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
    initial: {px: 0, py: -2}
objective:
  - name: control effort
    over: controls
    expr: "effort * (a.ax^2 + a.ay^2 + b.ax^2 + b.ay^2)"
  - name: reach the goals
    over: final
    expr: "(a.px - 2)^2 + (a.py - 0.1)^2 + b.px^2 + (b.py - 2)^2 + a.vx^2 + a.vy^2 + b.vx^2 + b.vy^2"
constraints:
  - name: collision avoidance
    over: states
    expr: "(a.px - b.px)^2 + (a.py - b.py)^2 >= (2 * radius)^2"
analysis:
  starts: 100
  seed: 7
