// The cost of the muscles per right-hand side, on tests/models/muscle_arm.yaml
// (3 muscles, one with a compliant tendon), at a consistent state:
//
//   muscle_kernels        muscle_parameters, muscle_lengths, muscle_velocities
//   evaluate_muscles      the kernels and the De Groote curves, tendon forces
//                         and state rates (what the simulator adds per RHS)
//   mechanics             evaluate_reduced_dynamics + solve_accelerations
//                         (the rest of the same right-hand side)
#include <benchmark/benchmark.h>

#include <vector>

#include "biodyn/dynamics.hpp"
#include "biodyn/muscle.hpp"
#include "biodyn/registry.hpp"

namespace {

struct Arm {
  biodyn::Model model{biodyn::find_model("muscle_arm")};
  biodyn::Data data{model};
  std::vector<double> x, xdot;
  Arm() {
    biodyn::assemble_state(model, data, std::vector<double>{1.0}, std::vector<double>{1.5});
    for (int m = 0; m < model.info().num_muscles; ++m) data.u[model.info().muscles[m].input] = 0.5;
    x.resize(biodyn::muscle::num_states(model.info()));
    xdot.resize(x.size());
    biodyn::muscle::initial_states(model, data, x.data());
  }
};

void muscle_kernels(benchmark::State& state) {
  Arm arm;
  const biodyn::ModelInfo& info = arm.model.info();
  for (auto _ : state) {
    info.muscle_parameters(arm.model.args(nullptr), arm.data.muscle_parameters.data());
    info.muscle_lengths(arm.model.args(arm.data.q.data()), arm.data.muscle_length.data());
    info.muscle_velocities(arm.model.args(arm.data.q.data(), arm.data.qd.data()), arm.data.muscle_velocity.data());
    benchmark::DoNotOptimize(arm.data.muscle_velocity.data());
  }
}
BENCHMARK(muscle_kernels);

void evaluate_muscles(benchmark::State& state) {
  Arm arm;
  for (auto _ : state) {
    benchmark::DoNotOptimize(biodyn::muscle::evaluate_muscles(arm.model, arm.data, arm.x.data(), arm.xdot.data()));
  }
}
BENCHMARK(evaluate_muscles);

void mechanics(benchmark::State& state) {
  Arm arm;
  for (auto _ : state) {
    biodyn::evaluate_reduced_dynamics(arm.model, arm.data);
    biodyn::solve_accelerations(arm.model, arm.data);
    benchmark::DoNotOptimize(arm.data.qdd_independent.data());
  }
}
BENCHMARK(mechanics);

}  // namespace

BENCHMARK_MAIN();
