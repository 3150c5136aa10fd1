horizon: 2
agents:
  - name: a
    controls: [u]
objective:
  - expr: "a.u^2 + c.u^2"
