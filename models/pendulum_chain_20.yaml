# Made by `biodyn-gen chain 20`; do not edit (a test compares it).
# A planar chain of 20 uniform links hanging from a fixed pin at the origin
# (shared/spec/models.md section 4). q_i: absolute angle of link i from the
# downward vertical, counter-clockwise. u_i: torque at joint i, conjugate to
# the relative angle q_i - q_(i-1).
name: pendulum_chain_20
description: Planar chain of 20 uniform links hanging from a pin, absolute link angles.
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
  m11: {value: 1.0, unit: kg, doc: mass of link 11}
  L11: {value: 0.5, unit: m, doc: length of link 11}
  m12: {value: 1.0, unit: kg, doc: mass of link 12}
  L12: {value: 0.5, unit: m, doc: length of link 12}
  m13: {value: 1.0, unit: kg, doc: mass of link 13}
  L13: {value: 0.5, unit: m, doc: length of link 13}
  m14: {value: 1.0, unit: kg, doc: mass of link 14}
  L14: {value: 0.5, unit: m, doc: length of link 14}
  m15: {value: 1.0, unit: kg, doc: mass of link 15}
  L15: {value: 0.5, unit: m, doc: length of link 15}
  m16: {value: 1.0, unit: kg, doc: mass of link 16}
  L16: {value: 0.5, unit: m, doc: length of link 16}
  m17: {value: 1.0, unit: kg, doc: mass of link 17}
  L17: {value: 0.5, unit: m, doc: length of link 17}
  m18: {value: 1.0, unit: kg, doc: mass of link 18}
  L18: {value: 0.5, unit: m, doc: length of link 18}
  m19: {value: 1.0, unit: kg, doc: mass of link 19}
  L19: {value: 0.5, unit: m, doc: length of link 19}
  m20: {value: 1.0, unit: kg, doc: mass of link 20}
  L20: {value: 0.5, unit: m, doc: length of link 20}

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
  q11: {unit: rad, independent: true, doc: angle of link 11 from the downward vertical}
  q12: {unit: rad, independent: true, doc: angle of link 12 from the downward vertical}
  q13: {unit: rad, independent: true, doc: angle of link 13 from the downward vertical}
  q14: {unit: rad, independent: true, doc: angle of link 14 from the downward vertical}
  q15: {unit: rad, independent: true, doc: angle of link 15 from the downward vertical}
  q16: {unit: rad, independent: true, doc: angle of link 16 from the downward vertical}
  q17: {unit: rad, independent: true, doc: angle of link 17 from the downward vertical}
  q18: {unit: rad, independent: true, doc: angle of link 18 from the downward vertical}
  q19: {unit: rad, independent: true, doc: angle of link 19 from the downward vertical}
  q20: {unit: rad, independent: true, doc: angle of link 20 from the downward vertical}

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
  j12: [j11.x + L11*sin(q11), j11.y - L11*cos(q11)]
  j13: [j12.x + L12*sin(q12), j12.y - L12*cos(q12)]
  j14: [j13.x + L13*sin(q13), j13.y - L13*cos(q13)]
  j15: [j14.x + L14*sin(q14), j14.y - L14*cos(q14)]
  j16: [j15.x + L15*sin(q15), j15.y - L15*cos(q15)]
  j17: [j16.x + L16*sin(q16), j16.y - L16*cos(q16)]
  j18: [j17.x + L17*sin(q17), j17.y - L17*cos(q17)]
  j19: [j18.x + L18*sin(q18), j18.y - L18*cos(q18)]
  j20: [j19.x + L19*sin(q19), j19.y - L19*cos(q19)]
  j21: [j20.x + L20*sin(q20), j20.y - L20*cos(q20)]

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
  link11: {mass: m11, inertia: m11*L11^2/12, angle: q11, com: [(j11.x + j12.x)/2, (j11.y + j12.y)/2]}
  link12: {mass: m12, inertia: m12*L12^2/12, angle: q12, com: [(j12.x + j13.x)/2, (j12.y + j13.y)/2]}
  link13: {mass: m13, inertia: m13*L13^2/12, angle: q13, com: [(j13.x + j14.x)/2, (j13.y + j14.y)/2]}
  link14: {mass: m14, inertia: m14*L14^2/12, angle: q14, com: [(j14.x + j15.x)/2, (j14.y + j15.y)/2]}
  link15: {mass: m15, inertia: m15*L15^2/12, angle: q15, com: [(j15.x + j16.x)/2, (j15.y + j16.y)/2]}
  link16: {mass: m16, inertia: m16*L16^2/12, angle: q16, com: [(j16.x + j17.x)/2, (j16.y + j17.y)/2]}
  link17: {mass: m17, inertia: m17*L17^2/12, angle: q17, com: [(j17.x + j18.x)/2, (j17.y + j18.y)/2]}
  link18: {mass: m18, inertia: m18*L18^2/12, angle: q18, com: [(j18.x + j19.x)/2, (j18.y + j19.y)/2]}
  link19: {mass: m19, inertia: m19*L19^2/12, angle: q19, com: [(j19.x + j20.x)/2, (j19.y + j20.y)/2]}
  link20: {mass: m20, inertia: m20*L20^2/12, angle: q20, com: [(j20.x + j21.x)/2, (j20.y + j21.y)/2]}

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
  u11: {unit: N m, conjugate: q11 - q10, doc: torque at joint 11}
  u12: {unit: N m, conjugate: q12 - q11, doc: torque at joint 12}
  u13: {unit: N m, conjugate: q13 - q12, doc: torque at joint 13}
  u14: {unit: N m, conjugate: q14 - q13, doc: torque at joint 14}
  u15: {unit: N m, conjugate: q15 - q14, doc: torque at joint 15}
  u16: {unit: N m, conjugate: q16 - q15, doc: torque at joint 16}
  u17: {unit: N m, conjugate: q17 - q16, doc: torque at joint 17}
  u18: {unit: N m, conjugate: q18 - q17, doc: torque at joint 18}
  u19: {unit: N m, conjugate: q19 - q18, doc: torque at joint 19}
  u20: {unit: N m, conjugate: q20 - q19, doc: torque at joint 20}

outputs:
  tip_x: {expr: j21.x, unit: m, doc: tip of the last link}
  tip_y: {expr: j21.y, unit: m, doc: tip of the last link}
