# bad model: muscle negative time
name: base
description: small four-bar linkage
planar: true
gravity: [0, -g]

parameters:
  g:  {value: 9.81, unit: m/s^2}
  l0: {value: 0.8, unit: m}
  l1: {value: 0.3, unit: m}
  l2: {value: 0.9, unit: m}
  l3: {value: 0.6, unit: m}
  m1: {value: 1.0, unit: kg}
  m2: {value: 2.0, unit: kg}
  m3: {value: 1.5, unit: kg}
  c:  {value: 0.05, unit: N m s/rad}

presets:
  long_crank: {l1: 0.35}

coordinates:
  q1: {independent: true, guess: 90 deg}
  q2: {guess: 19.33 deg}
  q3: {guess: 85.29 deg}

points:
  D: [l0, 0]
  B: [l1*cos(q1), l1*sin(q1)]
  C: [B.x + l2*cos(q2), B.y + l2*sin(q2)]
  E: [l0 + l3*cos(q3), l3*sin(q3)]

segments:
  crank:   {mass: m1, inertia: m1*l1^2/12, angle: q1, com: [B.x/2, B.y/2]}
  coupler: {mass: m2, inertia: m2*l2^2/12, angle: q2, com: [(B.x + C.x)/2, (B.y + C.y)/2]}
  rocker:  {mass: m3, inertia: m3*l3^2/12, angle: q3, com: [(l0 + E.x)/2, E.y/2]}

constraints:
  - {coincide: [C, E]}

branch:
  - {positive: (D.x - B.x)*(C.y - B.y) - (D.y - B.y)*(C.x - B.x)}

inputs:
  tau: {unit: N m, conjugate: q1}

loads:
  damping: {torque: -c*q1', conjugate: q1}

outputs:
  transmission: {expr: q3 - q2, unit: rad}
  power: {expr: tau*q1', unit: W}

muscles:
  lifter:
    path: [{segment: ground, at: [0.1, 0.4]}, {segment: crank, from: B, at: [-0.05, 0.0]}]
    max_isometric_force: 500
    optimal_fiber_length: 0.1
    tendon_slack_length: 0.2
    activation_time: -0.01
