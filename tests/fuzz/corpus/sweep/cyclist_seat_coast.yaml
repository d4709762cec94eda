# The one-degree-of-freedom cyclist (bicycle_1dof) released at rest with the
# left pedal at top dead centre, no torques: where the crank is after 1 s,
# over seat distance d by seat angle xi.
#
#   biodyn sweep examples/sweeps/cyclist_seat_coast.yaml
simulate: bicycle_1dof
degrees: true           # xi and theta4 in degrees
fixed:
  t_end: 1.0
grid:
  d: [0.55, 0.6, 0.65]
  xi: {from: 20, to: 85, count: 6}
columns: [t_end, q.0, qd.0, energy_final, energy_balance_error, steps]
