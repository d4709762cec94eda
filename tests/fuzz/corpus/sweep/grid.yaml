name: grid_seed
simulate: bicycle_1dof
degrees: true
fixed: {t_end: 1}
grid:
  m4: {from: 1, to: 3, count: 3}
  qd.theta4: {from: 0, to: 60, step: 30}
columns: [t_end, q.0]
