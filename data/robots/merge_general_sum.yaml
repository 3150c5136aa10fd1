# A highway on-ramp merge as a general-sum game: car a drives on the main road, car b joins from
# the ramp, both along the same line after the merge point (positions x along the road, speeds v,
# double integrators). Each car minimises its own cost: its effort, its final speed against the
# road's 1.0, and how far it got (a wants to reach x = 4.5, b x = 4.6). One term couples them: b
# also dislikes driving close to a (headway discomfort, only in b's cost). A shared constraint
# keeps them a gap apart over the last stages, where both are on the road. Since the coupling is
# in one car's cost only, the equilibria are no first-order points of the team objective (the sum
# of the costs): every one is `uncoordinated` (team_kkt in the report gives the residual and the
# direction in which both cars would do better), as analyze --checks confirms with Ipopt.
name: general-sum merge
horizon: 12
formulation: constrained
parameters: {dt: 0.4, gap: 0.6, amax: 1.5, effort: 0.2, discomfort: 0.5}
types:
  car:
    controls:
      a: {lower: -amax, upper: amax}
    states:
      x: {next: "x + dt * v + 0.5 * dt^2 * a"}
      v: {next: "v + dt * a", initial: 1}
agents:
  - {name: a, type: car, initial: {x: 0}}
  - {name: b, type: car, initial: {x: -0.2}}
objectives:
  a:
    - {name: effort, over: controls, expr: "effort * a.a^2"}
    - {name: progress, over: final, expr: "(a.x - 4.5)^2 + (a.v - 1)^2"}
  b:
    - {name: effort, over: controls, expr: "effort * b.a^2"}
    - {name: progress, over: final, expr: "(b.x - 4.6)^2 + (b.v - 1)^2"}
    - {name: headway discomfort, over: states, expr: "discomfort * exp(-((a.x - b.x) / 0.5)^2)"}
constraints:
  - {name: merge gap, over: [9, 10, 11, 12, 13], expr: "(a.x - b.x)^2 >= gap^2"}
analysis: {starts: 100, seed: 1, multiplier_scale: 1}
