// Direct collocation against known optima and Ipopt's derivative checker.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "biodyn/error.hpp"
#include "biodyn/optimal_control.hpp"
#include "biodyn/problem_file.hpp"
#include "biodyn/registry.hpp"

namespace {

using biodyn::Model;
using biodyn::OptimalControlProblem;
using biodyn::PointVariable;
using Kind = PointVariable::Kind;

// pendulum_chain_1 without gravity and with a pin inertia m L^2 / 3 = 1:
// q1'' = u1, a double integrator.
Model double_integrator() {
  return Model(biodyn::find_model("pendulum_chain_1")).with_parameters({{"g", 0.0}, {"m1", 1.0}, {"L1", std::sqrt(3.0)}});
}

// Minimum time from rest at 0 to rest at d with |u| <= 1: bang-bang,
// switching at T/2, T = 2 sqrt(d).
OptimalControlProblem minimum_time(double d) {
  OptimalControlProblem p;
  p.intervals = 40;
  p.free_duration = true;
  p.duration = 1.0;
  p.duration_bounds = {0.1, 10};
  p.final_time_weight = 1;
  p.input_bounds = {{-1, 1}};
  p.initial = {{{Kind::kCoordinate, 0}, 0}, {{Kind::kRate, 0}, 0}};
  p.final = {{{Kind::kCoordinate, 0}, d}, {{Kind::kRate, 0}, 0}};
  return p;
}

void expect_bang_bang(const biodyn::OptimalControlSolution& s, double switch_time, double tolerance) {
  for (size_t k = 0; k < s.times.size(); ++k) {
    if (std::abs(s.times[k] - switch_time) < tolerance) continue;  // the switching interval
    EXPECT_NEAR(s.u(k, 0), s.times[k] < switch_time ? 1.0 : -1.0, 1e-3) << "t = " << s.times[k];
  }
}

TEST(Optimize, DoubleIntegratorMinimumTimeIsBangBang) {
  const Model model = double_integrator();
  for (auto transcription : {OptimalControlProblem::Transcription::kTrapezoidal,
                             OptimalControlProblem::Transcription::kHermiteSimpson}) {
    OptimalControlProblem p = minimum_time(1.0);
    p.transcription = transcription;
    const auto s = biodyn::solve(model, p);
    ASSERT_TRUE(s.converged) << s.status;
    EXPECT_NEAR(s.duration, 2.0, 2e-3);
    EXPECT_NEAR(s.objective, s.duration, 1e-12);
    EXPECT_LT(s.max_constraint_violation, 1e-8);
    expect_bang_bang(s, s.duration / 2, 2.5 * s.duration / p.intervals);
    EXPECT_NEAR(s.q(s.times.size() - 1, 0), 1.0, 1e-9);
  }
}

TEST(Optimize, LimitedMemoryFindsTheSameMinimumTime) {
  OptimalControlProblem p = minimum_time(2.25);
  p.exact_hessian = false;
  const auto s = biodyn::solve(double_integrator(), p);
  ASSERT_TRUE(s.converged) << s.status;
  EXPECT_NEAR(s.duration, 3.0, 3e-3);
}

// q(T) = q(0) + 2 pi with free rates and minimum effort: coasting at
// 2 pi / T needs no torque.
TEST(Optimize, PeriodicWithOffsetCoasts) {
  OptimalControlProblem p;
  p.intervals = 20;
  p.duration = 1.5;
  p.effort_weights = Eigen::VectorXd::Ones(1);
  p.initial = {{{Kind::kCoordinate, 0}, 0.3}};
  p.periodic = {{{Kind::kCoordinate, 0}, 2 * M_PI}, {{Kind::kRate, 0}, 0}};
  const auto s = biodyn::solve(double_integrator(), p);
  ASSERT_TRUE(s.converged) << s.status;
  EXPECT_LT(s.objective, 1e-12);
  const int last = static_cast<int>(s.times.size()) - 1;
  EXPECT_NEAR(s.q(last, 0) - s.q(0, 0), 2 * M_PI, 1e-9);
  for (int k = 0; k <= last; ++k) EXPECT_NEAR(s.qd(k, 0), 2 * M_PI / 1.5, 1e-6);
}

// A pendulum (with gravity) must swing back to its start: periodic in angle
// and rate with minimum effort over a fixed duration; the periodic
// constraints hold and the optimal effort is below that of the guess (u = 0
// is feasible only at the natural period).
TEST(Optimize, PeriodicPendulumClosesTheCycle) {
  const Model model(biodyn::find_model("pendulum_chain_1"));
  OptimalControlProblem p;
  p.intervals = 30;
  p.transcription = OptimalControlProblem::Transcription::kHermiteSimpson;
  p.duration = 1.0;
  p.effort_weights = Eigen::VectorXd::Ones(1);
  p.initial = {{{Kind::kCoordinate, 0}, 0.4}, {{Kind::kRate, 0}, 0.0}};
  p.periodic = {{{Kind::kCoordinate, 0}, 0}, {{Kind::kRate, 0}, 0}};
  const auto s = biodyn::solve(model, p);
  ASSERT_TRUE(s.converged) << s.status;
  const int last = static_cast<int>(s.times.size()) - 1;
  EXPECT_NEAR(s.q(last, 0), 0.4, 1e-8);
  EXPECT_NEAR(s.qd(last, 0), 0.0, 1e-8);
  EXPECT_GT(s.objective, 0.0);
}

// Ipopt's derivative checker on a problem that uses every derivative path:
// a closed-loop model (dependent coordinates), free duration, effort,
// tracking of an output over phase, a path constraint on an output, a
// periodic condition and a user term; first and second order.
TEST(Optimize, DerivativeCheckerPassesFirstAndSecondOrder) {
  for (const char* name : {"bicycle_1dof", "four_bar", "rowing_legs"}) {
    const Model model(biodyn::find_model(name));
    const auto& info = model.info();
    OptimalControlProblem p;
    p.intervals = 4;
    p.transcription = OptimalControlProblem::Transcription::kHermiteSimpson;
    p.free_duration = true;
    p.duration = 0.8;
    p.duration_bounds = {0.1, 5};
    p.final_time_weight = 0.5;
    p.effort_weights = Eigen::VectorXd::LinSpaced(info.num_inputs, 0.5, 1.5);
    const int q0 = info.independent_index[0];
    const double start = info.coordinates[q0].guess;
    p.initial = {{{Kind::kCoordinate, q0}, start}};
    p.final = {{{Kind::kCoordinate, q0}, start + 0.6}};
    p.periodic = {{{Kind::kRate, q0}, 0.0}};
    p.guess.columns = {{Kind::kRate, q0}, {Kind::kInput, 0}};
    p.guess.phase = true;
    p.guess.times = {0, 1};
    p.guess.rows = {{0.5, 0.3}, {1.0, -0.2}};
    if (info.num_outputs > 0) {
      p.tracking.push_back({0, 2.0, {{0, 0.5, 1}, {0.3, 0.9, 0.2}, true}});
      p.path.push_back({info.num_outputs - 1, {-1e3, 1e3}});
    }
    p.user_terms.push_back({"cubic", 0.1, [&](double s, const double* z, double* g, double* h) {
                              const int nz = info.num_coordinates + 2 * info.num_independent + info.num_inputs;
                              const int k = nz - 1;  // last input
                              if (g) g[k] += 3 * s * z[k] * z[k];
                              if (h) h[k + k * nz] += 6 * s * z[k];
                              return s * z[k] * z[k] * z[k];
                            }});
    p.max_iterations = 0;
    for (const char* order : {"first-order", "second-order"}) {
      p.derivative_test = order;
      const auto s = biodyn::solve(model, p);
      EXPECT_EQ(s.derivative_errors, 0) << name << " " << order << ":\n" << s.derivative_report;
    }
  }
}

TEST(Optimize, DerivativeCheckerFlagsAWrongGradient) {
  // The same checker must fail when a derivative is wrong: a user term whose
  // gradient is off by 10 %.
  OptimalControlProblem p = minimum_time(1.0);
  p.user_terms.push_back({"wrong", 1.0, [](double, const double* z, double* g, double*) {
                            if (g) g[3] += 1.1 * 2 * z[3];
                            return z[3] * z[3];
                          }});
  p.guess.columns = {{Kind::kInput, 0}};
  p.guess.times = {0, 1};
  p.guess.rows = {{0.5}, {-0.5}};
  p.max_iterations = 0;
  p.derivative_test = "first-order";
  const auto s = biodyn::solve(double_integrator(), p);
  EXPECT_GT(s.derivative_errors, 0);
}

TEST(Optimize, InvalidProblemsAreRefused) {
  const Model model = double_integrator();
  OptimalControlProblem p = minimum_time(1.0);
  p.input_bounds = {{1, -1}};
  EXPECT_THROW(biodyn::solve(model, p), biodyn::Error);
  p = minimum_time(1.0);
  p.periodic = {{{Kind::kCoordinate, 0}, 0.5}};  // initial 0, final 1: offset must be 1
  EXPECT_THROW(biodyn::solve(model, p), biodyn::Error);
}

const biodyn::ModelInfo& lookup(std::string_view name) { return biodyn::find_model(name); }

TEST(ProblemFiles, EveryShippedProblemReads) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(BIODYN_SOURCE_DIR) + "/models/problems")) {
    if (entry.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(biodyn::read_problem_file(entry.path().string(), lookup)) << entry.path();
    ++count;
  }
  EXPECT_GE(count, 5);
}

// Flagship (a) on a coarse mesh: it converges from its default guess, is no
// slower than the best switch-angle schedule of the learning study (0.2579 s
// from 150 deg, docs/studies/learning.md), and its torques are at the bounds.
TEST(ProblemFiles, MinimumTimeRevolutionBeatsTheSwitchAngleOptimum) {
  auto file = biodyn::read_problem_file(std::string(BIODYN_SOURCE_DIR) + "/models/problems/bicycle_1dof_min_time.yaml",
                                        lookup);
  file.problem.intervals = 40;
  const auto s = biodyn::solve(file.model, file.problem);
  ASSERT_TRUE(s.converged) << s.status;
  EXPECT_LT(s.duration, 0.2579);
  EXPECT_GT(s.duration, 0.25);
  int saturated = 0;
  for (int k = 0; k < s.u.size(); ++k) saturated += std::abs(std::abs(s.u.data()[k]) - 20) < 1e-3;
  EXPECT_GT(saturated, 0.8 * s.u.size());
  const int last = static_cast<int>(s.times.size()) - 1;
  EXPECT_NEAR(s.q(last, 0) - s.q(0, 0), 2 * M_PI, 1e-8);
  EXPECT_NEAR(s.qd(0, 0), 0.0, 1e-12);
}

}  // namespace
