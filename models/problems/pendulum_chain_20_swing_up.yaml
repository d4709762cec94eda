# Issue 14: a swing-up of pendulum_chain_20 (20 links of 1 kg and 0.5 m,
# a torque at every joint): from hanging at rest to upright at rest in 4 s
# with the least effort. 80 variables per collocation point; the exact
# Hessian comes from the forward-over-reverse lagrangian_hessian kernel.
# From the default guess (every link turning at once) Ipopt needs about 600
# iterations, more than its default limit.
description: pendulum_chain_20 swing-up from hanging to upright at rest, minimum effort, 4 s
model: pendulum_chain_20
duration: 4
mesh: {intervals: 40, transcription: trapezoidal}
initial:
  q1: 0
  q2: 0
  q3: 0
  q4: 0
  q5: 0
  q6: 0
  q7: 0
  q8: 0
  q9: 0
  q10: 0
  q11: 0
  q12: 0
  q13: 0
  q14: 0
  q15: 0
  q16: 0
  q17: 0
  q18: 0
  q19: 0
  q20: 0
  q1': 0
  q2': 0
  q3': 0
  q4': 0
  q5': 0
  q6': 0
  q7': 0
  q8': 0
  q9': 0
  q10': 0
  q11': 0
  q12': 0
  q13': 0
  q14': 0
  q15': 0
  q16': 0
  q17': 0
  q18': 0
  q19': 0
  q20': 0
final:
  q1: 180 deg
  q2: 180 deg
  q3: 180 deg
  q4: 180 deg
  q5: 180 deg
  q6: 180 deg
  q7: 180 deg
  q8: 180 deg
  q9: 180 deg
  q10: 180 deg
  q11: 180 deg
  q12: 180 deg
  q13: 180 deg
  q14: 180 deg
  q15: 180 deg
  q16: 180 deg
  q17: 180 deg
  q18: 180 deg
  q19: 180 deg
  q20: 180 deg
  q1': 0
  q2': 0
  q3': 0
  q4': 0
  q5': 0
  q6': 0
  q7': 0
  q8': 0
  q9': 0
  q10': 0
  q11': 0
  q12': 0
  q13': 0
  q14': 0
  q15': 0
  q16': 0
  q17': 0
  q18': 0
  q19': 0
  q20': 0
solver: {max_iterations: 3000}
objective:
  effort: 1.0e-3
