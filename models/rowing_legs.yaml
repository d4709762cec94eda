# Rower's legs as a slider-crank (Hoffman 2004, seed 000), as pinned down in
# shared/spec/models.md section 1. Planar, x horizontal, y up, origin at the
# ankle pin; the boat is taken as an inertial frame.
name: rowing_legs
description: >-
  Rower's legs as a slider-crank: shank and thigh of both legs lumped, upper
  body as a point mass sliding on the hip line y = 0.
planar: true
gravity: [0, -g]

parameters:
  g:   {value: 9.81,   unit: m/s^2,  doc: gravitational acceleration}
  m1:  {value: 6.47,   unit: kg,     doc: both shanks}
  m2:  {value: 15.0,   unit: kg,     doc: both thighs}
  m3:  {value: 51.6,   unit: kg,     doc: "torso, arms, head and neck"}
  L1:  {value: 0.421,  unit: m,      doc: shank length}
  L2:  {value: 0.432,  unit: m,      doc: thigh length}
  Lc1: {value: 0.182,  unit: m,      doc: shank centre of mass from the knee}
  Lc2: {value: 0.187,  unit: m,      doc: thigh centre of mass from the hip}
  I1:  {value: 0.1045, unit: kg m^2, doc: both shanks about their centre of mass}
  I2:  {value: 0.2928, unit: kg m^2, doc: both thighs about their centre of mass}

# Lengths: the generator checks these (and the masses and inertias) at the
# defaults, the runtime at every override.
checks:
  - {positive: L1, doc: "the shank length L1 must be positive"}
  - {positive: L2, doc: "the thigh length L2 must be positive"}

coordinates:
  q1: {unit: rad, independent: true, guess: 66.6 deg, doc: shank angle from +x (catch 66.6 deg)}
  q2: {unit: rad, guess: 26.57 deg, doc: "thigh angle, hip = knee + L2 (sin q2, -cos q2)"}
  q3: {unit: m,   guess: 0.3604,    doc: hip (slider) position along x}

points:
  ankle: [0, 0]
  knee:  [L1*cos(q1), L1*sin(q1)]
  hip:   [knee.x + L2*sin(q2), knee.y - L2*cos(q2)]
  slider_start: [0, 0]              # the slider line y = 0, for pictures
  slider_end:   [L1 + L2, 0]

segments:
  shank: {mass: m1, inertia: I1, angle: q1,
          com: [(L1 - Lc1)*cos(q1), (L1 - Lc1)*sin(q1)]}
  thigh: {mass: m2, inertia: I2, angle: q2,
          com: [knee.x + (L2 - Lc2)*sin(q2), knee.y - (L2 - Lc2)*cos(q2)]}
  torso: {mass: m3, com: [q3, 0]}

# In the order and signs of models.md: phi1 keeps the hip on the slider line
# y = 0, phi2 makes the slider the end of the chain ("coincide: [[q3, 0], hip]"
# says the same, as hip.x - q3 and hip.y).
constraints:
  - {name: rail, expr: L1*sin(q1) - L2*cos(q2), doc: "phi1, the hip height hip.y; its multiplier: the slider rail's vertical force on the thighs at the hip"}
  - {name: slider, expr: q3 - hip.x, doc: "phi2 = q3 - L1 cos q1 - L2 sin q2; its multiplier: the horizontal force the thighs exert on the torso at the hip"}

# The seed applies +-T_knee/2 on the two segments; models.md uses the physical
# pair: T_knee is work-conjugate to the included knee angle.
inputs:
  T_knee: {unit: N m, conjugate: pi/2 + q2 - q1, doc: summed knee extension torque of both knees}

drawing:
  - [ankle, knee, hip]
  - [slider_start, slider_end]

outputs:
  knee_angle:   {expr: pi/2 + q2 - q1, unit: rad, doc: included knee angle}
  hip_x:        {expr: q3, unit: m, doc: slider position}
  slider_power: {expr: m3*q3''*q3', unit: W, doc: power at the slider (seed's P = m3 q3'' q3')}
  knee_power:   {expr: T_knee*(q2' - q1'), unit: W, doc: power of the knee torque}
  # The forces at the slider (issue 15), the multipliers of phi1 and phi2:
  # M q'' = F + B u + J^T lambda gives m3 q3'' = slider, and the thighs carry
  # (-slider, rail) at the hip.
  slider_force: {expr: slider, unit: N, doc: "horizontal force the legs exert on the torso (seat) at the hip, +x"}
  rail_force:   {expr: rail, unit: N, doc: "vertical force the slider rail exerts on the legs at the hip, +y"}
