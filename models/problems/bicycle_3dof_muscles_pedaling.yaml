# Issue 15, item 3: muscle-driven steady pedaling. bicycle_3dof_muscles
# (nine muscles per leg, docs/muscles.md) on the raised seat (d = 0.8 m: the
# default low seat flexes the knee to 148 deg), one revolution at 90 rpm
# (T = 60/90 s) repeated periodically, against a viscous resistance that
# takes 200 W at a steady 90 rpm (c1 = 200 / (3 pi)^2 = 2.2515 N m s/rad) and
# an ergometer flywheel (J_f = 10 kg m^2 at the crank), the feet free within
# their physiological range; the least summed activation cubed.
description: bicycle_3dof_muscles periodic pedaling at 90 rpm, ~200 W, minimum sum of activation cubed
model: bicycle_3dof_muscles
preset: raised
parameters:
  c1: 2.2515816332584
  J_f: 10
duration: 0.6666666666666666
mesh: {intervals: 100, transcription: trapezoidal}
initial:
  theta4: 90 deg            # the left crank at top dead centre
periodic:
  theta4: 360 deg
  theta4': 0
  theta3_l: 0
  theta3_l': 0
  theta3_r: 0
  theta3_r': 0
bounds:
  theta3_l: [-90 deg, 270 deg]
  theta3_r: [-90 deg, 270 deg]
path:
  phi_l: [70 deg, 140 deg]
  phi_r: [70 deg, 140 deg]
objective:
  activations: {weight: 1, exponent: 3}
guess:
  values: {theta3_l: 60 deg, theta3_r: 60 deg}
