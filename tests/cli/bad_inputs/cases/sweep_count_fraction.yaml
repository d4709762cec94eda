# count not whole
name: bad_inputs_sweep
simulate: pendulum_chain_1
fixed: {t_end: 0.1}
grid:
  m1: {from: 1, to: 2, count: 2.5}
  L1: [0.5, 1.0]
