# Muscle-driven two-legged cyclist (issue 15, item 3): the mechanics of
# bicycle_3dof.yaml (shared/spec/models.md sections 2, 3 and 5; this file
# repeats them, the model format has no include) with the joint torques
# replaced by nine Hill-type muscle-tendon units per leg (De Groote et al.
# 2016). Parameters and paths: OpenSim's gait10dof18musc (Delp et al. 1990,
# lumped), projected onto the sagittal plane and scaled to these segments by
# scripts/project_muscles.py; docs/muscles.md gives every number's source.
# The pelvis is fixed at the hip point H, tilted forward by pelvis_tilt.
name: bicycle_3dof_muscles
description: >-
  Two-legged cyclist with rigid feet on the pedals: three degrees of freedom
  (both foot angles and the crank angle), driven by nine muscles per leg.
planar: true
gravity: [0, -g]

parameters:
  g:   {value: 9.8,  unit: m/s^2, doc: gravitational acceleration (the seed's value)}
  l1:  {value: 0.40, unit: m,  doc: thigh length (hip to knee)}
  l2:  {value: 0.45, unit: m,  doc: calf length (knee to ankle)}
  l3:  {value: 0.21, unit: m,  doc: "foot, ankle to pedal"}
  l4:  {value: 0.07, unit: m,  doc: "foot, pedal to toe"}
  l5:  {value: 0.17, unit: m,  doc: crank arm length}
  m1:  {value: 2.83, unit: kg, doc: thigh mass}
  m2:  {value: 2.77, unit: kg, doc: calf mass}
  m3:  {value: 1.82, unit: kg, doc: "foot mass, ankle to pedal"}
  m4:  {value: 0.64, unit: kg, doc: "foot mass, pedal to toe"}
  m5:  {value: 1.70, unit: kg, doc: mass of one crank arm}
  r1:  {value: 0.07, unit: m,  doc: thigh radius (uniform cylinder)}
  r2:  {value: 0.05, unit: m,  doc: calf radius}
  r3:  {value: 0.04, unit: m,  doc: "foot radius, ankle to pedal"}
  r4:  {value: 0.04, unit: m,  doc: "foot radius, pedal to toe"}
  r5:  {value: 0.01, unit: m,  doc: crank arm radius}
  d:   {value: 0.60, unit: m,  doc: distance from the crank centre to the hip}
  xi:  {value: 85 deg, unit: rad, doc: "direction of the hip from the crank centre (upright 85 deg, recumbent 20 deg)"}
  gamma1: {value: 70 deg,  unit: rad, doc: "smallest knee-ankle-toe angle phi (physiological: 20 deg of dorsiflexion)"}
  gamma2: {value: 140 deg, unit: rad, doc: "largest knee-ankle-toe angle phi (physiological: 50 deg of plantarflexion)"}
  c0:  {value: 0, unit: N m, doc: constant friction torque at the crank}
  c1:  {value: 0, unit: N m s/rad, doc: viscous resistance at the crank}
  c2:  {value: 0, unit: N m s^2/rad^2, doc: air drag at the crank}
  J_f: {value: 0, unit: kg m^2, doc: flywheel inertia added to the crank}
  pelvis_tilt: {value: 20 deg, unit: rad, doc: "forward (anterior) tilt of the pelvis from its standing orientation in gait10dof18musc"}

presets:
  upright:   {doc: "seat above the crank, eta = 5 deg", values: {xi: 85 deg}}
  recumbent: {doc: seat behind the crank, values: {xi: 20 deg}}
  raised:    {doc: raised seat, values: {d: 0.8}}
  physiological:   {doc: "ankle range phi in [70, 140] deg (default)", values: {gamma1: 70 deg, gamma2: 140 deg}}
  seed_compatible: {doc: "ankle range phi in [15, 240] deg, the range the seed's statements imply", values: {gamma1: 15 deg, gamma2: 240 deg}}

checks:
  - {positive: d, doc: "the seat distance d must be positive"}
  - {positive: gamma2 - gamma1, doc: "the ankle range needs gamma1 < gamma2"}
  - {positive: gamma1, doc: "the ankle range needs gamma1 > 0"}
  - {positive: 2*pi - gamma2, doc: "the ankle range needs gamma2 < 360 deg"}

# Reference configuration: left pedal at top dead centre, both feet at
# theta3 = 77 deg (phi = 105.7 deg left, 122.7 deg right: inside the
# physiological range).
coordinates:
  theta3_l: {unit: rad, independent: true, guess: 77 deg, doc: left foot angle}
  theta3_r: {unit: rad, independent: true, guess: 77 deg, doc: right foot angle}
  theta4:   {unit: rad, independent: true, guess: 90 deg, doc: crank angle of the left crank (TDC 90 deg)}
  theta1_l: {unit: rad, guess: 1.045 deg,  doc: "left thigh angle, direction knee -> hip"}
  theta2_l: {unit: rad, guess: 151.34 deg, doc: "left calf angle, direction ankle -> knee"}
  theta1_r: {unit: rad, guess: 37.04 deg,  doc: right thigh angle}
  theta2_r: {unit: rad, guess: 134.29 deg, doc: right calf angle}

points:
  C:   [0, 0]
  H:   [d*cos(xi), d*sin(xi)]
  B_l: [l5*cos(theta4), l5*sin(theta4)]
  A_l: [B_l.x + l3*cos(theta3_l), B_l.y + l3*sin(theta3_l)]
  T_l: [B_l.x - l4*cos(theta3_l), B_l.y - l4*sin(theta3_l)]
  K_l: [A_l.x + l2*cos(theta2_l), A_l.y + l2*sin(theta2_l)]
  H_l: [K_l.x + l1*cos(theta1_l), K_l.y + l1*sin(theta1_l)]
  B_r: [-B_l.x, -B_l.y]
  A_r: [B_r.x + l3*cos(theta3_r), B_r.y + l3*sin(theta3_r)]
  T_r: [B_r.x - l4*cos(theta3_r), B_r.y - l4*sin(theta3_r)]
  K_r: [A_r.x + l2*cos(theta2_r), A_r.y + l2*sin(theta2_r)]
  H_r: [K_r.x + l1*cos(theta1_r), K_r.y + l1*sin(theta1_r)]
  # pelvis points (gait10dof18musc pelvis frame, relative to the hip centre, scaled 1.0105, turned by pelvis_tilt)
  pelvis_glut_max_1: [H.x + 0.0649*cos(pelvis_tilt) - 0.0846*sin(pelvis_tilt), H.y + 0.0649*sin(pelvis_tilt) + 0.0846*cos(pelvis_tilt)]   # glut_max_r-P1
  pelvis_glut_max_2: [H.x + 0.0676*cos(pelvis_tilt) - 0.0142*sin(pelvis_tilt), H.y + 0.0676*sin(pelvis_tilt) + 0.0142*cos(pelvis_tilt)]   # glut_max_r-P2
  pelvis_iliopsoas_1: [H.x - 0.0061*cos(pelvis_tilt) - 0.1564*sin(pelvis_tilt), H.y - 0.0061*sin(pelvis_tilt) + 0.1564*cos(pelvis_tilt)]   # psoas_r-P1
  pelvis_hamstrings_1: [H.x + 0.0558*cos(pelvis_tilt) + 0.0369*sin(pelvis_tilt), H.y + 0.0558*sin(pelvis_tilt) - 0.0369*cos(pelvis_tilt)]   # bifemlh_r-P1
  pelvis_rect_fem_1: [H.x - 0.0416*cos(pelvis_tilt) - 0.0354*sin(pelvis_tilt), H.y - 0.0416*sin(pelvis_tilt) + 0.0354*cos(pelvis_tilt)]   # rect_fem_r-P1

# Uniform cylinders: centre of mass at the midpoint, I = m (3 r^2 + l^2) / 12.
# Each foot is one rigid body of angle theta3 made of two cylinders, A-B and B-T.
segments:
  crank:   {mass: 2*m5, inertia: 2*(m5*(3*r5^2 + l5^2)/12 + m5*(l5/2)^2) + J_f, angle: theta4, com: C}
  heel_l:  {mass: m3, inertia: m3*(3*r3^2 + l3^2)/12, angle: theta3_l, com: [(A_l.x + B_l.x)/2, (A_l.y + B_l.y)/2]}
  toe_l:   {mass: m4, inertia: m4*(3*r4^2 + l4^2)/12, angle: theta3_l, com: [(B_l.x + T_l.x)/2, (B_l.y + T_l.y)/2]}
  calf_l:  {mass: m2, inertia: m2*(3*r2^2 + l2^2)/12, angle: theta2_l, com: [(A_l.x + K_l.x)/2, (A_l.y + K_l.y)/2]}
  thigh_l: {mass: m1, inertia: m1*(3*r1^2 + l1^2)/12, angle: theta1_l, com: [(K_l.x + H_l.x)/2, (K_l.y + H_l.y)/2]}
  heel_r:  {mass: m3, inertia: m3*(3*r3^2 + l3^2)/12, angle: theta3_r, com: [(A_r.x + B_r.x)/2, (A_r.y + B_r.y)/2]}
  toe_r:   {mass: m4, inertia: m4*(3*r4^2 + l4^2)/12, angle: theta3_r, com: [(B_r.x + T_r.x)/2, (B_r.y + T_r.y)/2]}
  calf_r:  {mass: m2, inertia: m2*(3*r2^2 + l2^2)/12, angle: theta2_r, com: [(A_r.x + K_r.x)/2, (A_r.y + K_r.y)/2]}
  thigh_r: {mass: m1, inertia: m1*(3*r1^2 + l1^2)/12, angle: theta1_r, com: [(K_r.x + H_r.x)/2, (K_r.y + H_r.y)/2]}

# Loop closure per leg: l5 e(theta4) + l3 e(theta3) + l2 e(theta2) + l1 e(theta1) = H.
constraints:
  - {coincide: [H_l, H], doc: left leg}
  - {coincide: [H_r, H], doc: right leg}

branch:
  - {positive: sin(theta2_l - theta1_l), doc: left knee in front}
  - {positive: sin(theta2_r - theta1_r), doc: right knee in front}

loads:
  crank_resistance: {torque: c0 + c1*theta4' + c2*theta4'^2, conjugate: -theta4, doc: "friction, viscous and air drag at the crank"}

# Nine muscles per leg (the right leg's the same with _r segments and points).
# Paths: pelvis points (above), then {segment, from, at} offsets in the segment
# frames (x along the segment's angle, y 90 deg counter-clockwise from it).
# Excitations are the inputs, one per muscle, in this order.
muscles:
  glut_max_l:
    doc: gluteus maximus, left (gait10dof18musc glut_max_r, line 1641)
    path:
      - pelvis_glut_max_1
      - pelvis_glut_max_2
      - {segment: thigh_l, from: H_l, at: [-0.054, -0.0424]}   # glut_max_r-P3
      - {segment: thigh_l, from: H_l, at: [-0.1028, -0.0146]}   # glut_max_r-P4
    max_isometric_force: 1944
    optimal_fiber_length: 0.1485
    tendon_slack_length: 0.1283
    pennation_angle: 0 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  iliopsoas_l:
    doc: iliacus and psoas, left (gait10dof18musc iliopsoas_r, line 1734)
    path:
      - pelvis_iliopsoas_1
      - {segment: thigh_l, from: H_l, at: [-0.0512, 0.0022]}   # psoas_r-P4
      - {segment: thigh_l, from: H_l, at: [-0.0605, -0.0183]}   # psoas_r-P5
    max_isometric_force: 2342
    optimal_fiber_length: 0.1003
    tendon_slack_length: 0.1605
    pennation_angle: 8 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  hamstrings_l:
    doc: biarticular hamstrings (semimembranosus, semitendinosus, biceps femoris long head), left (gait10dof18musc hamstrings_r, line 1467)
    path:
      - pelvis_hamstrings_1
      - {segment: calf_l, from: K_l, at: [-0.0209, -0.0303]}   # bifemlh_r-P2 (fitted)
      - {segment: calf_l, from: K_l, at: [-0.0589, -0.0245]}   # bifemlh_r-P3
    max_isometric_force: 2700
    optimal_fiber_length: 0.11
    tendon_slack_length: 0.3291
    pennation_angle: 0 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  bifemsh_l:
    doc: biceps femoris short head, left (gait10dof18musc bifemsh_r, line 1554)
    path:
      - {segment: thigh_l, from: H_l, at: [-0.2132, 0.0075]}   # bifemsh_r-P1
      - {segment: calf_l, from: K_l, at: [-0.0196, -0.0297]}   # bifemsh_r-P2 (fitted)
      - {segment: calf_l, from: K_l, at: [-0.0589, -0.0245]}   # bifemsh_r-P3
    max_isometric_force: 804
    optimal_fiber_length: 0.1744
    tendon_slack_length: 0.0897
    pennation_angle: 23 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  rect_fem_l:
    doc: rectus femoris, left (gait10dof18musc rect_fem_r, line 1837)
    path:
      - pelvis_rect_fem_1
      - {segment: calf_l, from: K_l, at: [0.0283, 0.0393]}   # rect_fem_r-P3 (fitted)
    max_isometric_force: 1169
    optimal_fiber_length: 0.1126
    tendon_slack_length: 0.3063
    pennation_angle: 5 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  vasti_l:
    doc: vastus lateralis, medialis and intermedius, left (gait10dof18musc vasti_r, line 1953)
    path:
      - {segment: thigh_l, from: H_l, at: [-0.1941, 0.0315]}   # vas_int_r-P1
      - {segment: thigh_l, from: H_l, at: [-0.2102, 0.0362]}   # vas_int_r-P2
      - {segment: calf_l, from: K_l, at: [0.0291, 0.0338]}   # vas_int_r-P4 (fitted)
    max_isometric_force: 5000
    optimal_fiber_length: 0.0852
    tendon_slack_length: 0.1331
    pennation_angle: 3 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  gastroc_l:
    doc: gastrocnemius (medial and lateral), left (gait10dof18musc gastroc_r, line 2075)
    path:
      - {segment: thigh_l, from: H_l, at: [-0.3864, -0.0132]}   # med_gas_r-P2 (fitted)
      - {segment: heel_l, from: A_l, at: [0.0653, -0.0398]}   # med_gas_r-P3
    max_isometric_force: 2500
    optimal_fiber_length: 0.0653
    tendon_slack_length: 0.4243
    pennation_angle: 17 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  soleus_l:
    doc: soleus, left (gait10dof18musc soleus_r, line 2166)
    path:
      - {segment: calf_l, from: K_l, at: [-0.1604, -0.0025]}   # soleus_r-P1
      - {segment: heel_l, from: A_l, at: [0.0653, -0.0398]}   # soleus_r-P2
    max_isometric_force: 5137
    optimal_fiber_length: 0.054
    tendon_slack_length: 0.27
    pennation_angle: 25 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  tib_ant_l:
    doc: tibialis anterior, left (gait10dof18musc tib_ant_r, line 2247)
    path:
      - {segment: calf_l, from: K_l, at: [-0.17, 0.0187]}   # tib_ant_r-P1
      - {segment: calf_l, from: K_l, at: [-0.4135, 0.0344]}   # tib_ant_r-P2
      - {segment: heel_l, from: A_l, at: [-0.1101, -0.0018]}   # tib_ant_r-P3
    max_isometric_force: 3000
    optimal_fiber_length: 0.1121
    tendon_slack_length: 0.255
    pennation_angle: 5 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  glut_max_r:
    doc: gluteus maximus, right (gait10dof18musc glut_max_r, line 1641)
    path:
      - pelvis_glut_max_1
      - pelvis_glut_max_2
      - {segment: thigh_r, from: H_r, at: [-0.054, -0.0424]}   # glut_max_r-P3
      - {segment: thigh_r, from: H_r, at: [-0.1028, -0.0146]}   # glut_max_r-P4
    max_isometric_force: 1944
    optimal_fiber_length: 0.1485
    tendon_slack_length: 0.1283
    pennation_angle: 0 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  iliopsoas_r:
    doc: iliacus and psoas, right (gait10dof18musc iliopsoas_r, line 1734)
    path:
      - pelvis_iliopsoas_1
      - {segment: thigh_r, from: H_r, at: [-0.0512, 0.0022]}   # psoas_r-P4
      - {segment: thigh_r, from: H_r, at: [-0.0605, -0.0183]}   # psoas_r-P5
    max_isometric_force: 2342
    optimal_fiber_length: 0.1003
    tendon_slack_length: 0.1605
    pennation_angle: 8 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  hamstrings_r:
    doc: biarticular hamstrings (semimembranosus, semitendinosus, biceps femoris long head), right (gait10dof18musc hamstrings_r, line 1467)
    path:
      - pelvis_hamstrings_1
      - {segment: calf_r, from: K_r, at: [-0.0209, -0.0303]}   # bifemlh_r-P2 (fitted)
      - {segment: calf_r, from: K_r, at: [-0.0589, -0.0245]}   # bifemlh_r-P3
    max_isometric_force: 2700
    optimal_fiber_length: 0.11
    tendon_slack_length: 0.3291
    pennation_angle: 0 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  bifemsh_r:
    doc: biceps femoris short head, right (gait10dof18musc bifemsh_r, line 1554)
    path:
      - {segment: thigh_r, from: H_r, at: [-0.2132, 0.0075]}   # bifemsh_r-P1
      - {segment: calf_r, from: K_r, at: [-0.0196, -0.0297]}   # bifemsh_r-P2 (fitted)
      - {segment: calf_r, from: K_r, at: [-0.0589, -0.0245]}   # bifemsh_r-P3
    max_isometric_force: 804
    optimal_fiber_length: 0.1744
    tendon_slack_length: 0.0897
    pennation_angle: 23 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  rect_fem_r:
    doc: rectus femoris, right (gait10dof18musc rect_fem_r, line 1837)
    path:
      - pelvis_rect_fem_1
      - {segment: calf_r, from: K_r, at: [0.0283, 0.0393]}   # rect_fem_r-P3 (fitted)
    max_isometric_force: 1169
    optimal_fiber_length: 0.1126
    tendon_slack_length: 0.3063
    pennation_angle: 5 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  vasti_r:
    doc: vastus lateralis, medialis and intermedius, right (gait10dof18musc vasti_r, line 1953)
    path:
      - {segment: thigh_r, from: H_r, at: [-0.1941, 0.0315]}   # vas_int_r-P1
      - {segment: thigh_r, from: H_r, at: [-0.2102, 0.0362]}   # vas_int_r-P2
      - {segment: calf_r, from: K_r, at: [0.0291, 0.0338]}   # vas_int_r-P4 (fitted)
    max_isometric_force: 5000
    optimal_fiber_length: 0.0852
    tendon_slack_length: 0.1331
    pennation_angle: 3 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  gastroc_r:
    doc: gastrocnemius (medial and lateral), right (gait10dof18musc gastroc_r, line 2075)
    path:
      - {segment: thigh_r, from: H_r, at: [-0.3864, -0.0132]}   # med_gas_r-P2 (fitted)
      - {segment: heel_r, from: A_r, at: [0.0653, -0.0398]}   # med_gas_r-P3
    max_isometric_force: 2500
    optimal_fiber_length: 0.0653
    tendon_slack_length: 0.4243
    pennation_angle: 17 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  soleus_r:
    doc: soleus, right (gait10dof18musc soleus_r, line 2166)
    path:
      - {segment: calf_r, from: K_r, at: [-0.1604, -0.0025]}   # soleus_r-P1
      - {segment: heel_r, from: A_r, at: [0.0653, -0.0398]}   # soleus_r-P2
    max_isometric_force: 5137
    optimal_fiber_length: 0.054
    tendon_slack_length: 0.27
    pennation_angle: 25 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060
  tib_ant_r:
    doc: tibialis anterior, right (gait10dof18musc tib_ant_r, line 2247)
    path:
      - {segment: calf_r, from: K_r, at: [-0.17, 0.0187]}   # tib_ant_r-P1
      - {segment: calf_r, from: K_r, at: [-0.4135, 0.0344]}   # tib_ant_r-P2
      - {segment: heel_r, from: A_r, at: [-0.1101, -0.0018]}   # tib_ant_r-P3
    max_isometric_force: 3000
    optimal_fiber_length: 0.1121
    tendon_slack_length: 0.255
    pennation_angle: 5 deg
    max_contraction_velocity: 10
    activation_time: 0.015
    deactivation_time: 0.060

outputs:
  knee_l: {expr: theta1_l + pi - theta2_l, unit: rad, doc: left knee angle}
  knee_r: {expr: theta1_r + pi - theta2_r, unit: rad, doc: right knee angle}
  phi_l:  {expr: pi - theta2_l + theta3_l, unit: rad, doc: left knee-ankle-toe angle}
  phi_r:  {expr: pi - theta2_r + theta3_r, unit: rad, doc: right knee-ankle-toe angle}
  resistance_power: {expr: -(c0 + c1*theta4' + c2*theta4'^2)*theta4', unit: W, doc: power of the crank resistance}

drawing:
  - [C, B_l]
  - [C, B_r]
  - [T_l, B_l, A_l, K_l, H]
  - [T_r, B_r, A_r, K_r, H]
