# Sourced by the CLI tests: a double integrator (pendulum_chain_1 without
# gravity, pin inertia 1) in minimum time, T = 2 s for a unit move.
di() {  # di FILE EXTRA-YAML...: the double-integrator problem plus changes
  local f=$1; shift
  { echo "model: pendulum_chain_1"
    echo "parameters: {g: 0, m1: 1, L1: 1.7320508075688772}"
    echo "duration: {free: true, guess: 1, lower: 0.1, upper: 10}"
    echo "mesh: {intervals: 20}"
    echo "bounds: {u1: [-1, 1]}"
    echo "initial: {q1: 0, q1': 0}"
    echo "final: {q1: 1, q1': 0}"
    echo "objective: {final_time: 1}"
    for line in "$@"; do echo "$line"; done; } > "$f"
}
