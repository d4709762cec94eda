# Issue 5 (d): problem (c), bicycle_3dof_min_effort.yaml, with the recumbent preset.
description: bicycle_3dof (recumbent) minimum effort for one revolution, ankles free within 70..140 deg
model: bicycle_3dof
preset: recumbent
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
guess:
  values: {theta3_l: 75 deg, theta3_r: 75 deg}
