name: muscle_arm
description: >-
  A one-joint arm for the muscle tests: the forearm turns about the elbow (at the origin, the upper arm fixed along
  -x), driven by a flexor (rigid tendon), an extensor over a via point (compliant tendon) and a muscle to the hand,
  a point whose x is a dependent coordinate (so its moment arm goes through the velocity map).
planar: true
gravity: [0, -9.81]
parameters:
  F_flex: {value: 600, unit: N, doc: flexor's maximum isometric force}
  forearm: {value: 0.3, unit: m, doc: elbow to hand}
coordinates:
  elbow: {independent: true, guess: 0.8, doc: forearm angle from the x axis}
  hx: {unit: m, guess: 0.2, doc: hand x (dependent)}
constraints:
  - hx - forearm*cos(elbow)
points:
  E: [0, 0]
  hand: [hx, forearm*sin(elbow)]
segments:
  lower_arm: {mass: 1.5, inertia: 0.01, angle: elbow, com: [0.15*cos(elbow), 0.15*sin(elbow)]}
  hand_mass: {mass: 0.5, com: hand}
inputs:
  elbow_torque: {unit: N m, conjugate: elbow, doc: an ideal torque beside the muscles}
muscles:
  flexor:
    doc: biceps-like, origin on the upper arm
    path:
      - {segment: ground, at: [-0.25, 0.03]}
      - {segment: lower_arm, from: E, at: [0.04, 0.01]}
    max_isometric_force: F_flex
    optimal_fiber_length: 0.10
    tendon_slack_length: 0.18
    pennation_angle: 5 deg
    max_contraction_velocity: 10
  extensor:
    doc: triceps-like, over a via point behind the elbow
    path:
      - {segment: ground, at: [-0.25, -0.03]}
      - {segment: ground, at: [-0.05, -0.03]}
      - {segment: lower_arm, from: E, at: [-0.03, -0.01]}
    max_isometric_force: 800
    optimal_fiber_length: 0.09
    tendon_slack_length: 0.15
    pennation_angle: 10 deg
    activation_time: 0.02
    deactivation_time: 0.05
    tendon: compliant
    tendon_stiffness: 35
  to_hand:
    path: [{segment: ground, at: [-0.08, 0.02]}, hand]
    max_isometric_force: 300
    optimal_fiber_length: 0.15
    tendon_slack_length: 0.16
outputs:
  hand_height: {expr: forearm*sin(elbow), unit: m}
