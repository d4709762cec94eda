# Issue 5 (a): bicycle_1dof, the fastest revolution from rest with every
# joint torque within +-20 N m (the seed's switch-angle problem, Tables
# 2.2-2.4, without assuming bang-bang torques or a starting angle).
description: bicycle_1dof minimum time for one crank revolution from rest, |u| <= 20 N m
model: bicycle_1dof
duration: {free: true, guess: 0.4, lower: 0.05, upper: 2}
mesh: {intervals: 100, transcription: trapezoidal}
bounds:
  inputs: [-20, 20]
initial:
  theta4': 0
periodic:
  theta4: 360 deg        # theta4(T) = theta4(0) + 2 pi; the start is free
objective:
  final_time: 1
