# 11 controls over 10^6 stages: 1.1e7 decision variables, beyond the limit of 1e7.
horizon: 1000000
agents:
  - name: a
    controls: [u1, u2, u3, u4, u5, u6, u7, u8, u9, u10, u11]
objective:
  - {over: controls, expr: "a.u1^2"}
