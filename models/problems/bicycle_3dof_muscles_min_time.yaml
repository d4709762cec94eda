# Issue 15, item 3: the fastest crank revolution from rest driven by the
# muscles of bicycle_3dof_muscles (raised seat, as the pedaling problem; no
# resistance), against the torque-driven minimum time. The activations start
# free (the rider may pre-tension the muscles against the held crank).
description: bicycle_3dof_muscles minimum time for one crank revolution from rest
model: bicycle_3dof_muscles
preset: raised
duration: {free: true, guess: 0.5, lower: 0.05, upper: 2}
mesh: {intervals: 100, transcription: trapezoidal}
initial:
  theta4: 90 deg
  theta4': 0
  theta3_l': 0
  theta3_r': 0
final:
  theta4: 450 deg
bounds:
  theta3_l: [-90 deg, 270 deg]
  theta3_r: [-90 deg, 270 deg]
path:
  phi_l: [70 deg, 140 deg]
  phi_r: [70 deg, 140 deg]
objective:
  final_time: 1
  activations: {weight: 0.001, exponent: 2}
guess:
  values: {theta3_l: 60 deg, theta3_r: 60 deg}
