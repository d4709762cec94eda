# Made by `biodyn-gen chain 1`; do not edit (a test compares it).
# A planar chain of 1 uniform links hanging from a fixed pin at the origin
# (shared/spec/models.md section 4). q_i: absolute angle of link i from the
# downward vertical, counter-clockwise. u_i: torque at joint i, conjugate to
# the relative angle q_i - q_(i-1).
name: pendulum_chain_1
description: Planar chain of 1 uniform links hanging from a pin, absolute link angles.
planar: true
gravity: [0, -g]

parameters:
  g: {value: 9.81, unit: m/s^2, doc: gravitational acceleration}
  m1: {value: 1.0, unit: kg, doc: mass of link 1}
  L1: {value: 0.5, unit: m, doc: length of link 1}

coordinates:
  q1: {unit: rad, independent: true, doc: angle of link 1 from the downward vertical}

points:
  j1: [0, 0]
  j2: [j1.x + L1*sin(q1), j1.y - L1*cos(q1)]

segments:
  link1: {mass: m1, inertia: m1*L1^2/12, angle: q1, com: [(j1.x + j2.x)/2, (j1.y + j2.y)/2]}

inputs:
  u1: {unit: N m, conjugate: q1, doc: torque at joint 1}

outputs:
  tip_x: {expr: j2.x, unit: m, doc: tip of the last link}
  tip_y: {expr: j2.y, unit: m, doc: tip of the last link}
