# Muscle-driven rower's legs (issue 15, item 4): the mechanics of
# rowing_legs.yaml (shared/spec/models.md section 1; repeated, the model
# format has no include) with the knee torque replaced by the knee and hip
# muscles of both legs, lumped (twice one leg's maximum isometric force).
# Parameters and paths: OpenSim's gait10dof18musc (Delp et al. 1990, lumped),
# projected and scaled by scripts/project_muscles.py; docs/muscles.md gives
# every number's source. The pelvis rides with the hip on the slider at a
# fixed tilt pelvis_tilt (the seed's torso is a point mass: it has no angle).
name: rowing_legs_muscles
description: >-
  Rower's legs as a slider-crank: shank and thigh of both legs lumped, upper
  body as a point mass sliding on the hip line y = 0; driven by six knee and
  hip muscles (both legs lumped).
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
  pelvis_tilt: {value: -40 deg, unit: rad, doc: "tilt of the pelvis from standing (negative: backward), fixed; hip flexion at the catch 113 deg (at -30 deg the iliopsoas is shorter than its tendon at the catch)"}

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
  # pelvis points (gait10dof18musc pelvis frame, relative to the hip centre, scaled 1.0913, turned by pelvis_tilt)
  pelvis_glut_max_1: [hip.x + 0.0701*cos(pelvis_tilt) - 0.0913*sin(pelvis_tilt), hip.y + 0.0701*sin(pelvis_tilt) + 0.0913*cos(pelvis_tilt)]   # glut_max_r-P1
  pelvis_glut_max_2: [hip.x + 0.073*cos(pelvis_tilt) - 0.0154*sin(pelvis_tilt), hip.y + 0.073*sin(pelvis_tilt) + 0.0154*cos(pelvis_tilt)]   # glut_max_r-P2
  pelvis_iliopsoas_1: [hip.x - 0.0065*cos(pelvis_tilt) - 0.1689*sin(pelvis_tilt), hip.y - 0.0065*sin(pelvis_tilt) + 0.1689*cos(pelvis_tilt)]   # psoas_r-P1
  pelvis_hamstrings_1: [hip.x + 0.0603*cos(pelvis_tilt) + 0.0398*sin(pelvis_tilt), hip.y + 0.0603*sin(pelvis_tilt) - 0.0398*cos(pelvis_tilt)]   # bifemlh_r-P1
  pelvis_rect_fem_1: [hip.x - 0.045*cos(pelvis_tilt) - 0.0382*sin(pelvis_tilt), hip.y - 0.045*sin(pelvis_tilt) + 0.0382*cos(pelvis_tilt)]   # rect_fem_r-P1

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
  - {expr: L1*sin(q1) - L2*cos(q2), doc: "phi1, the hip height hip.y"}
  - {expr: q3 - hip.x, doc: "phi2 = q3 - L1 cos q1 - L2 sin q2"}

# Six muscles, each the sum of both legs' (the seed lumps the legs). Paths:
# pelvis points (above, moving with the hip), then {segment, from, at} offsets
# in the segment frames (x along the segment's angle: for the thigh, 90 deg
# counter-clockwise from knee -> hip; y 90 deg counter-clockwise from x).
muscles:
  glut_max:
    doc: gluteus maximus, both legs lumped (gait10dof18musc glut_max_r, line 1641)
    path:
      - pelvis_glut_max_1
      - pelvis_glut_max_2
      - {segment: thigh, from: hip, at: [-0.0458, 0.0584]}   # glut_max_r-P3
      - {segment: thigh, from: hip, at: [-0.0158, 0.1111]}   # glut_max_r-P4
    max_isometric_force: 3888
    optimal_fiber_length: 0.1604
    tendon_slack_length: 0.1386
    pennation_angle: 0 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  iliopsoas:
    doc: iliacus and psoas, both legs lumped (gait10dof18musc iliopsoas_r, line 1734)
    path:
      - pelvis_iliopsoas_1
      - {segment: thigh, from: hip, at: [0.0024, 0.0553]}   # psoas_r-P4
      - {segment: thigh, from: hip, at: [-0.0198, 0.0654]}   # psoas_r-P5
    max_isometric_force: 4684
    optimal_fiber_length: 0.1083
    tendon_slack_length: 0.1733
    pennation_angle: 8 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  hamstrings:
    doc: biarticular hamstrings (semimembranosus, semitendinosus, biceps femoris long head), both legs lumped (gait10dof18musc hamstrings_r, line 1467)
    path:
      - pelvis_hamstrings_1
      - {segment: shank, from: knee, at: [-0.0196, -0.0284]}   # bifemlh_r-P2 (fitted)
      - {segment: shank, from: knee, at: [-0.0551, -0.0229]}   # bifemlh_r-P3
    max_isometric_force: 5400
    optimal_fiber_length: 0.1181
    tendon_slack_length: 0.3533
    pennation_angle: 0 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  bifemsh:
    doc: biceps femoris short head, both legs lumped (gait10dof18musc bifemsh_r, line 1554)
    path:
      - {segment: thigh, from: hip, at: [0.0081, 0.2303]}   # bifemsh_r-P1
      - {segment: shank, from: knee, at: [-0.0183, -0.0278]}   # bifemsh_r-P2 (fitted)
      - {segment: shank, from: knee, at: [-0.0551, -0.0229]}   # bifemsh_r-P3
    max_isometric_force: 1608
    optimal_fiber_length: 0.1847
    tendon_slack_length: 0.095
    pennation_angle: 23 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  rect_fem:
    doc: rectus femoris, both legs lumped (gait10dof18musc rect_fem_r, line 1837)
    path:
      - pelvis_rect_fem_1
      - {segment: shank, from: knee, at: [0.0264, 0.0368]}   # rect_fem_r-P3 (fitted)
    max_isometric_force: 2338
    optimal_fiber_length: 0.1209
    tendon_slack_length: 0.3288
    pennation_angle: 5 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  vasti:
    doc: vastus lateralis, medialis and intermedius, both legs lumped (gait10dof18musc vasti_r, line 1953)
    path:
      - {segment: thigh, from: hip, at: [0.034, 0.2096]}   # vas_int_r-P1
      - {segment: thigh, from: hip, at: [0.0391, 0.227]}   # vas_int_r-P2
      - {segment: shank, from: knee, at: [0.0272, 0.0316]}   # vas_int_r-P4 (fitted)
    max_isometric_force: 10000
    optimal_fiber_length: 0.0911
    tendon_slack_length: 0.1425
    pennation_angle: 3 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060

drawing:
  - [ankle, knee, hip]
  - [slider_start, slider_end]

outputs:
  knee_angle:   {expr: pi/2 + q2 - q1, unit: rad, doc: included knee angle}
  hip_x:        {expr: q3, unit: m, doc: slider position}
  slider_power: {expr: m3*q3''*q3', unit: W, doc: power at the slider (seed's P = m3 q3'' q3')}
