# Made by `biodyn-gen chain 10`; do not edit (a test compares it).
# A planar chain of 10 uniform links hanging from a fixed pin at the origin
# (shared/spec/models.md section 4). q_i: absolute angle of link i from the
# downward vertical, counter-clockwise. u_i: torque at joint i, conjugate to
# the relative angle q_i - q_(i-1).
name: pendulum_chain_10
description: Planar chain of 10 uniform links hanging from a pin, absolute link angles.
planar: true
gravity: [0, -g]

parameters:
  g: {value: 9.81, unit: m/s^2, doc: gravitational acceleration}
  m1: {value: 1.0, unit: kg, doc: mass of link 1}
  L1: {value: 0.5, unit: m, doc: length of link 1}
  m2: {value: 1.0, unit: kg, doc: mass of link 2}
  L2: {value: 0.5, unit: m, doc: length of link 2}
  m3: {value: 1.0, unit: kg, doc: mass of link 3}
  L3: {value: 0.5, unit: m, doc: length of link 3}
  m4: {value: 1.0, unit: kg, doc: mass of link 4}
  L4: {value: 0.5, unit: m, doc: length of link 4}
  m5: {value: 1.0, unit: kg, doc: mass of link 5}
  L5: {value: 0.5, unit: m, doc: length of link 5}
  m6: {value: 1.0, unit: kg, doc: mass of link 6}
  L6: {value: 0.5, unit: m, doc: length of link 6}
  m7: {value: 1.0, unit: kg, doc: mass of link 7}
  L7: {value: 0.5, unit: m, doc: length of link 7}
  m8: {value: 1.0, unit: kg, doc: mass of link 8}
  L8: {value: 0.5, unit: m, doc: length of link 8}
  m9: {value: 1.0, unit: kg, doc: mass of link 9}
  L9: {value: 0.5, unit: m, doc: length of link 9}
  m10: {value: 1.0, unit: kg, doc: mass of link 10}
  L10: {value: 0.5, unit: m, doc: length of link 10}

coordinates:
  q1: {unit: rad, independent: true, doc: angle of link 1 from the downward vertical}
  q2: {unit: rad, independent: true, doc: angle of link 2 from the downward vertical}
  q3: {unit: rad, independent: true, doc: angle of link 3 from the downward vertical}
  q4: {unit: rad, independent: true, doc: angle of link 4 from the downward vertical}
  q5: {unit: rad, independent: true, doc: angle of link 5 from the downward vertical}
  q6: {unit: rad, independent: true, doc: angle of link 6 from the downward vertical}
  q7: {unit: rad, independent: true, doc: angle of link 7 from the downward vertical}
  q8: {unit: rad, independent: true, doc: angle of link 8 from the downward vertical}
  q9: {unit: rad, independent: true, doc: angle of link 9 from the downward vertical}
  q10: {unit: rad, independent: true, doc: angle of link 10 from the downward vertical}

points:
  j1: [0, 0]
  j2: [j1.x + L1*sin(q1), j1.y - L1*cos(q1)]
  j3: [j2.x + L2*sin(q2), j2.y - L2*cos(q2)]
  j4: [j3.x + L3*sin(q3), j3.y - L3*cos(q3)]
  j5: [j4.x + L4*sin(q4), j4.y - L4*cos(q4)]
  j6: [j5.x + L5*sin(q5), j5.y - L5*cos(q5)]
  j7: [j6.x + L6*sin(q6), j6.y - L6*cos(q6)]
  j8: [j7.x + L7*sin(q7), j7.y - L7*cos(q7)]
  j9: [j8.x + L8*sin(q8), j8.y - L8*cos(q8)]
  j10: [j9.x + L9*sin(q9), j9.y - L9*cos(q9)]
  j11: [j10.x + L10*sin(q10), j10.y - L10*cos(q10)]

segments:
  link1: {mass: m1, inertia: m1*L1^2/12, angle: q1, com: [(j1.x + j2.x)/2, (j1.y + j2.y)/2]}
  link2: {mass: m2, inertia: m2*L2^2/12, angle: q2, com: [(j2.x + j3.x)/2, (j2.y + j3.y)/2]}
  link3: {mass: m3, inertia: m3*L3^2/12, angle: q3, com: [(j3.x + j4.x)/2, (j3.y + j4.y)/2]}
  link4: {mass: m4, inertia: m4*L4^2/12, angle: q4, com: [(j4.x + j5.x)/2, (j4.y + j5.y)/2]}
  link5: {mass: m5, inertia: m5*L5^2/12, angle: q5, com: [(j5.x + j6.x)/2, (j5.y + j6.y)/2]}
  link6: {mass: m6, inertia: m6*L6^2/12, angle: q6, com: [(j6.x + j7.x)/2, (j6.y + j7.y)/2]}
  link7: {mass: m7, inertia: m7*L7^2/12, angle: q7, com: [(j7.x + j8.x)/2, (j7.y + j8.y)/2]}
  link8: {mass: m8, inertia: m8*L8^2/12, angle: q8, com: [(j8.x + j9.x)/2, (j8.y + j9.y)/2]}
  link9: {mass: m9, inertia: m9*L9^2/12, angle: q9, com: [(j9.x + j10.x)/2, (j9.y + j10.y)/2]}
  link10: {mass: m10, inertia: m10*L10^2/12, angle: q10, com: [(j10.x + j11.x)/2, (j10.y + j11.y)/2]}

inputs:
  u1: {unit: N m, conjugate: q1, doc: torque at joint 1}
  u2: {unit: N m, conjugate: q2 - q1, doc: torque at joint 2}
  u3: {unit: N m, conjugate: q3 - q2, doc: torque at joint 3}
  u4: {unit: N m, conjugate: q4 - q3, doc: torque at joint 4}
  u5: {unit: N m, conjugate: q5 - q4, doc: torque at joint 5}
  u6: {unit: N m, conjugate: q6 - q5, doc: torque at joint 6}
  u7: {unit: N m, conjugate: q7 - q6, doc: torque at joint 7}
  u8: {unit: N m, conjugate: q8 - q7, doc: torque at joint 8}
  u9: {unit: N m, conjugate: q9 - q8, doc: torque at joint 9}
  u10: {unit: N m, conjugate: q10 - q9, doc: torque at joint 10}

outputs:
  tip_x: {expr: j11.x, unit: m, doc: tip of the last link}
  tip_y: {expr: j11.y, unit: m, doc: tip of the last link}
