# A user's own model (examples/python/own_model.py loads it at run time): two
# uniform links hanging from a pin, absolute angles from the downward vertical.
name: my_double_pendulum
description: Two links hanging from a pin (a user's model file)
planar: true
gravity: [0, -g]

parameters:
  g: {value: 9.81, unit: m/s^2, doc: gravitational acceleration}
  m1: {value: 1.0, unit: kg, doc: mass of the upper link}
  m2: {value: 0.5, unit: kg, doc: mass of the lower link}
  L1: {value: 0.4, unit: m, doc: length of the upper link}
  L2: {value: 0.3, unit: m, doc: length of the lower link}

coordinates:
  a1: {unit: rad, independent: true, doc: upper link from the downward vertical}
  a2: {unit: rad, independent: true, doc: lower link from the downward vertical}

points:
  pin: [0, 0]
  elbow: [L1*sin(a1), -L1*cos(a1)]
  tip: [elbow.x + L2*sin(a2), elbow.y - L2*cos(a2)]

segments:
  upper: {mass: m1, inertia: m1*L1^2/12, angle: a1, com: [elbow.x/2, elbow.y/2]}
  lower: {mass: m2, inertia: m2*L2^2/12, angle: a2, com: [(elbow.x + tip.x)/2, (elbow.y + tip.y)/2]}

inputs:
  u_elbow: {unit: N m, conjugate: a2 - a1, doc: torque at the elbow}

outputs:
  tip_y: {expr: tip.y, unit: m, doc: height of the tip}
