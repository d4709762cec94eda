// Integration benchmarks (Google Benchmark): one revolution of bicycle_1dof
// and one drive of rowing_legs at rtol 1e-8, from reset to the terminal event,
// with each integrator (/runge-kutta: the default, /adams: CVODE), side by
// side. bench/simulate_vs_scipy.py runs the same problems with SciPy's
// solve_ivp on a SymPy-lambdified right-hand side and prints the ratio.
#include <benchmark/benchmark.h>

#include <cmath>

#include "biodyn/registry.hpp"
#include "biodyn/simulate.hpp"

namespace {

// bicycle_1dof coasting on a flywheel (J_f = 0.5 kg m^2) from theta4 = 90 deg
// at 8 rad/s, zero inputs, until the crank has turned 2 pi (0.789 s).
void counters(benchmark::State& state, const biodyn::Simulator& sim) {
  state.counters["steps"] = static_cast<double>(sim.steps());
  state.counters["rhs"] = static_cast<double>(sim.rhs_evaluations());
  state.counters["loop_solves"] = static_cast<double>(sim.loop_solves());
}

void bm_bicycle_revolution(benchmark::State& state, biodyn::Integrator integrator) {
  const biodyn::Model model = biodyn::Model(biodyn::find_model("bicycle_1dof")).with_parameter("J_f", 0.5);
  biodyn::ConstantInputs inputs(Eigen::VectorXd::Zero(model.num_inputs()));
  biodyn::Simulator sim(model, inputs, {.rtol = 1e-8, .atol = 1e-10, .integrator = integrator});
  const int crank = model.coordinate_index("theta4");
  const double start = M_PI / 2, rate = 8.0;
  sim.set_events({{"revolution", biodyn::Event::Source::kCoordinate, crank, start + 2 * M_PI, +1, true}});
  double t = 0;
  for (auto _ : state) {
    sim.reset(0.0, &start, &rate);
    t = sim.run(10.0, 0.0, nullptr);
    benchmark::DoNotOptimize(t);
  }
  state.counters["t_revolution_s"] = t;
  counters(state, sim);
}

// rowing_legs from rest at the catch with a constant knee extension torque
// of 100 N m until the knee angle reaches 164 deg.
void bm_rowing_drive(benchmark::State& state, biodyn::Integrator integrator) {
  const biodyn::Model model(biodyn::find_model("rowing_legs"));
  biodyn::ConstantInputs inputs(Eigen::VectorXd::Constant(1, 100.0));
  biodyn::Simulator sim(model, inputs, {.rtol = 1e-8, .atol = 1e-10, .integrator = integrator});
  sim.set_events({{"finish", biodyn::Event::Source::kOutput, model.output_index("knee_angle"), 164 * M_PI / 180, +1, true}});
  const double start = 66.6 * M_PI / 180, rate = 0.0;
  double t = 0;
  for (auto _ : state) {
    sim.reset(0.0, &start, &rate);
    t = sim.run(10.0, 0.0, nullptr);
    benchmark::DoNotOptimize(t);
  }
  state.counters["t_drive_s"] = t;
  counters(state, sim);
}

BENCHMARK_CAPTURE(bm_bicycle_revolution, runge-kutta, biodyn::Integrator::kRungeKutta)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_bicycle_revolution, adams, biodyn::Integrator::kAdams)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_rowing_drive, runge-kutta, biodyn::Integrator::kRungeKutta)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(bm_rowing_drive, adams, biodyn::Integrator::kAdams)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
