# Issue 5 (b): rowing_legs, a steady stroke at 20 strokes/min (3 s): the knee
# angle follows a catch-finish-catch profile (50 deg at the catch, 164 deg at
# the finish, the drive one third of the stroke) with a small effort term.
# The result is the periodic knee-torque curve the seed could not find.
description: rowing_legs periodic stroke, knee angle tracking catch-finish-catch, 3 s
model: rowing_legs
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
  effort: 1.0e-5
