// dE/dt along the motion from the energy kernel, for the energy-balance
// tests: differentiates the total energy along q(s) = q + s qd + s^2/2 qdd,
// qd(s) = qd + s qdd by central differences with two levels of Richardson
// extrapolation (error O(h^6), rounding about 1e-13 E / h), with a step from
// the state's own time scale (fast links reach 1e3 rad/s^2).
#pragma once

#include <algorithm>
#include <cmath>

#include "biodyn/dynamics.hpp"

namespace biodyn::test {

/// `data` holds a state with its accelerations; `probe` is a workspace.
/// Returns dE/dt; `step` receives the step h used.
inline double energy_rate(const Model& model, const Data& data, Data& probe, double* step = nullptr) {
  const int ns = model.num_segments();
  auto energy_at = [&](double s) {
    probe.q = data.q + s * data.qd + 0.5 * s * s * data.qdd;
    probe.qd = data.qd + s * data.qdd;
    compute_energy(model, probe);
    return probe.energy[2 * ns + 2];
  };
  auto central = [&](double h) { return (energy_at(h) - energy_at(-h)) / (2 * h); };
  const double rate_scale = std::max({1.0, data.qd.cwiseAbs().maxCoeff(), std::sqrt(data.qdd.cwiseAbs().maxCoeff())});
  const double h = 5e-3 / rate_scale;
  if (step) *step = h;
  const double r1 = (4 * central(h / 2) - central(h)) / 3;
  const double r2 = (4 * central(h / 4) - central(h / 2)) / 3;
  return (16 * r2 - r1) / 15;
}

}  // namespace biodyn::test
