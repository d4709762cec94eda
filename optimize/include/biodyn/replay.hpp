// An optimal solution re-simulated: its inputs as a schedule, linear between
// the collocation points, integrated by the simulator from its initial state
// (biodyn optimize's max_state_error, the Python module's too).
#pragma once

#include <string>
#include <vector>

#include "biodyn/model.hpp"
#include "biodyn/optimal_control.hpp"
#include "biodyn/simulate.hpp"

namespace biodyn {

/// The solution's inputs as schedule channels, linear between its points;
/// `period` > 0 repeats them with that period (the last point is then the first).
std::vector<InputChannel> optimal_inputs(const ModelInfo& info, const OptimalControlSolution& s, double period);

/// Tolerances for re-simulating a solution: rtol 1e-10, atol 1e-12, steps no
/// longer than its intervals (so no input break is stepped over).
SimulationOptions replay_options(const OptimalControlSolution& s);

struct Replay {
  double coordinate_error = 0, rate_error = 0;  ///< max abs over the points, independent coordinates
  std::string failure;                          ///< why the simulation stopped, if it did
};
/// The state error at the collocation points of the solution re-simulated.
Replay replay(const Model& model, const OptimalControlSolution& solution);

}  // namespace biodyn
