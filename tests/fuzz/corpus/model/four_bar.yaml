# A planar four-bar linkage, the classic closed-loop test case
# (shared/spec/models.md section 4). Ground pivots O = (0, 0) and D = (l0, 0);
# crank O-B, coupler B-C, rocker D-C; absolute link angles from +x,
# counter-clockwise. Grashof crank-rocker: l1 + l2 <= l0 + l3, so the crank
# turns fully. Branch: the coupler-rocker joint C above the line B-D.
name: four_bar
description: >-
  Planar four-bar linkage (crank-rocker) driven by a torque at the crank, with
  viscous damping at the crank pivot.
planar: true
gravity: [0, -g]

parameters:
  g:  {value: 9.81, unit: m/s^2, doc: gravitational acceleration}
  l0: {value: 0.8,  unit: m,     doc: ground link O-D}
  l1: {value: 0.3,  unit: m,     doc: crank O-B}
  l2: {value: 0.9,  unit: m,     doc: coupler B-C}
  l3: {value: 0.6,  unit: m,     doc: rocker D-C}
  m1: {value: 1.0,  unit: kg,    doc: crank mass (uniform bar)}
  m2: {value: 2.0,  unit: kg,    doc: coupler mass (uniform bar)}
  m3: {value: 1.5,  unit: kg,    doc: rocker mass (uniform bar)}
  c:  {value: 0.05, unit: N m s/rad, doc: viscous damping at the crank pivot}

coordinates:
  theta1: {unit: rad, independent: true, guess: 90 deg, doc: crank angle}
  theta2: {unit: rad, guess: 19.33 deg, doc: coupler angle}
  theta3: {unit: rad, guess: 85.29 deg, doc: rocker angle}

points:
  O: [0, 0]
  D: [l0, 0]
  B: [l1*cos(theta1), l1*sin(theta1)]
  C: [B.x + l2*cos(theta2), B.y + l2*sin(theta2)]
  C_rocker: [l0 + l3*cos(theta3), l3*sin(theta3)]

segments:
  crank:   {mass: m1, inertia: m1*l1^2/12, angle: theta1, com: [B.x/2, B.y/2]}
  coupler: {mass: m2, inertia: m2*l2^2/12, angle: theta2, com: [(B.x + C.x)/2, (B.y + C.y)/2]}
  rocker:  {mass: m3, inertia: m3*l3^2/12, angle: theta3, com: [(l0 + C_rocker.x)/2, C_rocker.y/2]}

constraints:
  - {coincide: [C, C_rocker]}

# C stays on the left of the directed line B -> D (elbow up).
branch:
  - {positive: (D.x - B.x)*(C.y - B.y) - (D.y - B.y)*(C.x - B.x), doc: C above the line B-D}

inputs:
  tau: {unit: N m, conjugate: theta1, doc: motor torque at the crank}

loads:
  crank_damping: {torque: -c*theta1', conjugate: theta1, doc: viscous damping at the crank pivot}

drawing:
  - [O, B, C, D, O]

outputs:
  transmission_angle: {expr: theta3 - theta2, unit: rad, doc: angle between coupler and rocker}
  crank_power: {expr: tau*theta1', unit: W, doc: power of the crank torque}
