# Issue 5 (c): bicycle_3dof, the least effort (integral of u^T u) for one
# revolution with the ankles free within their physical range (the
# knee-ankle-toe angles phi in [gamma1, gamma2] = [70, 140] deg), with the
# start (rest, theta4 = 0), duration, final crank angle and final crank speed
# of the fixed-ankle feedback-linearisation run of the cyclist analysis
# (constant 10 rad/s^2: T = sqrt(4 pi / 10) = 1.1210 s, theta4' = 11.210 rad/s).
description: bicycle_3dof minimum effort for one revolution, ankles free within 70..140 deg
model: bicycle_3dof
duration: 1.1209982432795857
mesh: {intervals: 100, transcription: trapezoidal}
initial:
  theta4: 0
  theta4': 0
  theta3_l': 0
  theta3_r': 0
final:
  theta4: 360 deg
  theta4': 11.209982432795857
bounds:
  theta3_l: [-90 deg, 270 deg]
  theta3_r: [-90 deg, 270 deg]
path:
  phi_l: [70 deg, 140 deg]
  phi_r: [70 deg, 140 deg]
objective:
  effort: 1
# Default guess: the crank at constant acceleration (from the initial and
# final conditions), the feet at a constant angle where the loops close.
guess:
  values: {theta3_l: 75 deg, theta3_r: 75 deg}
