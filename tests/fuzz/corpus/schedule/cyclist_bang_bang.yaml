# The analytic switch rule of the seed (section 2.3 with the Appendix C
# correction) for bicycle_1dof: +-20 N m at hips and knees, +20 (extension)
# while the joint angle grows with the crank angle theta4. Left hip: theta1
# is extremal at 123 and 299 deg; left knee: the knee angle at 85 and 265 deg;
# the right leg's angles are the left's plus 180 deg. Run from rest at
# theta4 = 0 for one revolution:
#   biodyn simulate bicycle_1dof --inputs examples/inputs/cyclist_bang_bang.yaml \
#       --q theta4=0 --until theta4=360 --degrees --animation results/cyclist.gif
degrees: true
inputs:
  u_hl: {table: steps, variable: theta4, period: 360, breaks: [0, 123.23, 299.05], values: [-20, 20, -20]}
  u_hr: {table: steps, variable: theta4, period: 360, breaks: [0, 119.05, 303.23], values: [20, -20, 20]}
  u_kl: {table: steps, variable: theta4, period: 360, breaks: [0, 85, 265], values: [-20, 20, -20]}
  u_kr: {table: steps, variable: theta4, period: 360, breaks: [0, 85, 265], values: [20, -20, 20]}
