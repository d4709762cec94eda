# Two-legged cyclist, three degrees of freedom (Abbott 1995, seed 001,
# section 1.3.1), as pinned down in shared/spec/models.md sections 2, 3 and 5:
# bicycle_1dof with a rigid foot between the calf and the pedal.
# Points of the left foot: ankle A, pedal spindle B, toe T, with B between A
# and T. theta3 is measured on axes turned 180 deg: theta3 = 0 is a level foot
# with the toes forward (toward -x), theta3 > 0 puts the ankle above the toes.
name: bicycle_3dof
description: >-
  Two-legged cyclist with rigid feet on the pedals: three degrees of freedom
  (both foot angles and the crank angle); ankle, hip and knee torques.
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
  - {name: hip_l, coincide: [H_l, H], doc: "left leg; its force: the frame's on the left thigh at the hip"}
  - {name: hip_r, coincide: [H_r, H], doc: "right leg; its force: the frame's on the right thigh at the hip"}

branch:
  - {positive: sin(theta2_l - theta1_l), doc: left knee in front}
  - {positive: sin(theta2_r - theta1_r), doc: right knee in front}

inputs:
  u_al: {unit: N m, conjugate: pi - theta2_l + theta3_l, doc: left ankle torque (on the knee-ankle-toe angle phi)}
  u_ar: {unit: N m, conjugate: pi - theta2_r + theta3_r, doc: right ankle torque}
  u_hl: {unit: N m, conjugate: theta1_l, doc: left hip torque}
  u_hr: {unit: N m, conjugate: theta1_r, doc: right hip torque}
  u_kl: {unit: N m, conjugate: theta1_l + pi - theta2_l, doc: left knee torque (on the knee angle)}
  u_kr: {unit: N m, conjugate: theta1_r + pi - theta2_r, doc: right knee torque}

loads:
  crank_resistance: {torque: c0 + c1*theta4' + c2*theta4'^2, conjugate: -theta4, doc: "friction, viscous and air drag at the crank"}

outputs:
  knee_l: {expr: theta1_l + pi - theta2_l, unit: rad, doc: left knee angle}
  knee_r: {expr: theta1_r + pi - theta2_r, unit: rad, doc: right knee angle}
  phi_l:  {expr: pi - theta2_l + theta3_l, unit: rad, doc: left knee-ankle-toe angle}
  phi_r:  {expr: pi - theta2_r + theta3_r, unit: rad, doc: right knee-ankle-toe angle}
  input_power: {expr: u_al*(theta3_l' - theta2_l') + u_ar*(theta3_r' - theta2_r') + u_hl*theta1_l' + u_hr*theta1_r' + u_kl*(theta1_l' - theta2_l') + u_kr*(theta1_r' - theta2_r'), unit: W, doc: power of the joint torques}
  resistance_power: {expr: -(c0 + c1*theta4' + c2*theta4'^2)*theta4', unit: W, doc: power of the crank resistance}

  # Constraint forces (issue 15). hip_l, hip_r: the force the frame exerts on
  # each thigh at the hip (coincide: [H_l, H]). The pedal force is the force
  # the foot exerts on the pedal, from Newton on the whole leg: the hip force
  # less the sum of the segments' m a_G and the leg's weight (each centre of
  # mass the midpoint of its segment, as in 'segments'). Effective force: its
  # component along the crank's direction of rotation, e_perp(theta4) on the
  # left, -e_perp(theta4) on the right (crank at theta4 + pi).
  pedal_l_x: {expr: "hip_l.x - (m3*(A_l.x'' + B_l.x'')/2 + m4*(B_l.x'' + T_l.x'')/2 + m2*(A_l.x'' + K_l.x'')/2 + m1*(K_l.x'' + H_l.x'')/2)", unit: N, doc: "left pedal force, x: the force the left foot exerts on the pedal at B_l, world frame (the hip force hip_l less the leg's mass times acceleration and its weight)"}
  pedal_l_y: {expr: "hip_l.y - (m3*(A_l.y'' + B_l.y'')/2 + m4*(B_l.y'' + T_l.y'')/2 + m2*(A_l.y'' + K_l.y'')/2 + m1*(K_l.y'' + H_l.y'')/2) - (m3 + m4 + m2 + m1)*g", unit: N, doc: "left pedal force, y (world frame)"}
  pedal_effective_l: {expr: "-(hip_l.x - (m3*(A_l.x'' + B_l.x'')/2 + m4*(B_l.x'' + T_l.x'')/2 + m2*(A_l.x'' + K_l.x'')/2 + m1*(K_l.x'' + H_l.x'')/2))*sin(theta4) + (hip_l.y - (m3*(A_l.y'' + B_l.y'')/2 + m4*(B_l.y'' + T_l.y'')/2 + m2*(A_l.y'' + K_l.y'')/2 + m1*(K_l.y'' + H_l.y'')/2) - (m3 + m4 + m2 + m1)*g)*cos(theta4)", unit: N, doc: "left effective pedal force: the component tangential to the crank, positive when it drives the crank forward (the foot's crank torque over l5)"}
  pedal_effectiveness_l: {expr: "(-(hip_l.x - (m3*(A_l.x'' + B_l.x'')/2 + m4*(B_l.x'' + T_l.x'')/2 + m2*(A_l.x'' + K_l.x'')/2 + m1*(K_l.x'' + H_l.x'')/2))*sin(theta4) + (hip_l.y - (m3*(A_l.y'' + B_l.y'')/2 + m4*(B_l.y'' + T_l.y'')/2 + m2*(A_l.y'' + K_l.y'')/2 + m1*(K_l.y'' + H_l.y'')/2) - (m3 + m4 + m2 + m1)*g)*cos(theta4))/sqrt((hip_l.x - (m3*(A_l.x'' + B_l.x'')/2 + m4*(B_l.x'' + T_l.x'')/2 + m2*(A_l.x'' + K_l.x'')/2 + m1*(K_l.x'' + H_l.x'')/2))^2 + (hip_l.y - (m3*(A_l.y'' + B_l.y'')/2 + m4*(B_l.y'' + T_l.y'')/2 + m2*(A_l.y'' + K_l.y'')/2 + m1*(K_l.y'' + H_l.y'')/2) - (m3 + m4 + m2 + m1)*g)^2)", unit: 1, doc: "left index of effectiveness: effective over resultant pedal force"}
  pedal_r_x: {expr: "hip_r.x - (m3*(A_r.x'' + B_r.x'')/2 + m4*(B_r.x'' + T_r.x'')/2 + m2*(A_r.x'' + K_r.x'')/2 + m1*(K_r.x'' + H_r.x'')/2)", unit: N, doc: "right pedal force, x: the force the right foot exerts on the pedal at B_r, world frame (the hip force hip_r less the leg's mass times acceleration and its weight)"}
  pedal_r_y: {expr: "hip_r.y - (m3*(A_r.y'' + B_r.y'')/2 + m4*(B_r.y'' + T_r.y'')/2 + m2*(A_r.y'' + K_r.y'')/2 + m1*(K_r.y'' + H_r.y'')/2) - (m3 + m4 + m2 + m1)*g", unit: N, doc: "right pedal force, y (world frame)"}
  pedal_effective_r: {expr: "(hip_r.x - (m3*(A_r.x'' + B_r.x'')/2 + m4*(B_r.x'' + T_r.x'')/2 + m2*(A_r.x'' + K_r.x'')/2 + m1*(K_r.x'' + H_r.x'')/2))*sin(theta4) - (hip_r.y - (m3*(A_r.y'' + B_r.y'')/2 + m4*(B_r.y'' + T_r.y'')/2 + m2*(A_r.y'' + K_r.y'')/2 + m1*(K_r.y'' + H_r.y'')/2) - (m3 + m4 + m2 + m1)*g)*cos(theta4)", unit: N, doc: "right effective pedal force: the component tangential to the crank, positive when it drives the crank forward (the foot's crank torque over l5)"}
  pedal_effectiveness_r: {expr: "((hip_r.x - (m3*(A_r.x'' + B_r.x'')/2 + m4*(B_r.x'' + T_r.x'')/2 + m2*(A_r.x'' + K_r.x'')/2 + m1*(K_r.x'' + H_r.x'')/2))*sin(theta4) - (hip_r.y - (m3*(A_r.y'' + B_r.y'')/2 + m4*(B_r.y'' + T_r.y'')/2 + m2*(A_r.y'' + K_r.y'')/2 + m1*(K_r.y'' + H_r.y'')/2) - (m3 + m4 + m2 + m1)*g)*cos(theta4))/sqrt((hip_r.x - (m3*(A_r.x'' + B_r.x'')/2 + m4*(B_r.x'' + T_r.x'')/2 + m2*(A_r.x'' + K_r.x'')/2 + m1*(K_r.x'' + H_r.x'')/2))^2 + (hip_r.y - (m3*(A_r.y'' + B_r.y'')/2 + m4*(B_r.y'' + T_r.y'')/2 + m2*(A_r.y'' + K_r.y'')/2 + m1*(K_r.y'' + H_r.y'')/2) - (m3 + m4 + m2 + m1)*g)^2)", unit: 1, doc: "right index of effectiveness: effective over resultant pedal force"}

drawing:
  - [C, B_l]
  - [C, B_r]
  - [T_l, B_l, A_l, K_l, H]
  - [T_r, B_r, A_r, K_r, H]
