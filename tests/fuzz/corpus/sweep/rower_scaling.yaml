# Anthropometric scaling of the rower (rowing_legs): the seed's body
# (scale 1) and geometrically similar bodies of 0.90 to 1.10 times its
# height. Lengths scale with s, masses with s^3, moments of inertia with s^5
# (uniform density). Each point: the drive from the catch with a constant
# summed knee torque of 200 N m until the knee is straight (knee_angle = 180
# deg) or 2 s have passed.
#
#   biodyn sweep examples/sweeps/rower_scaling.yaml
simulate: rowing_legs
degrees: true
fixed:
  u.T_knee: 200
  t_end: 2
  until.knee_angle: 180
points:
  # s = 0.90
  - {L1: 0.3789, L2: 0.3888, Lc1: 0.1638, Lc2: 0.1683, m1: 4.71663, m2: 10.935, m3: 37.6164, I1: 0.0617062, I2: 0.172895}
  # s = 0.95
  - {L1: 0.39995, L2: 0.4104, Lc1: 0.1729, Lc2: 0.17765, m1: 5.54722, m2: 12.8606, m3: 44.2405, I1: 0.0808601, I2: 0.226563}
  # s = 1.00 (the seed's rower)
  - {L1: 0.421, L2: 0.432, Lc1: 0.182, Lc2: 0.187, m1: 6.47, m2: 15.0, m3: 51.6, I1: 0.1045, I2: 0.2928}
  # s = 1.05
  - {L1: 0.44205, L2: 0.4536, Lc1: 0.1911, Lc2: 0.19635, m1: 7.48983, m2: 17.3644, m3: 59.7335, I1: 0.133371, I2: 0.373695}
  # s = 1.10
  - {L1: 0.4631, L2: 0.4752, Lc1: 0.2002, Lc2: 0.2057, m1: 8.61157, m2: 19.965, m3: 68.6796, I1: 0.168298, I2: 0.471557}
columns: [t_end, q.0, qd.0, energy_final, work, steps]
