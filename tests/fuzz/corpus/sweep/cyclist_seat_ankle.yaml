# Seat height by ankle angle for the cyclist (bicycle_3dof): the effort
# int |u|^2 dt of one revolution at constant crank acceleration with the
# feet held at a fixed ankle angle theta3 (study feedback_linearization,
# seed 001 sections 3.7, 3.8), for seat distances d from 0.55 to 0.65 m.
# Points whose loops cannot close (seat too high or too low for that ankle
# angle) are recorded as failed with the reason, and the sweep goes on.
#
#   biodyn sweep examples/sweeps/cyclist_seat_ankle.yaml
study: feedback_linearization
preset: upright
fixed:
  set.sweep: 0          # no effort-vs-ankle sweep inside each point: the grid is the sweep
  set.steps: 200        # Simpson intervals per revolution
grid:
  d: {from: 0.55, to: 0.65, step: 0.025}
  set.theta3: {from: 0, to: 40, step: 10}   # ankle angle of the fixed foot, deg
columns:
  - revolution_time
  - profile.upright.effort
  - profile.upright.effort_relative_change_double_step
  - profile.upright.smallest_sigma3
  - profile.recumbent.effort
