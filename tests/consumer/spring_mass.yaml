# The consumer's own model: a mass on a linear spring, sliding along x.
name: spring_mass
description: A point mass on a linear spring along x (the consumer project's model).
planar: true
gravity: [0, 0]

parameters:
  m: {value: 2.0, unit: kg, doc: mass}
  k: {value: 8.0, unit: N/m, doc: spring stiffness}

coordinates:
  x: {unit: m, independent: true, doc: position of the mass}

points:
  o: [0, 0]
  p: [x, 0]

segments:
  body: {mass: m, com: [p.x, p.y]}

inputs:
  f: {unit: N, conjugate: x, doc: force on the mass}

loads:
  spring: {torque: -k*x, conjugate: x, doc: the spring force}

outputs:
  position: {expr: x, unit: m, doc: position of the mass}
