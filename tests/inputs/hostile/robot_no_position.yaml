horizon: 3
agents:
  - {name: a, controls: [u], states: {x: {next: "x + u", initial: 0}}}
  - {name: b, controls: [u], states: {x: {next: "x + u", initial: 1}}}
objective: [{expr: "a.u^2 + b.u^2"}]
collisions: {pairs: all}
