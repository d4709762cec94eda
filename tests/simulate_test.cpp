// Integration with CVODE: energy balance, loops closed all along, events
// located, schedules, and errors naming the time and state.
#include <gtest/gtest.h>

#include <cmath>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/simulate.hpp"

namespace {

using biodyn::Data;
using biodyn::Event;
using biodyn::Model;
using biodyn::Simulator;

double total_energy(const Model& model, Data& data) {
  biodyn::compute_energy(model, data);
  return data.energy[2 * model.num_segments() + 2];
}

// E(t) - E(0) equals the work of the inputs and passive loads, integrated as
// an extra state. The residual is the integration error (rtol 1e-10). With a
// `crank` (an independent coordinate), the run ends when it has turned once.
void expect_energy_balance(const Model& model, const biodyn::InputSchedule& inputs, const Eigen::VectorXd& q0,
                           const Eigen::VectorXd& qd0, double t_end, const char* crank = nullptr) {
  Simulator sim(model, inputs, {1e-10, 1e-12});
  if (crank) {
    const int q = model.coordinate_index(crank);
    sim.set_events({{"revolution", Event::Source::kCoordinate, q, q0[model.independent_position(crank)] + 2 * M_PI, +1,
                     true}});
  }
  sim.reset(0.0, q0.data(), qd0.data());
  const double e0 = total_energy(model, sim.data());
  double worst = 0, scale = 1.0, worst_residual = 0;
  sim.run(t_end, t_end / 200, [&](double, Data& data) {
    const double e = total_energy(model, data);
    worst = std::max(worst, std::abs(e - e0 - sim.work()));
    scale = std::max({scale, std::abs(e), std::abs(sim.work())});
    worst_residual = std::max(worst_residual, biodyn::constraint_residual(model, data));
  });
  EXPECT_LT(worst / scale, 1e-8) << model.name() << ": energy balance";
  EXPECT_LT(worst_residual, 1e-12) << model.name() << ": constraint residual";
  if (crank) {
    EXPECT_EQ(sim.fired().size(), 1u) << model.name() << ": the crank did not turn once before " << t_end << " s";
  }
}

TEST(Simulate, FourBarEnergyBalanceWithTorqueAndDamping) {
  const Model model = Model(biodyn::find_model("four_bar")).with_parameter("c", 0.2);
  biodyn::ConstantInputs inputs(Eigen::VectorXd::Constant(1, 3.0));
  expect_energy_balance(model, inputs, Eigen::VectorXd::Constant(1, M_PI / 2), Eigen::VectorXd::Constant(1, 1.0), 3.0,
                        "theta1");
}

TEST(Simulate, CyclistEnergyBalanceWithResistanceAndFlywheel) {
  const Model model =
      Model(biodyn::find_model("bicycle_1dof")).with_parameters({{"c0", 0.5}, {"c1", 0.1}, {"c2", 0.02}, {"J_f", 0.1}});
  // Hip torques that change with the crank angle, knee torques by PD feedback.
  biodyn::InputChannel hip;
  hip.input = model.input_index("u_hl");
  hip.variable = biodyn::InputChannel::Variable::kCoordinate;
  hip.coordinate = model.coordinate_index("theta4");
  hip.shape = biodyn::InputChannel::Shape::kLinear;
  hip.period = 2 * M_PI;
  hip.breaks = {0.0, M_PI, 1.5 * M_PI};
  hip.values = {10.0, -5.0, 8.0};
  biodyn::ScheduledInputs inputs(model, {hip}, {{model.input_index("u_kl"), model.coordinate_index("theta1_l"), 5.0, 0.5, 0.3}});
  expect_energy_balance(model, inputs, Eigen::VectorXd::Constant(1, M_PI / 2), Eigen::VectorXd::Constant(1, 4.0), 2.0);
}

TEST(Simulate, ThreeDofCyclistEnergyBalance) {
  const Model model(biodyn::find_model("bicycle_3dof"));
  // PD feedback holding both feet near their start, constant hip torques.
  const Data reference(model);
  std::vector<biodyn::ScheduledInputs::Feedback> feedback;
  for (const char* side : {"l", "r"}) {
    const int q = model.coordinate_index(std::string("theta3_") + side);
    feedback.push_back({model.input_index(std::string("u_a") + side), q, 40.0, 2.0, reference.q[q]});
  }
  biodyn::InputChannel hip{model.input_index("u_hl"), biodyn::InputChannel::Variable::kTime, -1,
                           biodyn::InputChannel::Shape::kPiecewiseConstant, 0.0, {0.0}, {6.0}};
  biodyn::ScheduledInputs inputs(model, {hip}, feedback);
  Eigen::VectorXd q0(3), qd0 = Eigen::VectorXd::Zero(3);
  q0 << reference.q[0], reference.q[1], reference.q[2];
  expect_energy_balance(model, inputs, q0, qd0, 0.5);
}

// The crank completing a revolution: located by rootfinding, the event time
// converges with the tolerance, and the state at the event is on the target.
TEST(Simulate, RevolutionEventIsLocatedAccurately) {
  // Coasting on a flywheel through one revolution, the legs pedalled along.
  const Model model = Model(biodyn::find_model("bicycle_1dof")).with_parameter("J_f", 0.5);
  biodyn::ConstantInputs inputs(Eigen::VectorXd::Zero(4));
  const int crank = model.coordinate_index("theta4");
  auto revolution_time = [&](double rtol) {
    Simulator sim(model, inputs, {rtol, rtol * 1e-2});
    const double start = M_PI / 2;
    sim.set_events({{"revolution", Event::Source::kCoordinate, crank, start + 2 * M_PI, +1, true}});
    const double rate = 8.0;
    sim.reset(0.0, &start, &rate);
    const double t = sim.run(10.0, 0.0, nullptr);
    EXPECT_EQ(sim.fired().size(), 1u);
    EXPECT_NEAR(sim.data().q[crank], start + 2 * M_PI, 1e-9);
    return t;
  };
  const double coarse = revolution_time(1e-10), fine = revolution_time(1e-13);
  EXPECT_NEAR(coarse, fine, 1e-9);
  EXPECT_GT(fine, 0.5);
}

// A non-terminal event fires every time the output crosses its value.
TEST(Simulate, NonTerminalOutputEventsFireRepeatedly) {
  const Model model(biodyn::find_model("pendulum_chain_1"));
  biodyn::ConstantInputs inputs(Eigen::VectorXd::Zero(1));
  Simulator sim(model, inputs, {1e-10, 1e-12});
  sim.set_events({{"tip crosses x = 0", Event::Source::kOutput, model.output_index("tip_x"), 0.0, 0, false}});
  const double q0 = 0.5, qd0 = 0.0;
  sim.reset(0.0, &q0, &qd0);
  sim.run(3.0, 0.0, nullptr);
  // Small-angle period 2 pi sqrt(2 L / (3 g)) = 1.16 s: about five crossings in 3 s.
  ASSERT_GE(sim.fired().size(), 4u);
  for (size_t k = 1; k < sim.fired().size(); ++k) {
    const double half_period = sim.fired()[k].t - sim.fired()[k - 1].t;
    EXPECT_NEAR(half_period, sim.fired()[1].t - sim.fired()[0].t, 1e-8);
  }
}

TEST(Simulate, BadToleranceIsAnError) {
  const Model model(biodyn::find_model("four_bar"));
  biodyn::ConstantInputs inputs(Eigen::VectorXd::Zero(1));
  EXPECT_THROW(Simulator(model, inputs, {0.0, 1e-10}), biodyn::Error);
}

TEST(Simulate, ScheduleBreakpointsOutOfOrderAreAnError) {
  const Model model(biodyn::find_model("bicycle_1dof"));
  biodyn::InputChannel c{0, biodyn::InputChannel::Variable::kCoordinate, model.coordinate_index("theta4"),
                         biodyn::InputChannel::Shape::kPiecewiseConstant, 2 * M_PI, {1.0, 0.5}, {20.0, -20.0}};
  EXPECT_THROW(biodyn::ScheduledInputs(model, {c}), biodyn::Error);
}

// A periodic cubic spline through samples of a smooth periodic curve: close
// to the curve (the O(h^4) interpolation error) and smooth across the wrap.
TEST(Schedule, PeriodicSplineInterpolatesAndClosesSmoothly) {
  const Model model(biodyn::find_model("bicycle_1dof"));
  biodyn::InputChannel c;
  c.variable = biodyn::InputChannel::Variable::kCoordinate;
  c.coordinate = model.coordinate_index("theta4");
  c.shape = biodyn::InputChannel::Shape::kCubicSpline;
  c.period = 2 * M_PI;
  const int n = 16;
  const double h = c.period / n, offset = 0.3;  // breaks need not start at 0
  auto curve = [](double x) { return 10.0 * std::sin(x) + 4.0 * std::cos(2 * x); };
  for (int k = 0; k < n; ++k) c.breaks.push_back(offset + k * h), c.values.push_back(curve(offset + k * h));
  const biodyn::ScheduledInputs s(model, {c});
  double worst = 0;
  for (int k = 0; k <= 1000; ++k) {
    const double x = -7.0 + 14.0 * k / 1000;  // several periods, negative angles too
    worst = std::max(worst, std::abs(s.channel_value(0, x) - curve(x)));
  }
  // Interpolation error bound 5/384 h^4 max |f''''|, here max |f''''| = 10 + 64.
  EXPECT_LT(worst, 5.0 / 384.0 * std::pow(h, 4) * 74.0);
  EXPECT_GT(worst, 1e-6);  // it is an interpolant, not the curve itself
  for (int k = 0; k < n; ++k) EXPECT_NEAR(s.channel_value(0, c.breaks[k]), c.values[k], 1e-12);
  // Slope and curvature from either side of the wrap (offset + period).
  const double e = 1e-4, w = offset + c.period;
  auto v = [&](double x) { return s.channel_value(0, x); };
  const double left_slope = (v(w - e) - v(w - 2 * e)) / e, right_slope = (v(w + 2 * e) - v(w + e)) / e;
  EXPECT_NEAR(left_slope, right_slope, 1e-2);
  const double left_curv = (v(w - e) - 2 * v(w - 2 * e) + v(w - 3 * e)) / (e * e);
  const double right_curv = (v(w + 3 * e) - 2 * v(w + 2 * e) + v(w + e)) / (e * e);
  EXPECT_NEAR(left_curv, right_curv, 0.05);
}

// A natural spline through collinear points is the line; beyond the ends the
// end values hold. A periodic linear table interpolates across the wrap.
TEST(Schedule, SplineAndLinearTablesAtTheirEnds) {
  const Model model(biodyn::find_model("four_bar"));
  biodyn::InputChannel spline{0, biodyn::InputChannel::Variable::kTime, -1, biodyn::InputChannel::Shape::kCubicSpline,
                              0.0, {0.0, 1.0, 3.0, 4.0}, {1.0, 3.0, 7.0, 9.0}};
  biodyn::InputChannel linear{0, biodyn::InputChannel::Variable::kTime, -1, biodyn::InputChannel::Shape::kLinear,
                              2.0, {0.0, 1.0}, {0.0, 10.0}};
  const biodyn::ScheduledInputs s(model, {spline, linear});
  EXPECT_NEAR(s.channel_value(0, 2.0), 5.0, 1e-12);
  EXPECT_NEAR(s.channel_value(0, 3.5), 8.0, 1e-12);
  EXPECT_EQ(s.channel_value(0, -1.0), 1.0);
  EXPECT_EQ(s.channel_value(0, 5.0), 9.0);
  EXPECT_NEAR(s.channel_value(1, 0.5), 5.0, 1e-12);
  EXPECT_NEAR(s.channel_value(1, 1.5), 5.0, 1e-12);  // from 10 at t = 1 back to 0 at t = 2
  EXPECT_NEAR(s.channel_value(1, 3.25), 7.5, 1e-12);  // 3.25 is 1.25 in the period
}

TEST(Schedule, TablesSpanningMoreThanTheirPeriodAreAnError) {
  const Model model(biodyn::find_model("four_bar"));
  biodyn::InputChannel c{0, biodyn::InputChannel::Variable::kTime, -1, biodyn::InputChannel::Shape::kCubicSpline,
                         1.0, {0.0, 0.5, 1.0}, {1.0, 2.0, 1.0}};
  try {
    biodyn::ScheduledInputs s(model, {c});
    FAIL() << "expected biodyn::Error";
  } catch (const biodyn::Error& e) {
    EXPECT_NE(std::string(e.what()).find("not less than the period"), std::string::npos) << e.what();
  }
}

// Feedback linearisation as an input schedule: the three-DOF cyclist with
// both feet held at 30 deg and the crank accelerated at 10 rad/s^2 from rest
// at 0 deg follows the reference exactly, and the effort integral of u^T u
// over the revolution equals the SymPy reference of the feedback
// linearisation study (tests/study_feedback_linearization_test.cpp:
// 187.06746353395, quad's error estimate 1.1e-11).
TEST(Schedule, FeedbackLinearizationTracksAndMatchesTheSympyEffort) {
  const Model model(biodyn::find_model("bicycle_3dof"));
  const double foot = 30 * M_PI / 180, k = 10.0, period = std::sqrt(4 * M_PI / k);
  biodyn::FeedbackLinearization inputs(
      model,
      [&](double t, biodyn::FeedbackLinearization::Reference& r) {
        r.q << foot, foot, 0.5 * k * t * t;
        r.qd << 0, 0, k * t;
        r.qdd << 0, 0, k;
      },
      Eigen::Vector3d::Constant(100.0), Eigen::Vector3d::Constant(20.0));
  Simulator sim(model, inputs, {1e-10, 1e-12});
  const Eigen::Vector3d q0(foot, foot, 0.0), qd0 = Eigen::Vector3d::Zero();
  sim.reset(0.0, q0.data(), qd0.data());
  const int n = 2000;  // Simpson's rule on the observed u^T u
  double effort = 0, worst_tracking = 0, last_t = -1;
  int i = 0;
  sim.run(period, period / n, [&](double t, Data& data) {
    EXPECT_GT(t, last_t);  // every time once
    last_t = t;
    const double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    effort += w * data.u.squaredNorm();
    for (int side = 0; side < 2; ++side) worst_tracking = std::max(worst_tracking, std::abs(data.q[model.coordinate_index(side ? "theta3_r" : "theta3_l")] - foot));
    worst_tracking = std::max(worst_tracking, std::abs(data.q[model.coordinate_index("theta4")] - 0.5 * k * t * t));
    ++i;
  });
  effort *= period / n / 3;
  EXPECT_EQ(i, n + 1);
  EXPECT_LT(worst_tracking, 1e-7);
  EXPECT_NEAR(effort, 187.06746353395, 1e-6 * 187.06746353395);
}

TEST(Schedule, FeedbackLinearizationNeedsOneGainPerIndependentCoordinate) {
  const Model model(biodyn::find_model("bicycle_3dof"));
  EXPECT_THROW(biodyn::FeedbackLinearization(model, nullptr, Eigen::VectorXd::Ones(2), Eigen::VectorXd::Ones(3)),
               biodyn::Error);
}

// A run that reaches a configuration where the loop cannot close stops with
// an error that names the time and the state.
TEST(Simulate, LoopFailureDuringRunNamesTimeAndState) {
  // A four-bar that is not a crank-rocker (l1 + l2 > l0 + l3): driven
  // clockwise, the crank reaches a toggle where coupler and rocker align.
  const Model model = Model(biodyn::find_model("four_bar")).with_parameter("l1", 0.55);
  biodyn::ConstantInputs inputs(Eigen::VectorXd::Constant(1, -20.0));
  Simulator sim(model, inputs);
  const double q0 = M_PI / 2, qd0 = 0.0;
  sim.reset(0.0, &q0, &qd0);
  try {
    sim.run(2.0, 0.0, nullptr);
    FAIL() << "expected biodyn::Error";
  } catch (const biodyn::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("t = "), std::string::npos) << m;
    EXPECT_NE(m.find("theta1 = "), std::string::npos) << m;
  }
}

// The two integrators on the same problems: the Runge-Kutta path, which
// integrates the dependent coordinates with the velocity map and projects
// them after each step, gives the revolution (an event on the state) and the
// drive (an event on an output) of a fine Adams run, at the default
// tolerances, with far fewer loop solves; the loops stay closed at every
// row and the projection's corrections stay below the error weights.
TEST(Simulate, RungeKuttaMatchesAdamsAndClosesTheLoopsOnlyPerStep) {
  struct Case {
    Model model;
    Eigen::VectorXd u;
    Event event;
    double q0;
  };
  const Model cyclist = Model(biodyn::find_model("bicycle_1dof")).with_parameter("J_f", 0.5);
  const Model rower(biodyn::find_model("rowing_legs"));
  const std::vector<Case> cases = {
      {cyclist, Eigen::VectorXd::Zero(4),
       {"revolution", Event::Source::kCoordinate, cyclist.coordinate_index("theta4"), M_PI / 2 + 2 * M_PI, +1, true},
       M_PI / 2},
      {rower, Eigen::VectorXd::Constant(1, 100.0),
       {"finish", Event::Source::kOutput, rower.output_index("knee_angle"), 164 * M_PI / 180, +1, true},
       66.6 * M_PI / 180}};
  for (const Case& c : cases) {
    biodyn::ConstantInputs inputs(c.u);
    const double rate = c.model.name() == std::string("rowing_legs") ? 0.0 : 8.0;
    auto event_time = [&](biodyn::SimulationOptions options, long* rhs, long* solves, double* worst_residual) {
      Simulator sim(c.model, inputs, options);
      sim.set_events({c.event});
      sim.reset(0.0, &c.q0, &rate);
      double worst = 0;
      const double t = sim.run(10.0, 0.0, [&](double, Data& data) {
        worst = std::max(worst, biodyn::constraint_residual(c.model, data));
      });
      EXPECT_EQ(sim.fired().size(), 1u) << c.model.name();
      if (rhs) *rhs = sim.rhs_evaluations();
      if (solves) *solves = sim.loop_solves();
      if (worst_residual) *worst_residual = worst;
      if (options.integrator == biodyn::Integrator::kRungeKutta) {
        EXPECT_GT(sim.largest_projection(), 0.0) << c.model.name();
        EXPECT_LT(sim.largest_projection(), 10.0) << c.model.name();
      } else {
        EXPECT_EQ(sim.largest_projection(), 0.0);
      }
      return t;
    };
    const double reference =
        event_time({.rtol = 1e-13, .atol = 1e-15, .integrator = biodyn::Integrator::kAdams}, nullptr, nullptr, nullptr);
    long rhs = 0, solves = 0;
    double residual = 1;
    const double rk = event_time({.integrator = biodyn::Integrator::kRungeKutta}, &rhs, &solves, &residual);
    const double adams = event_time({.integrator = biodyn::Integrator::kAdams}, nullptr, nullptr, nullptr);
    // As accurate as the Adams run at the same tolerances (its error is 4e-8 s for both).
    EXPECT_LT(std::abs(rk - reference), std::max(1e-8, std::abs(adams - reference))) << c.model.name();
    EXPECT_LT(residual, 1e-12) << c.model.name() << ": the loops at the rows";
    EXPECT_LT(solves, rhs / 2) << c.model.name() << ": loop solves per step, not per right-hand side";
    // A tighter run converges to the reference: the event is refined to the
    // accuracy of the steps, not of ARKODE's interpolant.
    const double fine =
        event_time({.rtol = 1e-12, .atol = 1e-14, .integrator = biodyn::Integrator::kRungeKutta}, nullptr, nullptr, nullptr);
    EXPECT_NEAR(fine, reference, 1e-11) << c.model.name();
  }
}

TEST(Simulate, IntegratorNames) {
  for (auto i : {biodyn::Integrator::kAdams, biodyn::Integrator::kRungeKutta})
    EXPECT_EQ(biodyn::parse_integrator(biodyn::integrator_name(i)), i);
  EXPECT_EQ(biodyn::SimulationOptions{}.integrator, biodyn::Integrator::kAdams);
  EXPECT_THROW(biodyn::parse_integrator("rk4"), biodyn::Error);
}

}  // namespace
