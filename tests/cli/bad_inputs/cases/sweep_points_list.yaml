# a point that is a list
name: bad_inputs_sweep
simulate: pendulum_chain_1
fixed: {t_end: 0.1}
points:
  - [1, 2]
