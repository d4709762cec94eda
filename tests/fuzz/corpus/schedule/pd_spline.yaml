degrees: true
inputs:
  u_hl: {table: linear, variable: time, breaks: [0, 0.5, 1], values: [0, 10, 0]}
  u_hr: {table: spline, variable: theta4, period: 360, breaks: [0, 90, 180, 270], values: [1, -1, 1, -1]}
  u_kl: {pd: {target: 90, kp: 5, kd: 0.5}}
  u_kr: [{table: steps, variable: time, breaks: [0, 1], values: [2, -2]}]
