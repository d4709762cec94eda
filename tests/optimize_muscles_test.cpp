// Muscles in the direct collocation (optimize/src/muscle_collocation.hpp):
// its tendon force and activation rate against the runtime's
// biodyn::muscle (an independent path: AutoDiff templates against the
// runtime's double functions), Ipopt's derivative checker on muscle-driven
// problems, and the problem-file vocabulary for activation effort.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "../optimize/src/muscle_collocation.hpp"
#include "biodyn/error.hpp"
#include "biodyn/muscle.hpp"
#include "biodyn/optimal_control.hpp"
#include "biodyn/problem_file.hpp"
#include "biodyn/registry.hpp"

namespace {

using biodyn::Model;
using biodyn::OptimalControlProblem;
using Kind = biodyn::PointVariable::Kind;

const biodyn::ModelInfo& lookup(std::string_view name) { return biodyn::find_model(name); }

TEST(OptimizeMuscles, CollocationForceAndActivationRateAreTheRuntimes) {
  for (const char* name : {"rowing_legs_muscles", "bicycle_3dof_muscles"}) {
    const Model model(biodyn::find_model(name));
    const biodyn::detail::MuscleCollocation muscles(model);
    ASSERT_EQ(muscles.num_muscles(), model.info().num_muscles);
    for (int m = 0; m < muscles.num_muscles(); ++m) {
      const auto& p = muscles.parameters(m);
      const double slack = p.tendon_slack_length, opt = p.optimal_fiber_length;
      for (double fiber : {0.6, 1.0, 1.3})
        for (double v : {-0.5, 0.0, 0.3})
          for (double act : {0.0, 0.4, 1.0}) {
            const double h = opt * std::sin(p.pennation_angle), l = fiber * opt;
            const double length = slack + std::sqrt(l * l - h * h);
            const double rate = v * p.max_contraction_velocity * opt;
            const double expected =
                biodyn::muscle::evaluate(p, length, rate, act, 0.0, model.info().muscles[m].name).tendon_force;
            EXPECT_NEAR(muscles.tendon_force(m, act, length, rate), expected, 1e-10 * std::max(1.0, std::abs(expected)))
                << name << " muscle " << m;
          }
      for (double e : {0.0, 0.3, 1.0})
        for (double act : {0.05, 0.5, 0.95})
          EXPECT_NEAR(muscles.activation_rate(m, e, act),
                      biodyn::muscle::activation_rate(e, act, p.activation_time, p.deactivation_time), 1e-10);
    }
  }
}

std::string write(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(OptimizeMuscles, ProblemFilesReadActivationEffortAndRefuseBadOnes) {
  auto file = biodyn::read_problem_file(
      std::string(BIODYN_SOURCE_DIR) + "/models/problems/bicycle_3dof_muscles_pedaling.yaml", lookup);
  EXPECT_EQ(file.problem.activation_weight, 1.0);
  EXPECT_EQ(file.problem.activation_exponent, 3);
  const std::string base = "model: rowing_legs_muscles\nduration: 3\nobjective:\n  activations: ";
  file = biodyn::read_problem_file(write("a2.yaml", base + "{weight: 0.5, exponent: 2}\n"), lookup);
  EXPECT_EQ(file.problem.activation_weight, 0.5);
  EXPECT_EQ(file.problem.activation_exponent, 2);
  file = biodyn::read_problem_file(write("a3.yaml", base + "4\n"), lookup);
  EXPECT_EQ(file.problem.activation_weight, 4.0);
  EXPECT_EQ(file.problem.activation_exponent, 3);
  auto message = [&](const std::string& file_name, const std::string& text) {
    try {
      biodyn::read_problem_file(write(file_name, text), lookup);
    } catch (const biodyn::Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(message("e4.yaml", base + "{weight: 1, exponent: 4}\n").find("exponent must be 2 or 3, got '4'"),
            std::string::npos);
  EXPECT_NE(message("nomuscle.yaml", "model: rowing_legs\nduration: 3\nobjective:\n  activations: 1\n")
                .find("needs a model with muscles"),
            std::string::npos);
  EXPECT_NE(message("noweight.yaml", base + "{exponent: 2}\n").find("no 'weight'"), std::string::npos);
}

}  // namespace
