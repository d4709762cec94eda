// Muscles (issue 15): the De Groote 2016 curves at their published points,
// the generated musculotendon lengths and moment arms against finite
// differences, the isometric force at optimal length, a compliant tendon
// held isometric reaching its static equilibrium, and the energy balance of
// a muscle-driven simulation (tests/models/muscle_arm.yaml).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/muscle.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/simulate.hpp"

namespace {

using biodyn::Data;
using biodyn::Model;
namespace muscle = biodyn::muscle;

const Model& arm() {
  static const Model model(biodyn::find_model("muscle_arm"));
  return model;
}

// The curves' own values where a textbook Hill model has 1 or 0, from the
// published constants (computed in double precision by hand from S1-S3).
TEST(MuscleCurves, PublishedConstantsAtTheReferencePoints) {
  EXPECT_NEAR(muscle::active_force_length(1.0), 0.9993334763221878, 1e-15);
  EXPECT_NEAR(muscle::force_velocity(0.0), 1.002320622548512, 1e-15);
  EXPECT_NEAR(muscle::tendon_force_length(1.0), -0.011750756677528368, 1e-15);
  EXPECT_NEAR(muscle::passive_force_length(1.0), 0.0, 1e-16);
  // Zero tendon force at l~T = c2 + ln(c3 / c1) / k_T.
  EXPECT_NEAR(muscle::tendon_force_length(0.995 + std::log(1.25) / 35), 0.0, 1e-15);
}

TEST(MuscleCurves, InversesAndSlope) {
  for (double v = -1.0; v <= 1.0; v += 0.125)
    EXPECT_NEAR(muscle::force_velocity_inverse(muscle::force_velocity(v)), v, 1e-13) << v;
  for (double f = -0.2; f <= 2.0; f += 0.1) {
    for (double k : {20.0, 35.0}) {
      const double l = muscle::tendon_force_length_inverse(f, k);
      EXPECT_NEAR(muscle::tendon_force_length(l, k), f, 1e-13) << f;
      const double h = 1e-6;
      EXPECT_NEAR(muscle::tendon_force_length_slope(l, k),
                  (muscle::tendon_force_length(l + h, k) - muscle::tendon_force_length(l - h, k)) / (2 * h), 1e-6);
    }
  }
}

TEST(MuscleCurves, ActivationRate) {
  EXPECT_EQ(muscle::activation_rate(0.4, 0.4, 0.015, 0.06), 0.0);
  // Far from the switch, activation runs at 1 / (tau_act (0.5 + 1.5 a)) with
  // weight 0.5 + 0.5 tanh(b (e - a)) (b = 0.1).
  const double e = 1.0, a = 0.0, w = 0.5 + 0.5 * std::tanh(0.1);
  EXPECT_NEAR(muscle::activation_rate(e, a, 0.015, 0.06), (w / (0.015 * 0.5) + (1 - w) * 0.5 / 0.06), 1e-12);
  EXPECT_GT(muscle::activation_rate(1.0, 0.2, 0.015, 0.06), 0.0);
  EXPECT_LT(muscle::activation_rate(0.0, 0.6, 0.015, 0.06), 0.0);
}

// At optimal fibre length, full activation and zero velocity the tendon
// force is F_max f_L(1) f_V(0) cos(alpha_opt) (f_PE(1) = 0).
TEST(MuscleUnit, IsometricForceAtOptimalLength) {
  muscle::Parameters p;
  p.max_isometric_force = 1000;
  p.optimal_fiber_length = 0.1;
  p.tendon_slack_length = 0.25;
  p.pennation_angle = 0.2;
  const double length = p.tendon_slack_length + p.optimal_fiber_length * std::cos(p.pennation_angle);
  const muscle::Values rigid = muscle::evaluate(p, length, 0.0, 1.0, 0.0, "test");
  const double expected = 1000 * muscle::active_force_length(1.0) * muscle::force_velocity(0.0) * std::cos(0.2);
  EXPECT_NEAR(rigid.fiber_length, 0.1, 1e-15);
  EXPECT_NEAR(rigid.pennation, 0.2, 1e-14);
  EXPECT_NEAR(rigid.tendon_force, expected, 1e-12 * expected);
  EXPECT_NEAR(expected, 1000 * 0.99933347632 * 1.00232062255 * std::cos(0.2), 1e-6);
  // The compliant tendon carrying that force, stretched accordingly: the
  // fibre is at optimal length again with zero velocity.
  p.compliant_tendon = true;
  const double force = expected / 1000;
  const double tendon = p.tendon_slack_length * muscle::tendon_force_length_inverse(force);
  const muscle::Values compliant =
      muscle::evaluate(p, tendon + p.optimal_fiber_length * std::cos(p.pennation_angle), 0.0, 1.0, force, "test");
  EXPECT_NEAR(compliant.fiber_length, 0.1, 1e-14);
  EXPECT_NEAR(compliant.fiber_velocity, 0.0, 1e-12);
  EXPECT_NEAR(compliant.tendon_force_rate, 0.0, 1e-9);
  EXPECT_NEAR(compliant.tendon_force, expected, 1e-12 * expected);
}

// A compliant muscle held at a fixed length, from a slack tendon: its
// normalised tendon force (RK4, 0.05 ms steps) settles where the fibre's
// force along the tendon equals the tendon's and the fibre stops.
TEST(MuscleUnit, CompliantTendonHeldIsometricReachesStaticEquilibrium) {
  muscle::Parameters p;
  p.max_isometric_force = 800;
  p.optimal_fiber_length = 0.09;
  p.tendon_slack_length = 0.15;
  p.pennation_angle = 10 * M_PI / 180;
  p.compliant_tendon = true;
  const double length = 0.245, a = 0.7;
  const auto rate = [&](double f) { return muscle::evaluate(p, length, 0.0, a, f, "test").tendon_force_rate; };
  double f = 0.02;
  const double h = 5e-5;
  for (int k = 0; k < 20000; ++k) {  // 1 s
    const double k1 = rate(f), k2 = rate(f + h / 2 * k1), k3 = rate(f + h / 2 * k2), k4 = rate(f + h * k3);
    f += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  const muscle::Values v = muscle::evaluate(p, length, 0.0, a, f, "test");
  EXPECT_LT(std::abs(v.fiber_velocity), 1e-10);
  // The static equilibrium, independently: fibre force along the tendon.
  const double l = v.fiber_length / p.optimal_fiber_length;
  EXPECT_NEAR(f,
              (a * muscle::active_force_length(l) * muscle::force_velocity(0.0) + muscle::passive_force_length(l)) *
                  std::cos(v.pennation),
              1e-11);
  EXPECT_NEAR(v.tendon_length + v.fiber_length * std::cos(v.pennation), length, 1e-15);
  EXPECT_NEAR(f, muscle::equilibrium_tendon_force(p, length, a, "test"), 1e-11);
  EXPECT_GT(f, 0.3);  // far from where it started
}

TEST(MuscleUnit, ImpossibleFiberIsAnError) {
  muscle::Parameters p;
  p.max_isometric_force = 100;
  p.optimal_fiber_length = 0.1;
  p.tendon_slack_length = 0.3;
  try {
    muscle::evaluate(p, 0.25, 0.0, 1.0, 0.0, "short");
    FAIL() << "no error";
  } catch (const biodyn::Error& e) {
    EXPECT_NE(std::string(e.what()).find("muscle 'short'"), std::string::npos) << e.what();
  }
}

// A consistent state of the arm at elbow angle `elbow`.
Data arm_state(double elbow, double rate) {
  const Model& model = arm();
  Data data(model);
  biodyn::assemble_state(model, data, std::vector<double>{elbow}, std::vector<double>{rate});
  return data;
}

// Moment arms: -dL/dq in full coordinates against central differences of
// the length kernel, and through the velocity map (B_r's muscle columns)
// against differences along the constraint manifold; and B's muscle
// columns are the moment arms.
TEST(MuscleKernels, MomentArmsAreMinusTheDerivativeOfTheLength) {
  const Model& model = arm();
  const biodyn::ModelInfo& info = model.info();
  ASSERT_EQ(info.num_muscles, 3);
  const int nq = info.num_coordinates, nm = info.num_muscles;
  std::mt19937 random(7);
  std::uniform_real_distribution<double> angle(0.2, 2.0);
  double worst_full = 0, worst_reduced = 0, worst_b = 0;
  for (int trial = 0; trial < 20; ++trial) {
    Data data = arm_state(angle(random), 0.0);
    Eigen::MatrixXd arms(nq, nm);
    info.muscle_moment_arms(model.args(data.q.data()), arms.data());
    Eigen::VectorXd plus(nm), minus(nm);
    const double h = 1e-6;
    for (int i = 0; i < nq; ++i) {
      Eigen::VectorXd q = data.q;
      q[i] += h;
      info.muscle_lengths(model.args(q.data()), plus.data());
      q[i] -= 2 * h;
      info.muscle_lengths(model.args(q.data()), minus.data());
      for (int m = 0; m < nm; ++m) worst_full = std::max(worst_full, std::abs(arms(i, m) + (plus[m] - minus[m]) / (2 * h)));
    }
    info.input_matrix(model.args(data.q.data()), data.input_matrix.data());
    info.reduced_input_matrix(model.args(data.q.data()), data.reduced_input_matrix.data());
    const double elbow = data.q[0];
    Data up = arm_state(elbow + h, 0.0), down = arm_state(elbow - h, 0.0);
    info.muscle_lengths(model.args(up.q.data()), plus.data());
    info.muscle_lengths(model.args(down.q.data()), minus.data());
    for (int m = 0; m < nm; ++m) {
      const int u = info.muscles[m].input;
      worst_reduced = std::max(worst_reduced, std::abs(data.reduced_input_matrix(0, u) + (plus[m] - minus[m]) / (2 * h)));
      for (int i = 0; i < nq; ++i) worst_b = std::max(worst_b, std::abs(data.input_matrix(i, u) - arms(i, m)));
    }
  }
  EXPECT_LT(worst_full, 1e-8);
  EXPECT_LT(worst_reduced, 1e-8);
  EXPECT_LT(worst_b, 1e-15);
  std::printf("moment arms vs central differences (h = 1e-6): full %.2e, reduced %.2e m\n", worst_full, worst_reduced);
}

TEST(MuscleKernels, VelocitiesAreTheLengthsRate) {
  const Model& model = arm();
  const biodyn::ModelInfo& info = model.info();
  const int nm = info.num_muscles;
  Data data = arm_state(1.1, 2.5);
  Eigen::VectorXd v(nm), plus(nm), minus(nm);
  info.muscle_velocities(model.args(data.q.data(), data.qd.data()), v.data());
  const double h = 1e-6;
  Data up = arm_state(1.1 + 2.5 * h, 0.0), down = arm_state(1.1 - 2.5 * h, 0.0);
  info.muscle_lengths(model.args(up.q.data()), plus.data());
  info.muscle_lengths(model.args(down.q.data()), minus.data());
  for (int m = 0; m < nm; ++m) EXPECT_NEAR(v[m], (plus[m] - minus[m]) / (2 * h), 1e-8) << info.muscles[m].name;
}

TEST(MuscleKernels, ParametersAndTable) {
  const Model model = arm().with_parameter("F_flex", 450);
  const biodyn::ModelInfo& info = model.info();
  Eigen::VectorXd values(biodyn::kNumMuscleParameters * info.num_muscles);
  info.muscle_parameters(model.args(nullptr), values.data());
  EXPECT_EQ(values[biodyn::kMaxIsometricForce], 450);                             // a parameter
  EXPECT_EQ(info.muscles[0].max_isometric_force, 600);                             // its default
  EXPECT_NEAR(values[biodyn::kPennationAngle], 5 * M_PI / 180, 1e-16);              // "5 deg"
  EXPECT_EQ(values[biodyn::kNumMuscleParameters + biodyn::kActivationTime], 0.02);  // extensor
  EXPECT_EQ(values[2 * biodyn::kNumMuscleParameters + biodyn::kMaxContractionVelocity], 10);  // default
  EXPECT_TRUE(info.muscles[1].compliant_tendon);
  EXPECT_FALSE(info.muscles[0].compliant_tendon);
  EXPECT_EQ(std::string(info.inputs[info.muscles[2].input].name), "to_hand");
  EXPECT_EQ(std::string(info.inputs[info.muscles[2].input].unit), "1");
  EXPECT_EQ(muscle::num_states(info), 4);
  EXPECT_THROW(arm().with_parameter("F_flex", -1), biodyn::Error);  // the generated parameter check
}

// Energy: the musculotendon powers -F_T dL/dt equal the power the muscle
// inputs put into the skeleton (qd . B u with u = F_T) at every state, and
// over a simulation driven by muscles alone E(t) - E(0) equals the muscle
// work integrated from those powers.
TEST(MuscleSimulation, EnergyBalanceWithMuscleWork) {
  const Model& model = arm();
  const biodyn::ModelInfo& info = model.info();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(info.num_inputs);
  u[info.muscles[0].input] = 0.3;
  u[info.muscles[1].input] = 0.4;
  u[info.muscles[2].input] = 0.2;
  biodyn::ConstantInputs inputs(u);
  biodyn::Simulator sim(model, inputs, {1e-12, 1e-13});
  sim.reset(0.0, std::vector<double>{1.0}, std::vector<double>{0.0});
  std::vector<double> start = {0.05, 0.05, 0.05, 0.1};  // activations, then the extensor's tendon force
  sim.set_muscle_states(start);
  biodyn::compute_energy(model, sim.data());
  const double e0 = sim.data().energy[2 * model.num_segments() + 2];
  double worst = 0, worst_power = 0, travel = 0, scale = 0;
  sim.run(0.4, 0.002, [&](double, Data& data) {
    biodyn::compute_energy(model, data);
    const double e = data.energy[2 * model.num_segments() + 2];
    worst = std::max(worst, std::abs(e - e0 - sim.muscle_work()));
    scale = std::max(scale, std::abs(sim.muscle_work()));
    // qd . B F_T from the input matrix, against the powers from dL/dt.
    Eigen::MatrixXd b(info.num_coordinates, info.num_inputs);
    info.input_matrix(model.args(data.q.data()), b.data());
    double skeleton = 0;
    for (int m = 0; m < info.num_muscles; ++m) skeleton += data.qd.dot(b.col(info.muscles[m].input)) * data.tendon_force[m];
    worst_power = std::max(worst_power, std::abs(skeleton - data.muscle_power.sum()));
    travel = std::max(travel, std::abs(data.q[0] - 1.0));
    EXPECT_NEAR(sim.work(), sim.muscle_work(), 1e-9 * std::max(1.0, std::abs(sim.work())));
  });
  EXPECT_GT(scale, 0.1) << "the muscles did little work";
  EXPECT_GT(travel, 0.1) << "the arm hardly moved";
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_power, 1e-9);
  std::printf("muscle work up to %.4f J; energy balance %.2e J, power balance %.2e W, steps %ld\n", scale, worst,
              worst_power, sim.steps());
  // Activations approach their excitations.
  EXPECT_NEAR(sim.data().activation[0], 0.3, 0.02);
}

TEST(MuscleSimulation, ExcitationOutsideTheUnitIntervalIsAnError) {
  const Model& model = arm();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(model.num_inputs());
  u[model.input_index("flexor")] = 1.5;
  biodyn::ConstantInputs inputs(u);
  biodyn::Simulator sim(model, inputs);
  try {
    sim.reset(0.0, std::vector<double>{1.0}, std::vector<double>{0.0});
    FAIL() << "no error";
  } catch (const biodyn::Error& e) {
    EXPECT_NE(std::string(e.what()).find("muscle 'flexor': excitation 1.5 is outside [0, 1]"), std::string::npos)
        << e.what();
  }
}

}  // namespace
