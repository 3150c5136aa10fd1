# A start that names a variable the game does not have.
name: two players
agents:
  - {name: p1, controls: {x: {lower: 0}}}
  - {name: p2, controls: {x: {lower: 0}}}
start: {p1.x: 0, p3.x: 1}
objectives:
  p1: [{expr: "p1.x^2 - p1.x * p2.x"}]
  p2: [{expr: "p2.x^2 - p2.x"}]
