# A box-constrained LCP: find 0 <= z <= 2 with F(z) = M z + q complementary to the box, M the
# tridiagonal (4, -1) matrix. Written as a team game whose gradient is F (M is symmetric); the
# solution has components at both bounds and one strictly inside.
name: box-constrained LCP
agents:
  - {name: a, controls: {z: {lower: 0, upper: 2}}}
  - {name: b, controls: {z: {lower: 0, upper: 2}}}
  - {name: c, controls: {z: {lower: 0, upper: 2}}}
objective:
  - expr: "2 * (a.z^2 + b.z^2 + c.z^2) - a.z * b.z - b.z * c.z - 10 * a.z + 1 * b.z + 20 * c.z"
start: {a.z: 0, b.z: 0, c.z: 0}
solutions:
  - {a.z: 2, b.z: 0.25, c.z: 0}
analysis: {starts: 20, seed: 1}
