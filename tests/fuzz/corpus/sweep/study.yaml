study: extremal_angles
grid:
  set.samples: [30, 60]
