// Ipopt's derivative checker (first and second order) on the larger
// problems: a 20-coordinate chain and the muscle-driven models. Each takes
// a minute or more of CPU in Ipopt's own finite differences, so this file
// has the label `long` (the Release suite runs it, the sanitizer suite does
// not; optimize_test and optimize_muscles_test reach the same code quickly).
#include <gtest/gtest.h>

#include <string>

#include "biodyn/optimal_control.hpp"
#include "biodyn/registry.hpp"

namespace {

using biodyn::Model;
using biodyn::OptimalControlProblem;
using Kind = biodyn::PointVariable::Kind;

// pendulum_chain_20 (80 variables per point) has its optimal-control kernels
// by default (biodyn-gen --optimal-control auto: up to 20 coordinates, the
// Hessian forward over reverse), and Ipopt's second-order checker finds no
// error in them: effort, tracking of the tip and a path constraint on it.
TEST(Optimize, DerivativeCheckerPassesOnPendulumChain20) {
  const Model model(biodyn::find_model("pendulum_chain_20"));
  const auto& info = model.info();
  ASSERT_NE(info.lagrangian_hessian, nullptr);
  ASSERT_NE(info.output_hessian, nullptr);
  OptimalControlProblem p;
  p.intervals = 2;  // Ipopt 3.11's checker is quadratic in the variables
  p.duration = 1.0;
  p.effort_weights = Eigen::VectorXd::LinSpaced(info.num_inputs, 0.5, 1.5);
  p.initial = {{{Kind::kCoordinate, 0}, 0.0}};
  p.final = {{{Kind::kCoordinate, 0}, 0.5}};
  p.tracking.push_back({1, 2.0, {{0, 1}, {-9.0, -8.0}, true}});
  p.path.push_back({0, {-1e3, 1e3}});
  p.guess.columns = {{Kind::kCoordinate, 5}, {Kind::kRate, 10}, {Kind::kInput, 3}};
  p.guess.phase = true;
  p.guess.times = {0, 1};
  p.guess.rows = {{0.3, 0.5, 0.3}, {-0.4, 1.0, -0.2}};
  p.max_iterations = 0;
  for (const char* order : {"first-order", "second-order"}) {
    p.derivative_test = order;
    const auto s = biodyn::solve(model, p);
    EXPECT_EQ(s.derivative_errors, 0) << order << ":\n" << s.derivative_report;
  }
}

// The checker over every muscle derivative path: lengths and moment arms
// from the kernels (and the central difference of the arms in the
// Hessian), activation dynamics, the rigid-tendon force, activation effort
// of both exponents, periodic activations, on the rower (one degree of
// freedom, closed loop; first and second order) and the cyclist (three, two
// loops; first order: its second-order check takes minutes).
TEST(OptimizeMuscles, DerivativeCheckerPassesFirstAndSecondOrder) {
  for (const char* name : {"rowing_legs_muscles", "bicycle_3dof_muscles"}) {
    for (int exponent : {2, 3}) {
      if (std::string(name) == "bicycle_3dof_muscles" && exponent == 2) continue;  // the rower covers both
      const Model model = std::string(name) == "bicycle_3dof_muscles"
                              ? Model(biodyn::find_model(name)).with_parameters({{"d", 0.8}, {"c1", 2.0}})
                              : Model(biodyn::find_model(name));
      const auto& info = model.info();
      OptimalControlProblem p;
      p.intervals = 3;
      p.transcription = exponent == 2 ? OptimalControlProblem::Transcription::kHermiteSimpson
                                      : OptimalControlProblem::Transcription::kTrapezoidal;
      p.duration = 0.5;
      const int q0 = info.independent_index[info.num_independent - 1];
      const double start = info.coordinates[q0].guess;
      p.initial = {{{Kind::kCoordinate, q0}, start}};
      p.periodic = {{{Kind::kCoordinate, q0}, 0.4}};
      p.activation_weight = 2.0;
      p.activation_exponent = exponent;
      // Excitations between 0.2 and 0.6 over phase: the activations move.
      p.guess.phase = true;
      p.guess.times = {0, 1};
      p.guess.columns = {};
      p.guess.rows = {{}, {}};
      for (int m = 0; m < info.num_muscles; ++m) {
        p.guess.columns.push_back({Kind::kInput, info.muscles[m].input});
        p.guess.rows[0].push_back(0.2 + 0.02 * m);
        p.guess.rows[1].push_back(0.6 - 0.01 * m);
      }
      p.max_iterations = 0;
      p.derivative_test_tolerance = 1e-4;  // the forward differences' own error is up to 5e-5 here
      const bool cyclist = std::string(name) == "bicycle_3dof_muscles";
      for (const char* order : {"first-order", "second-order"}) {
        if (cyclist && std::string(order) == "second-order") continue;  // minutes of finite differences
        p.derivative_test = order;
        const auto s = biodyn::solve(model, p);
        EXPECT_EQ(s.derivative_errors, 0) << name << " exponent " << exponent << " " << order << ":\n"
                                          << s.derivative_report;
      }
    }
  }
}

}  // namespace
