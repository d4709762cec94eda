#include "biodyn/replay.hpp"

#include <algorithm>
#include <cmath>

#include "biodyn/error.hpp"

namespace biodyn {

std::vector<InputChannel> optimal_inputs(const ModelInfo& info, const OptimalControlSolution& s, double period) {
  std::vector<InputChannel> channels;
  const size_t points = period > 0 ? s.times.size() - 1 : s.times.size();
  for (int j = 0; j < info.num_inputs; ++j) {
    InputChannel c;
    c.input = j;
    c.shape = InputChannel::Shape::kLinear;
    c.period = period;
    c.breaks.assign(s.times.begin(), s.times.begin() + static_cast<long>(points));
    for (size_t p = 0; p < points; ++p) c.values.push_back(s.u(p, j));
    channels.push_back(std::move(c));
  }
  return channels;
}

SimulationOptions replay_options(const OptimalControlSolution& s) {
  SimulationOptions options;
  options.rtol = 1e-10;
  options.atol = 1e-12;
  options.max_step = s.duration / (s.times.size() - 1);  // do not step over the inputs' breaks
  return options;
}

// Re-integrates the optimal inputs (piecewise linear in time) with the
// simulator from the optimal initial state and compares the states at the
// collocation points.
Replay replay(const Model& model, const OptimalControlSolution& s) {
  const ModelInfo& info = model.info();
  const int ni = info.num_independent;
  ScheduledInputs inputs(model, optimal_inputs(info, s, 0.0));
  Simulator sim(model, inputs, replay_options(s));
  Eigen::VectorXd q0(ni), qd0(ni);
  for (int i = 0; i < ni; ++i) q0[i] = s.q(0, info.independent_index[i]), qd0[i] = s.qd(0, info.independent_index[i]);
  Replay out;
  try {
    sim.reset(0.0, q0.data(), qd0.data());
    const double dt = s.duration / (s.times.size() - 1);
    sim.run(s.duration, dt, [&](double t, Data& data) {
      const long p = std::lround(t / dt);
      if (p < 0 || p >= static_cast<long>(s.times.size()) || std::abs(t - s.times[p]) > 1e-9 * std::max(1.0, t)) return;
      for (int i = 0; i < ni; ++i) {
        const int k = info.independent_index[i];
        out.coordinate_error = std::max(out.coordinate_error, std::abs(data.q[k] - s.q(p, k)));
        out.rate_error = std::max(out.rate_error, std::abs(data.qd[k] - s.qd(p, k)));
      }
    });
  } catch (const Error& e) {
    out.failure = e.what();
  }
  return out;
}

}  // namespace biodyn
