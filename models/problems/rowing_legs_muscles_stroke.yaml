# Issue 15, item 4: the steady stroke of rowing_legs_stroke.yaml (seed 000,
# 20 strokes/min, knee 50 -> 164 -> 50 deg, the drive a third of the stroke)
# driven by the six knee and hip muscles of rowing_legs_muscles instead of
# the knee torque, with the least summed activation squared as the effort.
description: rowing_legs_muscles periodic stroke, knee angle tracking catch-finish-catch, 3 s, muscle-driven
model: rowing_legs_muscles
duration: 3
mesh: {intervals: 100, transcription: hermite-simpson}
periodic:
  q1: 0
  q1': 0
path:
  knee_angle: [null, 164 deg]
objective:
  tracking:
    - {output: knee_angle, weight: 1000, phase: [0, 0.3333333333, 1], values: [50 deg, 164 deg, 50 deg]}
  activations: {weight: 1, exponent: 2}
