// Checks of the rowing_steady_state study (seed 000, Figure 6): the orbit it
// reports is re-simulated here, with the Simulator directly and the torque
// curve typed in from the study's formula, over several periods at a tighter
// tolerance; the state must come back, and the knee's extremes, found here
// by dense sampling and a parabola through the largest samples, must be the
// targets. Also a fixed torque (no adjustment) and errors on bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "biodyn/analysis/studies/rowing_steady_state.hpp"
#include "biodyn/error.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/simulate.hpp"
#include "study_test_helpers.hpp"

namespace {

namespace fs = std::filesystem;
using study_test::Options;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;
constexpr double kPeriod = 3.0;

struct Orbit {
  std::vector<double> t, q1, q1d, knee;
};

// `periods` periods from (q1, q1') under T = a0 + a1 sin(w t) + b1 cos(w t),
// sampled every `dt`.
Orbit simulate(const nlohmann::json& torque, double q1, double q1d, int periods, double dt) {
  const biodyn::Model model(biodyn::find_model("rowing_legs"));
  const double a0 = torque["a0"], a1 = torque["a1"], b1 = torque["b1"], w = 2 * kPi / kPeriod;
  const int input = model.input_index("T_knee"), iq1 = model.coordinate_index("q1"), iq2 = model.coordinate_index("q2");
  const biodyn::CallbackInputs inputs([&](double t, const biodyn::Model&, const biodyn::Data&, double* u) {
    u[input] = a0 + a1 * std::sin(w * t) + b1 * std::cos(w * t);
  });
  biodyn::Simulator sim(model, inputs, {1e-12, 1e-14});
  sim.reset(0.0, &q1, &q1d);
  Orbit o;
  sim.run(periods * kPeriod, dt, [&](double t, biodyn::Data& d) {
    o.t.push_back(t);
    o.q1.push_back(d.q[iq1]);
    o.q1d.push_back(d.qd[iq1]);
    o.knee.push_back(kPi / 2 + d.q[iq2] - d.q[iq1]);
  });
  return o;
}

// The largest of `values` refined by the parabola through it and its
// neighbours (periodic samples: the ends wrap).
double refined_max(const std::vector<double>& v) {
  const size_t n = v.size() - 1;  // the last sample repeats the first (t = P)
  size_t i = 0;
  for (size_t k = 0; k < n; ++k)
    if (v[k] > v[i]) i = k;
  const double a = v[(i + n - 1) % n], b = v[i], c = v[(i + 1) % n];
  return b + (a - c) * (a - c) / (8 * (2 * b - a - c));
}

// Default run: a0 and a1 adjusted until the knee spans the catch (49.97 deg)
// to 164 deg. About 7 s.
TEST(RowingSteadyState, OrbitIsPeriodicAndSpansTheTargets) {
  const nlohmann::json j = study_test::run("rowing_steady_state", "default", {{"periods", 2}});
  ASSERT_TRUE(j["converged"].get<bool>());
  const double q1 = j["fixed_point"]["q1"], q1d = j["fixed_point"]["q1_rate"];
  EXPECT_LT(j["fixed_point"]["newton"]["residual_norms"].back().get<double>(), 1e-9);
  // The orbit is a saddle (multipliers about 0.02 and 42), so an error e
  // in the fixed point grows to about 42 e per period. The study's fixed
  // point is that of its stroke map at rtol 1e-10 (Newton to 1e-10); here
  // the map is integrated at 1e-12, so the difference of the two maps
  // (about 1e-9) returns amplified: observed 1.5e-8 after one period. One
  // period is held to 1e-7, two to 5e-6 (a wrong orbit misses by degrees).
  const Orbit o = simulate(j["torque"], q1, q1d, 2, 1e-3);
  const size_t per = o.t.size() / 2;
  ASSERT_NEAR(o.t[per], kPeriod, 1e-9);
  EXPECT_NEAR(o.q1[per], q1, 1e-7);
  EXPECT_NEAR(o.q1d[per], q1d, 1e-7);
  EXPECT_NEAR(o.q1.back(), q1, 5e-6);
  EXPECT_NEAR(o.q1d.back(), q1d, 5e-6);
  // Knee extremes over the first period: a parabola through samples 1 ms
  // apart is good to about h^2 |knee'''| h ~ 1e-8 rad.
  const std::vector<double> first(o.knee.begin(), o.knee.begin() + static_cast<long>(per) + 1);
  std::vector<double> negated;
  for (double k : first) negated.push_back(-k);
  EXPECT_NEAR(refined_max(first) / kDeg, 164.0, 1e-5);
  EXPECT_NEAR(-refined_max(negated) / kDeg, 49.970344154832, 1e-5);
  EXPECT_NEAR(j["stroke"]["knee_max"].get<double>() * 180 / M_PI, 164.0, 1e-7);
  // The energy balance over the period.
  EXPECT_LT(j["stroke"]["max_energy_balance_error"].get<double>(), 1e-6);
  EXPECT_EQ(j["returns"].size(), 2u);
}

// A fixed torque: the fixed point found is one (returns after a period).
TEST(RowingSteadyState, FixedTorqueFixedPoint) {
  const nlohmann::json j = study_test::run("rowing_steady_state", "fixed", {{"adjust", 0}, {"a0", -12}, {"a1", -6}, {"periods", 1}});
  const double q1 = j["fixed_point"]["q1"], q1d = j["fixed_point"]["q1_rate"];
  const Orbit o = simulate(j["torque"], q1, q1d, 1, 1e-2);
  EXPECT_NEAR(o.q1.back(), q1, 1e-8);
  EXPECT_NEAR(o.q1d.back(), q1d, 1e-8);
  // Not the trivial answer: the orbit moves.
  double lo = 1e9, hi = -1e9;
  for (double k : o.knee) lo = std::min(lo, k), hi = std::max(hi, k);
  EXPECT_GT((hi - lo) / kDeg, 10.0);
}

TEST(RowingSteadyState, BadInputGivesOneLineErrors) {
  const std::pair<Options, std::string> cases[] = {
      {{{"adjust", 3}}, "adjust must be 0 (fixed torque), 1"},
      {{{"periods", 0}}, "periods must be a whole number"},
      {{{"knee_max", 40}}, "knee_max must exceed knee_min"},
      {{{"adjust", 0}, {"a0", 20}, {"a1", 0}}, "no fixed point of the stroke map at a0 = 20"},
      {{{"torque", 1}}, "unknown option 'torque'"},
  };
  study_test::expect_one_line_errors("rowing_steady_state", cases);
}

// The compute half alone, without files: at the adjusted torque of the
// default run (T = -9.771722 - 22.101 sin(2 pi t/3) N m, docs/results.md)
// and no adjustment, Newton finds the same fixed point, q1 = 48.498362 deg.
TEST(RowingSteadyState, ComputeHalfWithoutFiles) {
  const biodyn::Model model(biodyn::find_model("rowing_legs"));
  const biodyn::studies::rowing::Rower rower(model);
  biodyn::studies::RowingSteadyOptions options;
  options.search.torque = {-9.771722, -22.101000, 0};
  options.search.adjust = 0;
  options.search.state_guess = {48.5 * M_PI / 180, -0.79};  // near the orbit: the saddle repels others
  options.periods = 1;
  const auto r = biodyn::studies::compute_rowing_steady_state(rower, options);
  ASSERT_TRUE(r.steady.converged);
  EXPECT_NEAR(r.steady.fixed_point.newton.x[0] * 180 / M_PI, 48.498362, 1e-4);
  EXPECT_NEAR(r.steady.fixed_point.stroke.knee_max * 180 / M_PI, 164.0, 1e-3);
  ASSERT_EQ(r.returns.size(), 1u);
  EXPECT_LT(std::abs(r.returns[0].q1_error), 1e-6);
  EXPECT_GT(std::abs(r.multipliers[1]), 1.0);  // a saddle, as the study reports
}

}  // namespace
