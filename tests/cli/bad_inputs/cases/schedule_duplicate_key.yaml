# breaks given twice
degrees: true
inputs:
  u_hl: {table: steps, variable: theta4, period: 360, breaks: [0, 180], breaks: [0, 90], values: [20, -20]}
  u_kl: {pd: theta4, kp: 1, kd: 0.1, target: 0}
