// The consumer's program: its own model through its own registry, simulated
// with biodyn::runtime and checked against the closed-form solution
// x(t) = x0 cos(sqrt(k/m) t), and a small problem solved with biodyn::optimize.
#include <cmath>
#include <cstdio>

#include "biodyn/optimal_control.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/simulate.hpp"
#include "spring_mass.hpp"  // through the model's target, biodyn_model_spring_mass

int main() {
  const biodyn::Model model(biodyn::find_model("spring_mass"));
  static_assert(biodyn::generated::spring_mass::kNumCoordinates == 1);
  const biodyn::ConstantInputs inputs(Eigen::VectorXd::Zero(1));
  biodyn::Simulator sim(model, inputs, {.rtol = 1e-10, .atol = 1e-12});
  const double x0 = 0.1, qd0 = 0, omega = std::sqrt(8.0 / 2.0);
  sim.reset(0, &x0, &qd0);
  const double t_end = 1.3;
  sim.run(t_end, 0, [](double, biodyn::Data&) {});
  const double x = sim.data().q[0], expected = x0 * std::cos(omega * t_end);
  std::printf("spring_mass: x(%.1f) = %.12f, closed form %.12f\n", t_end, x, expected);
  if (std::abs(x - expected) > 1e-7) return 1;
  // A feasibility problem through Ipopt: the optimize library and its
  // dependencies link and run.
  biodyn::OptimalControlProblem problem;
  problem.intervals = 10;
  const biodyn::OptimalControlSolution solution = biodyn::solve(model, problem);
  std::printf("biodyn::solve: %s after %d iterations\n", solution.status.c_str(), solution.iterations);
  if (!solution.converged) return 1;
  return 0;
}
