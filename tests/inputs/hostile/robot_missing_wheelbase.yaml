horizon: 3
agents:
  - {name: car, model: kinematic_bicycle, dt: 0.1, initial: {px: 0, py: 0, theta: 0, v: 1}}
objective: [{expr: "car.accel^2 + car.steer^2"}]
