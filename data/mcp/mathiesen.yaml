# Mathiesen's Walrasian equilibrium example as an NCP 0 <= z _|_ F(z) >= 0 (the form used by
# Pang and Gabriel's NE/SQP paper and Kanzow's test set):
#   F1 = -z2 + z3 + z4
#   F2 = z1 - (4.5 z3 + 2.7 z4) / (z2 + 1)
#   F3 = 5 - z1 - (0.5 z3 + 0.3 z4) / (z3 + 1)
#   F4 = 3 - z1
# Its solutions are exactly the segment (t, 0, 0, 0), 0 <= t <= 3: degenerate (not isolated), so
# the solution reached depends on the start. The standard start is (1, 1, 1, 1); from it Newton
# reaches the end t = 0 of the segment, listed as the known solution (a test checks that every
# root found from random starts lies on the segment).
kind: mcp
name: Mathiesen
variables:
  z1: {lower: 0, F: "-z2 + z3 + z4"}
  z2: {lower: 0, F: "z1 - (4.5 * z3 + 2.7 * z4) / (z2 + 1)"}
  z3: {lower: 0, F: "5 - z1 - (0.5 * z3 + 0.3 * z4) / (z3 + 1)"}
  z4: {lower: 0, F: "3 - z1"}
start: {z1: 1, z2: 1, z3: 1, z4: 1}
solutions:
  - {z1: 0, z2: 0, z3: 0, z4: 0}
analysis: {starts: 50, seed: 1}
