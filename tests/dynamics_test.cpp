// Runtime dynamics against independent computations: the reduced
// (projected) accelerations against the augmented multiplier system, the
// velocity map against finite differences of the position solve, energy
// balance along the motion and branch continuity (the hot path's freedom
// from allocation: allocation_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/registry.hpp"
#include "energy_rate.hpp"

namespace {

using biodyn::Data;
using biodyn::Model;

const char* const kModels[] = {"rowing_legs",      "four_bar",          "pendulum_chain_1", "pendulum_chain_2",
                               "pendulum_chain_10", "bicycle_1dof",      "bicycle_3dof"};

// A random consistent state: independent coordinates in a range where every
// model's loops close, random rates and inputs.
void random_state(const Model& model, Data& data, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto& info = model.info();
  Eigen::VectorXd qi(model.num_independent());
  for (int k = 0; k < qi.size(); ++k) {
    const double ref = info.coordinates[info.independent_index[k]].guess;
    // rowing: q1 in [46, 86] deg; four-bar crank and bicycle crank: the whole
    // circle; bicycle feet: +-20 deg; chains: +-1 rad.
    const std::string_view name = info.coordinates[info.independent_index[k]].name;
    const bool crank = std::string_view(info.name) == "four_bar" || name == "theta4";
    const double span = crank ? M_PI : (model.num_dependent() ? 0.35 : 1.0);
    qi[k] = ref + span * unit(rng);
  }
  biodyn::assemble(model, data, qi.data());
  for (int k = 0; k < qi.size(); ++k) data.qd[info.independent_index[k]] = 3.0 * unit(rng);
  biodyn::solve_velocities(model, data);
  for (int j = 0; j < model.num_inputs(); ++j) data.u[j] = 20.0 * unit(rng);
}

double relative_error(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

class EveryModel : public ::testing::TestWithParam<const char*> {
 protected:
  Model model{biodyn::find_model(GetParam())};
};

// M qdd = F + B u + J^T lambda with J qdd = gamma, solved as one system,
// must give the accelerations of the generated reduced equations.
TEST_P(EveryModel, ReducedAccelerationsMatchAugmentedMultiplierSystem) {
  Data data(model);
  std::mt19937 rng(7);
  const int nq = model.num_coordinates(), nd = model.num_dependent();
  for (int trial = 0; trial < 50; ++trial) {
    random_state(model, data, rng);
    biodyn::forward_dynamics(model, data);
    biodyn::compute_full_dynamics(model, data);
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(nq + nd, nq + nd);
    kkt.topLeftCorner(nq, nq) = data.mass_matrix;
    kkt.topRightCorner(nq, nd) = data.constraint_jacobian.transpose();
    kkt.bottomLeftCorner(nd, nq) = data.constraint_jacobian;
    Eigen::VectorXd rhs(nq + nd);
    rhs << data.forcing + data.input_matrix * data.u, data.constraint_bias;
    const Eigen::VectorXd solution = kkt.fullPivLu().solve(rhs);
    // Accelerations of order 100 rad/s^2 near the loops' singular ends; the
    // tolerance is the conditioning of the KKT solve, not of the kernels.
    EXPECT_LT(relative_error(data.qdd, solution.head(nq)), 1e-10) << "trial " << trial;
    // The constraints hold at position and velocity level.
    EXPECT_LT(biodyn::constraint_residual(model, data), 1e-12);
    if (nd > 0) {
      EXPECT_LT((data.constraint_jacobian * data.qd).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

// The generated mass matrix is symmetric positive definite, and the reduced
// one equals N^T M N formed numerically from the velocity map.
TEST_P(EveryModel, ReducedMassMatrixIsProjectionOfFullMassMatrix) {
  Data data(model);
  std::mt19937 rng(11);
  const auto& info = model.info();
  for (int trial = 0; trial < 20; ++trial) {
    random_state(model, data, rng);
    biodyn::forward_dynamics(model, data);
    biodyn::compute_full_dynamics(model, data);
    EXPECT_LT((data.mass_matrix - data.mass_matrix.transpose()).norm(), 1e-14 * data.mass_matrix.norm());
    Eigen::MatrixXd n = Eigen::MatrixXd::Zero(model.num_coordinates(), model.num_independent());
    for (int k = 0; k < model.num_independent(); ++k) n(info.independent_index[k], k) = 1.0;
    for (int r = 0; r < model.num_dependent(); ++r) n.row(info.dependent_index[r]) = data.velocity_map.row(r);
    const Eigen::MatrixXd projected = n.transpose() * data.mass_matrix * n;
    EXPECT_LT((projected - data.reduced_mass_matrix).norm(), 1e-12 * projected.norm());
    EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(data.mass_matrix).info(), Eigen::Success);
  }
}

// A = dq_dep/dq_ind, checked by central differences of the position solve.
TEST_P(EveryModel, VelocityMapMatchesFiniteDifferencesOfPositionSolve) {
  if (model.num_dependent() == 0) GTEST_SKIP() << "no dependent coordinates";
  Data data(model), probe(model);
  std::mt19937 rng(3);
  const auto& info = model.info();
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    random_state(model, data, rng);
    info.velocity_map(model.args(data.q.data()), data.velocity_map.data());
    for (int k = 0; k < model.num_independent(); ++k) {
      Eigen::VectorXd column(model.num_dependent());
      for (int sign : {+1, -1}) {
        probe.q = data.q;
        probe.q[info.independent_index[k]] += sign * h;
        biodyn::solve_positions(model, probe);
        for (int r = 0; r < model.num_dependent(); ++r)
          column[r] = (sign > 0 ? 0.0 : column[r]) + sign * probe.q[info.dependent_index[r]] / (2 * h);
      }
      // Central differences: error O(h^2) plus rounding 1e-16 / h.
      EXPECT_LT((column - data.velocity_map.col(k)).cwiseAbs().maxCoeff(), 1e-7) << "trial " << trial;
    }
  }
}

// Power of the passive loads, written out by hand from the model files.
double passive_power(const Model& model, const Data& data) {
  if (std::string_view(model.name()).rfind("bicycle", 0) == 0) {
    const auto& p = model.parameters();
    const double w = data.qd[model.coordinate_index("theta4")];
    return -(p[model.parameter_index("c0")] + p[model.parameter_index("c1")] * w + p[model.parameter_index("c2")] * w * w) * w;
  }
  if (std::string_view(model.name()) == "four_bar") {
    const double c = model.parameters()[model.parameter_index("c")];
    const double rate = data.qd[model.coordinate_index("theta1")];
    return -c * rate * rate;
  }
  return 0.0;
}

// dE/dt along the motion equals the power of the inputs and passive loads
// (constraint forces do no work). dE/dt comes from differentiating the energy
// kernel along q(s) = q + s qd + s^2/2 qdd, qd(s) = qd + s qdd, with
// two levels of Richardson extrapolation of central differences (error
// O(h^6), rounding about 1e-13 E / h).
TEST_P(EveryModel, EnergyRateEqualsInputAndPassivePower) {
  // The cyclists with crank resistance and a flywheel, so the loads do work.
  if (std::string_view(model.name()).rfind("bicycle", 0) == 0)
    model = model.with_parameters({{"c0", 0.3}, {"c1", 0.05}, {"c2", 0.01}, {"J_f", 0.2}});
  Data data(model), probe(model);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    random_state(model, data, rng);
    biodyn::forward_dynamics(model, data);
    biodyn::compute_full_dynamics(model, data);
    const double rate = biodyn::test::energy_rate(model, data, probe);
    const double power = data.qd.dot(data.input_matrix * data.u) + passive_power(model, data);
    const double scale = std::max(1.0, std::abs(power));
    EXPECT_LT(std::abs(rate - power), 1e-9 * scale) << "trial " << trial << ": dE/dt " << rate << ", power " << power;
  }
}

// Kinetic energy is 1/2 qd^T M qd, and the total is kinetic + potential.
TEST_P(EveryModel, EnergyKernelIsConsistentWithMassMatrix) {
  Data data(model);
  std::mt19937 rng(9);
  const int ns = model.num_segments();
  for (int trial = 0; trial < 20; ++trial) {
    random_state(model, data, rng);
    biodyn::compute_full_dynamics(model, data);
    biodyn::compute_energy(model, data);
    const double kinetic = 0.5 * data.qd.dot(data.mass_matrix * data.qd);
    EXPECT_NEAR(data.energy[2 * ns], kinetic, 1e-12 * std::max(1.0, kinetic));
    EXPECT_NEAR(data.energy.head(ns).sum(), data.energy[2 * ns], 1e-12 * std::max(1.0, kinetic));
    EXPECT_NEAR(data.energy[2 * ns + 2], data.energy[2 * ns] + data.energy[2 * ns + 1], 1e-12);
  }
}

// G = M_r^-1 B_r and f = M_r^-1 F_r reproduce the accelerations.
TEST_P(EveryModel, GMatrixReproducesAccelerations) {
  Data data(model);
  std::mt19937 rng(17);
  for (int trial = 0; trial < 20; ++trial) {
    random_state(model, data, rng);
    biodyn::forward_dynamics(model, data);
    biodyn::compute_g_matrix(model, data);
    const Eigen::VectorXd qdd = data.drift + data.g_matrix * data.u;
    EXPECT_LT(relative_error(qdd, data.qdd_independent), 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(Models, EveryModel, ::testing::ValuesIn(kModels),
                         [](const auto& info) { return std::string(info.param); });

// Turning the four-bar crank a full revolution in small steps, each solve
// starting from the previous one, stays on the elbow-up branch and agrees
// with assembly from the reference configuration.
TEST(BranchContinuity, FourBarCrankRevolutionStaysOnBranch) {
  const Model model(biodyn::find_model("four_bar"));
  Data data(model), fresh(model);
  const int crank = model.coordinate_index("theta1");
  const double start = data.q[crank];
  for (int step = 1; step <= 720; ++step) {
    data.q[crank] = start + 2 * M_PI * step / 720;
    biodyn::solve_positions(model, data);
    EXPECT_GT(data.branch[0], 0.0);
    // Assembly wraps the crank angle into the reference's neighbourhood.
    double angle = std::remainder(data.q[crank] - start, 2 * M_PI) + start;
    biodyn::assemble(model, fresh, &angle);
    for (int i = 1; i < 3; ++i)
      EXPECT_NEAR(std::remainder(data.q[i] - fresh.q[i], 2 * M_PI), 0.0, 1e-10) << "step " << step;
  }
}

// continue_positions in equal steps of at most 0.1 rad: 30 closed steps for
// 3 rad of crank, on the branch it started on (assembly at the end agrees);
// the whole way first with step halving reaches the same configuration.
TEST(Continuation, StraightPathStaysOnBranchAndCountsSteps) {
  const Model model(biodyn::find_model("four_bar"));
  Data data(model), fresh(model);
  const int crank = model.coordinate_index("theta1");
  double angle = data.q[crank];
  biodyn::assemble(model, data, &angle);
  const Eigen::VectorXd start = data.q;
  angle += 3.0;
  const biodyn::ContinuationResult equal = biodyn::continue_positions(model, data, &angle);
  EXPECT_TRUE(equal.closed) << equal.error;
  EXPECT_EQ(equal.steps, 30);
  EXPECT_EQ(equal.failures, 0);
  EXPECT_TRUE(equal.error.empty());
  EXPECT_EQ(data.q[crank], angle);
  EXPECT_LT(biodyn::constraint_residual(model, data), 1e-12);
  EXPECT_GT(data.branch[0], 0.0);
  double wrapped = std::remainder(angle - start[crank], 2 * M_PI) + start[crank];
  biodyn::assemble(model, fresh, &wrapped);
  for (int i = 1; i < 3; ++i) EXPECT_NEAR(std::remainder(data.q[i] - fresh.q[i], 2 * M_PI), 0.0, 1e-10);

  const Eigen::VectorXd by_steps = data.q;
  data.q = start;
  biodyn::ContinuationOptions whole;
  whole.max_step = std::numeric_limits<double>::infinity();
  const biodyn::ContinuationResult halving = biodyn::continue_positions(model, data, &angle, whole);
  EXPECT_TRUE(halving.closed) << halving.error;
  EXPECT_GE(halving.steps, 1);
  EXPECT_LE(halving.steps, 30);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(data.q[i], by_steps[i], 1e-10);
}

// Toward a crank angle where a leg cannot reach its pedal (bicycle_1dof
// with the seat raised to d = 0.75 m, the parameter check bypassed):
// the walk ends after max_failures + 1 failed solves, not closed, data.q at
// the last closed configuration (between start and target), the last
// failure's message kept.
TEST(Continuation, UnreachableTargetStopsAtLastClosedConfiguration) {
  const Model defaults(biodyn::find_model("bicycle_1dof"));
  Eigen::VectorXd p = defaults.parameters();
  p[defaults.parameter_index("d")] = 0.75;
  const Model raised = defaults.with_parameter_values(p);
  // The cranks across the line to the hip (xi = 85 deg): both pedals 0.769 m
  // from the hip, the legs 0.85 m long.
  const double near = 175 * M_PI / 180;
  Data data(defaults), walked(raised);
  biodyn::assemble(defaults, data, &near);
  walked.q = data.q;
  biodyn::solve_positions(raised, walked);
  const int crank = raised.coordinate_index("theta4");
  const double far = near + M_PI / 2;  // the cranks in line with the hip: one pedal 0.92 m from it
  biodyn::ContinuationOptions options;
  options.max_failures = 5;
  const biodyn::ContinuationResult r = biodyn::continue_positions(raised, walked, &far, options);
  EXPECT_FALSE(r.closed);
  EXPECT_EQ(r.failures, 6);
  EXPECT_GT(r.steps, 0);
  EXPECT_FALSE(r.error.empty());
  EXPECT_GT(walked.q[crank], near);
  EXPECT_LT(walked.q[crank], far);
  EXPECT_LT(biodyn::constraint_residual(raised, walked), 1e-12);
}

TEST(Errors, LoopThatCannotCloseNamesCoordinatesAndResidual) {
  // Ground link longer than crank + coupler + rocker: the loop never closes.
  const Model model = Model(biodyn::find_model("four_bar")).with_parameter("l0", 2.5);
  Data data(model);
  const double crank = 1.0;
  try {
    biodyn::assemble(model, data, &crank);
    FAIL() << "expected biodyn::Error";
  } catch (const biodyn::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("the loop cannot close"), std::string::npos) << m;
    EXPECT_NE(m.find("theta2, theta3"), std::string::npos) << m;
    EXPECT_NE(m.find("residual"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << "one line";
  }
}

TEST(Errors, SingularDependentJacobianIsReported) {
  // Rowing with the thigh vertical (q2 = 0) makes dphi/d(q2, q3) singular.
  const Model model(biodyn::find_model("rowing_legs"));
  Data data(model);
  data.q << 0.3, 0.0, 0.5;
  try {
    biodyn::solve_positions(model, data);
    FAIL() << "expected biodyn::Error";
  } catch (const biodyn::Error& e) {
    EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
  }
}

TEST(Errors, UnknownNamesListTheValidOnes) {
  const Model model(biodyn::find_model("rowing_legs"));
  EXPECT_THROW(model.with_parameter("L9", 1.0), biodyn::Error);
  EXPECT_THROW(model.with_parameter("L1", NAN), biodyn::Error);
  EXPECT_THROW(model.input_index("T_hip"), biodyn::Error);
  EXPECT_THROW(biodyn::find_model("rowing"), biodyn::Error);
  try {
    model.coordinate_index("q7");
    ADD_FAILURE() << "an unknown coordinate was accepted";
  } catch (const biodyn::Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean q1, q2 or q3?"), std::string::npos) << e.what();
  }
}

// Seed 000's reference state at the catch (models.md section 1).
TEST(RowingLegs, CatchConfigurationMatchesSpec) {
  const Model model(biodyn::find_model("rowing_legs"));
  Data data(model);
  const double q1 = 66.6 * M_PI / 180;
  biodyn::assemble(model, data, &q1);
  EXPECT_NEAR(data.q[1] * 180 / M_PI, 26.57, 0.005);
  EXPECT_NEAR(data.q[2], 0.3604, 5e-5);
}

// Seed 000's Appendix B, typed in: M(q1, q2) q1'' + B(q1, q2) q1'^2 - F = 0
// with its A1, A2, B1, B2, C1, C2. Its derivation is right; its state
// derivative uses q1'' = F - B q1'^2 and forgets to divide by M. Its knee
// torque acts as Q = (-T/2, +T/2, 0), half the physical pair of models.md,
// so the seed's T corresponds to our T_knee = T / 2.
TEST(RowingLegs, SeedAppendixBEquationOfMotionMatchesOnceDividedByM) {
  const Model model(biodyn::find_model("rowing_legs"));
  Data data(model);
  const auto& p = model.parameters();
  const double g = p[model.parameter_index("g")], m1 = p[model.parameter_index("m1")],
               m2 = p[model.parameter_index("m2")], m3 = p[model.parameter_index("m3")],
               L1 = p[model.parameter_index("L1")], L2 = p[model.parameter_index("L2")],
               I1 = p[model.parameter_index("I1")], I2 = p[model.parameter_index("I2")];
  const double alpha = L1 - p[model.parameter_index("Lc1")], beta = L2 - p[model.parameter_index("Lc2")];
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const double q1 = (66.6 - 25 - 25 * unit(rng)) * M_PI / 180, rate = 3 * unit(rng), torque = 200 * unit(rng);
    biodyn::assemble(model, data, &q1);
    data.qd[0] = rate;
    biodyn::solve_velocities(model, data);
    data.u[0] = torque / 2;
    biodyn::forward_dynamics(model, data);
    const double q2 = data.q[1];
    const double M11 = m1 * alpha * alpha + I1 + m2 * L1 * L1, M12 = m2 * L1 * beta * std::sin(q2 - q1);
    const double M22 = m2 * beta * beta + I2, M33 = m3;
    const double A1 = -L1 * std::cos(q1) / (L2 * std::sin(q2));
    const double A2 = -L1 * std::cos(q2) * std::cos(q1) / std::sin(q2) - L1 * std::sin(q1);
    const double B1 = L1 * std::sin(q1) / (L2 * std::sin(q2)) - std::cos(q2) / std::sin(q2) * A1 * A1, C1 = A1;
    const double B2 = -L1 * std::cos(q1) - L2 * std::sin(q2) * A1 * A1 + L2 * std::cos(q2) * B1;
    const double C2 = -L1 * std::sin(q1) + L2 * std::cos(q2) * C1;
    const double q2d = A1 * rate;
    const double F1 = -torque / 2 - m2 * L1 * beta * q2d * q2d * std::cos(q1 - q2) - g * (m1 * alpha + m2 * L1) * std::cos(q1);
    const double F2 = torque / 2 + m2 * L1 * beta * rate * rate * std::cos(q1 - q2) - g * m2 * beta * std::sin(q2);
    const double M = M11 + A1 * M12 + C1 * (M12 + A1 * M22) + C2 * A2 * M33;
    const double B = (M12 + A1 * M22) * B1 + A2 * M33 * B2;
    const double F = F1 + A1 * F2;
    EXPECT_NEAR(data.reduced_mass_matrix(0, 0), M, 1e-12 * M);
    EXPECT_NEAR(data.qdd[0], (F - B * rate * rate) / M, 1e-10 * std::max(1.0, std::abs(data.qdd[0])));
    EXPECT_NEAR(data.qd[1], A1 * rate, 1e-12);
    EXPECT_NEAR(data.qd[2], A2 * rate, 1e-12);
  }
}

// One link: M = m L^2 / 3, and qdd = -(3 g / 2 L) sin q + 3 u / (m L^2).
TEST(PendulumChain, SingleLinkMatchesTextbook) {
  const Model model(biodyn::find_model("pendulum_chain_1"));
  Data data(model);
  data.q[0] = 0.7;
  data.qd[0] = -1.3;
  data.u[0] = 2.0;
  biodyn::forward_dynamics(model, data);
  const double m = 1.0, L = 0.5, g = 9.81;
  EXPECT_NEAR(data.reduced_mass_matrix(0, 0), m * L * L / 3, 1e-15);
  EXPECT_NEAR(data.qdd[0], -1.5 * g / L * std::sin(0.7) + 3 * 2.0 / (m * L * L), 1e-12);
}

}  // namespace
