# Two-legged cyclist, one degree of freedom (Abbott 1995, seed 001, section
# 1.3.2), as pinned down in shared/spec/models.md sections 2 and 5.
# Seen from the cyclist's left: crank centre C at the origin, x to the right
# (rearward), y up; the bicycle moves toward -x, so forward pedalling turns the
# crank counter-clockwise. All angles from +x, counter-clockwise; e(a) =
# (cos a, sin a). The feet are fixed to the pedals and take no part.
# Limb data: Table A.1 of the seed (its listing CYCLIST.M swaps l1 and l2).
name: bicycle_1dof
description: >-
  Two-legged cyclist with the feet fixed to the pedals: one degree of freedom,
  the crank angle; hip and knee torques of both legs.
planar: true
gravity: [0, -g]

parameters:
  g:   {value: 9.8,  unit: m/s^2, doc: gravitational acceleration (the seed's value)}
  l1:  {value: 0.40, unit: m,  doc: thigh length (hip to knee)}
  l2:  {value: 0.45, unit: m,  doc: calf length (knee to ankle)}
  l5:  {value: 0.17, unit: m,  doc: crank arm length}
  m1:  {value: 2.83, unit: kg, doc: thigh mass}
  m2:  {value: 2.77, unit: kg, doc: calf mass}
  m5:  {value: 1.70, unit: kg, doc: mass of one crank arm}
  r1:  {value: 0.07, unit: m,  doc: thigh radius (uniform cylinder)}
  r2:  {value: 0.05, unit: m,  doc: calf radius}
  r5:  {value: 0.01, unit: m,  doc: crank arm radius}
  d:   {value: 0.60, unit: m,  doc: distance from the crank centre to the hip}
  xi:  {value: 85 deg, unit: rad, doc: "direction of the hip from the crank centre (upright 85 deg, recumbent 20 deg)"}
  c0:  {value: 0, unit: N m, doc: constant friction torque at the crank}
  c1:  {value: 0, unit: N m s/rad, doc: viscous resistance at the crank}
  c2:  {value: 0, unit: N m s^2/rad^2, doc: air drag at the crank}
  J_f: {value: 0, unit: kg m^2, doc: flywheel inertia added to the crank}

presets:
  upright:   {doc: "seat above the crank, eta = 5 deg", values: {xi: 85 deg}}
  recumbent: {doc: seat behind the crank, values: {xi: 20 deg}}

checks:
  - {positive: d, doc: "the seat distance d must be positive"}
  - {positive: l1 + l2 - d - l5, doc: "the legs cannot reach the pedals: the hip is farther than l1 + l2 from the farthest pedal position (d + l5); lower the seat (d)"}
  - {positive: d - l5 - sqrt((l1 - l2)^2), doc: "the legs cannot fold enough: the hip is closer than |l1 - l2| to the nearest pedal position (d - l5); raise the seat (d)"}

# Reference configuration: left pedal at top dead centre (theta4 = 90 deg).
coordinates:
  theta4:   {unit: rad, independent: true, guess: 90 deg, doc: crank angle of the left crank (TDC 90 deg)}
  theta1_l: {unit: rad, guess: 17.57 deg,  doc: "left thigh angle, direction knee -> hip"}
  theta2_l: {unit: rad, guess: 136.99 deg, doc: "left calf angle, direction ankle -> knee"}
  theta1_r: {unit: rad, guess: 59.33 deg,  doc: right thigh angle}
  theta2_r: {unit: rad, guess: 109.70 deg, doc: right calf angle}

points:
  C:   [0, 0]
  H:   [d*cos(xi), d*sin(xi)]
  P_l: [l5*cos(theta4), l5*sin(theta4)]
  K_l: [P_l.x + l2*cos(theta2_l), P_l.y + l2*sin(theta2_l)]
  H_l: [K_l.x + l1*cos(theta1_l), K_l.y + l1*sin(theta1_l)]
  P_r: [-P_l.x, -P_l.y]
  K_r: [P_r.x + l2*cos(theta2_r), P_r.y + l2*sin(theta2_r)]
  H_r: [K_r.x + l1*cos(theta1_r), K_r.y + l1*sin(theta1_r)]

# Uniform cylinders: centre of mass at the midpoint, I = m (3 r^2 + l^2) / 12.
# The two crank arms are one rigid body about C (their centres of mass cancel),
# with the flywheel.
segments:
  crank:   {mass: 2*m5, inertia: 2*(m5*(3*r5^2 + l5^2)/12 + m5*(l5/2)^2) + J_f, angle: theta4, com: C}
  calf_l:  {mass: m2, inertia: m2*(3*r2^2 + l2^2)/12, angle: theta2_l, com: [(P_l.x + K_l.x)/2, (P_l.y + K_l.y)/2]}
  thigh_l: {mass: m1, inertia: m1*(3*r1^2 + l1^2)/12, angle: theta1_l, com: [(K_l.x + H_l.x)/2, (K_l.y + H_l.y)/2]}
  calf_r:  {mass: m2, inertia: m2*(3*r2^2 + l2^2)/12, angle: theta2_r, com: [(P_r.x + K_r.x)/2, (P_r.y + K_r.y)/2]}
  thigh_r: {mass: m1, inertia: m1*(3*r1^2 + l1^2)/12, angle: theta1_r, com: [(K_r.x + H_r.x)/2, (K_r.y + H_r.y)/2]}

# Loop closure, two equations per leg: l5 e(theta4) + l2 e(theta2) + l1 e(theta1) = H.
constraints:
  - {name: hip_l, coincide: [H_l, H], doc: "left leg; its force: the frame's on the left thigh at the hip"}
  - {name: hip_r, coincide: [H_r, H], doc: "right leg; its force: the frame's on the right thigh at the hip"}

# The knee lies to the left of the directed line ankle -> hip: the knee
# angle theta1 + pi - theta2 is in (0, pi).
branch:
  - {positive: sin(theta2_l - theta1_l), doc: left knee in front}
  - {positive: sin(theta2_r - theta1_r), doc: right knee in front}

inputs:
  u_hl: {unit: N m, conjugate: theta1_l, doc: left hip torque}
  u_hr: {unit: N m, conjugate: theta1_r, doc: right hip torque}
  u_kl: {unit: N m, conjugate: theta1_l + pi - theta2_l, doc: left knee torque (on the knee angle)}
  u_kr: {unit: N m, conjugate: theta1_r + pi - theta2_r, doc: right knee torque}

# The resistance u_D = c0 + c1 theta4' + c2 theta4'^2 is conjugate to -theta4.
loads:
  crank_resistance: {torque: c0 + c1*theta4' + c2*theta4'^2, conjugate: -theta4, doc: "friction, viscous and air drag at the crank"}

outputs:
  knee_l: {expr: theta1_l + pi - theta2_l, unit: rad, doc: left knee angle (the seed's definition)}
  knee_r: {expr: theta1_r + pi - theta2_r, unit: rad, doc: right knee angle}
  input_power: {expr: u_hl*theta1_l' + u_hr*theta1_r' + u_kl*(theta1_l' - theta2_l') + u_kr*(theta1_r' - theta2_r'), unit: W, doc: power of the joint torques}
  resistance_power: {expr: -(c0 + c1*theta4' + c2*theta4'^2)*theta4', unit: W, doc: power of the crank resistance}

  # Constraint forces (issue 15). hip_l, hip_r: the force the frame exerts on
  # each thigh at the hip (coincide: [H_l, H]). The pedal force is the force
  # the foot exerts on the pedal, from Newton on the whole leg: the hip force
  # less the sum of the segments' m a_G and the leg's weight (each centre of
  # mass the midpoint of its segment, as in 'segments'). Effective force: its
  # component along the crank's direction of rotation, e_perp(theta4) on the
  # left, -e_perp(theta4) on the right (crank at theta4 + pi).
  pedal_l_x: {expr: "hip_l.x - (m2*(P_l.x'' + K_l.x'')/2 + m1*(K_l.x'' + H_l.x'')/2)", unit: N, doc: "left pedal force, x: the force the left foot exerts on the pedal at P_l, world frame (the hip force hip_l less the leg's mass times acceleration and its weight)"}
  pedal_l_y: {expr: "hip_l.y - (m2*(P_l.y'' + K_l.y'')/2 + m1*(K_l.y'' + H_l.y'')/2) - (m2 + m1)*g", unit: N, doc: "left pedal force, y (world frame)"}
  pedal_effective_l: {expr: "-(hip_l.x - (m2*(P_l.x'' + K_l.x'')/2 + m1*(K_l.x'' + H_l.x'')/2))*sin(theta4) + (hip_l.y - (m2*(P_l.y'' + K_l.y'')/2 + m1*(K_l.y'' + H_l.y'')/2) - (m2 + m1)*g)*cos(theta4)", unit: N, doc: "left effective pedal force: the component tangential to the crank, positive when it drives the crank forward (the foot's crank torque over l5)"}
  pedal_effectiveness_l: {expr: "(-(hip_l.x - (m2*(P_l.x'' + K_l.x'')/2 + m1*(K_l.x'' + H_l.x'')/2))*sin(theta4) + (hip_l.y - (m2*(P_l.y'' + K_l.y'')/2 + m1*(K_l.y'' + H_l.y'')/2) - (m2 + m1)*g)*cos(theta4))/sqrt((hip_l.x - (m2*(P_l.x'' + K_l.x'')/2 + m1*(K_l.x'' + H_l.x'')/2))^2 + (hip_l.y - (m2*(P_l.y'' + K_l.y'')/2 + m1*(K_l.y'' + H_l.y'')/2) - (m2 + m1)*g)^2)", unit: 1, doc: "left index of effectiveness: effective over resultant pedal force"}
  pedal_r_x: {expr: "hip_r.x - (m2*(P_r.x'' + K_r.x'')/2 + m1*(K_r.x'' + H_r.x'')/2)", unit: N, doc: "right pedal force, x: the force the right foot exerts on the pedal at P_r, world frame (the hip force hip_r less the leg's mass times acceleration and its weight)"}
  pedal_r_y: {expr: "hip_r.y - (m2*(P_r.y'' + K_r.y'')/2 + m1*(K_r.y'' + H_r.y'')/2) - (m2 + m1)*g", unit: N, doc: "right pedal force, y (world frame)"}
  pedal_effective_r: {expr: "(hip_r.x - (m2*(P_r.x'' + K_r.x'')/2 + m1*(K_r.x'' + H_r.x'')/2))*sin(theta4) - (hip_r.y - (m2*(P_r.y'' + K_r.y'')/2 + m1*(K_r.y'' + H_r.y'')/2) - (m2 + m1)*g)*cos(theta4)", unit: N, doc: "right effective pedal force: the component tangential to the crank, positive when it drives the crank forward (the foot's crank torque over l5)"}
  pedal_effectiveness_r: {expr: "((hip_r.x - (m2*(P_r.x'' + K_r.x'')/2 + m1*(K_r.x'' + H_r.x'')/2))*sin(theta4) - (hip_r.y - (m2*(P_r.y'' + K_r.y'')/2 + m1*(K_r.y'' + H_r.y'')/2) - (m2 + m1)*g)*cos(theta4))/sqrt((hip_r.x - (m2*(P_r.x'' + K_r.x'')/2 + m1*(K_r.x'' + H_r.x'')/2))^2 + (hip_r.y - (m2*(P_r.y'' + K_r.y'')/2 + m1*(K_r.y'' + H_r.y'')/2) - (m2 + m1)*g)^2)", unit: 1, doc: "right index of effectiveness: effective over resultant pedal force"}

drawing:
  - [C, P_l]
  - [C, P_r]
  - [P_l, K_l, H]
  - [P_r, K_r, H]
