# tolerance not > 0
model: rowing_legs
duration: 3
mesh: {intervals: 20, transcription: hermite-simpson}
periodic:
  q1: 0
  q1': 0
path:
  knee_angle: [null, 164 deg]
objective:
  tracking:
    - {output: knee_angle, weight: 1000, phase: [0, 0.3333333333, 1], values: [50 deg, 164 deg, 50 deg]}
  effort: 1.0e-5
solver: {max_iterations: 200, tolerance: -1e-8}
