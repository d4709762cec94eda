// Helpers the rowing studies share (seed 000, rowing_legs): knee torque
// curves, one stroke simulated and sampled with its finish (the largest knee
// angle) located, and a damped Newton iteration with a finite-difference
// Jacobian for the shooting and calibration problems.
#pragma once

#include <Eigen/Dense>

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "biodyn/model.hpp"
#include "biodyn/simulate.hpp"

namespace biodyn::studies::rowing {

/// The seed's stroke: 20 strokes/min (its Results), from rest at the catch
/// q1 = 66.6 deg (Table I), knee no further than 164 deg (its Figure 6 flow).
inline constexpr double kPeriod = 3.0;          // s
inline constexpr double kCatchQ1Deg = 66.6;     // deg
inline constexpr double kFinishKneeDeg = 164.0; // deg

/// A number for messages and plot titles (10 significant digits).
inline std::string number(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

/// Indices of the model's names the studies use.
struct Rower {
  explicit Rower(const Model& model);
  const Model& model;
  int q1, q2, q3;          // coordinates
  int torque;              // input T_knee
  int knee, slider_power;  // outputs
  int num_segments;
  double catch_q1;         // rad
  double catch_knee;       // rad, the included knee angle at the catch
  double torso_mass;       // m3, kg
};

/// Knee torque T(t) in N m.
using TorqueCurve = std::function<double(double t)>;

/// The inputs of rowing_legs from a torque curve (T_knee = curve(t)).
CallbackInputs torque_inputs(const Rower& rower, TorqueCurve curve);

/// One sampled instant of a stroke.
struct StrokeSample {
  double t;
  double q[3], qd[3], qdd[3];  // q1, q2, q3 (rad, rad, m) and rates
  double torque;               // N m
  double knee, knee_rate;      // rad, rad/s
  double slider_force;         // m3 q3'' (N)
  double slider_power;         // m3 q3'' q3' (W)
  double knee_power;           // T_knee (q2' - q1') (W)
  Eigen::VectorXd energy;      // [T per segment, V per segment, T, V, T + V] (J)
  double work;                 // of the knee torque since t0 (J)
};

struct StrokeOptions {
  double duration = kPeriod;  // s
  double interval = 0.002;    // s between samples (also at events and the end)
  double rtol = 1e-10;
  /// Terminal events: the knee back at its catch angle (falling) and the
  /// knee at full extension (rising, 180 deg).
  bool stop_at_catch = true;
  bool stop_at_full_extension = true;
  bool keep_samples = true;
};

struct Stroke {
  std::vector<StrokeSample> samples;
  std::string end = "time";  // "time", "catch" or "full_extension"
  double end_time = 0;
  double q1_end = 0, q1d_end = 0;  // rad, rad/s at the end
  double knee_max = 0;             // rad, largest knee angle (at a turning point or the end)
  double knee_max_time = 0;        // s
  double knee_min = 0;             // rad
  double knee_min_time = 0;        // s
  bool finish_found = false;       // the knee turned (its rate crossed zero falling) before the end
  double finish_time = 0;          // s, the first such turning point
  double finish_knee = 0;          // rad
  double work = 0;                 // J
  double energy_change = 0;        // J, E(end) - E(0)
  double max_balance_error = 0;    // J, max over samples of |E(t) - E(0) - W(t)|
  double max_constraint_residual = 0;
  long steps = 0, rhs_evaluations = 0;
};

/// Integrates rowing_legs from (q1_0, q1d_0) at t = 0 under `inputs`.
/// Extremal knee angles are located to about 1e-12 s by re-integrating from
/// the samples on either side (TOMS 748 on the knee rate).
Stroke simulate_stroke(const Rower& rower, const InputSchedule& inputs, double q1_0, double q1d_0,
                       const StrokeOptions& options);

/// One stroke from rest at the catch under a torque curve.
Stroke stroke_from_catch(const Rower& rower, const TorqueCurve& curve, const StrokeOptions& options);

/// Damped Newton on f(x) = 0 with a central-difference Jacobian (steps h) and
/// Eigen's column-pivoting QR, for the shooting and calibration problems; the
/// caller weighs the residuals so that their Euclidean norm is meaningful.
/// (Not the runtime's loop-closure Newton, biodyn::NewtonOptions. Hand-written
/// rather than KINSOL because its globalisation is part of the studies'
/// documented results: a trial step is halved, up to 10 times, until the
/// residual falls, and a trajectory that fails counts as no decrease; which of
/// the seed's guesses converge, and in how many iterations, follows from it,
/// docs/studies/rowing_steady_state.md.)
struct ShootingOptions {
  double tolerance = 1e-10;  // on the residual norm
  int max_iterations = 30;
};
struct ShootingResult {
  Eigen::VectorXd x;
  bool converged = false;
  int iterations = 0;
  std::vector<double> residual_norms;  // per iterate, starting with the guess
  std::string failure;                 // why it stopped, if it did not converge
};
/// f may throw biodyn::Error (the trajectory failed); a trial step is then
/// halved, and a failure at the guess ends the iteration.
ShootingResult shooting_newton(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& guess,
                    const Eigen::VectorXd& h, const ShootingOptions& options);

/// A knee torque curve through knots (t in s, u in N m): linear between
/// them, held beyond the first and the last.
struct Knots {
  std::vector<double> t, u;
  double operator()(double x) const;
};

/// The seed's linear ramp (its Figure 5): T(t) = torque (1 - t / zero).
struct Ramp {
  double torque, zero;  // N m at t = 0; s where it crosses zero
  double operator()(double t) const { return torque * (1 - t / zero); }
};

/// The ramp's two numbers from two conditions of the seed: from rest at the
/// catch, the knee turns (the finish) at 164 deg and is back at the catch
/// angle at t = kPeriod. Newton from `guess`; result.x = (torque, zero).
ShootingResult calibrate_ramp(const Rower& rower, const Ramp& guess, const StrokeOptions& options);

/// A knee torque periodic with the stroke period:
/// T(t) = a0 + a1 sin(2 pi t / P) + b1 cos(2 pi t / P) (N m). With b1 = 0 the
/// steady stroke is symmetric about t = P/4 and 3P/4, so the knee's extremes
/// fall inside the period, where they are smooth functions of the state and
/// the torque (at t = 0 they would switch between the ends and the inside).
struct PeriodicTorque {
  double a0, a1, b1;
  double operator()(double t) const;
};

/// Options of one period of the stroke map: no catch event, no samples kept.
StrokeOptions period_options(double rtol);

/// One period from x = (q1, q1') at t = 0; throws Error when the knee reaches
/// full extension or folds below 0 (the orbit is not physical).
Stroke one_period(const Rower& rower, const PeriodicTorque& torque, const Eigen::Vector2d& x,
                  const StrokeOptions& options);

struct FixedPoint {
  ShootingResult newton;
  Stroke stroke;  // the period from the fixed point (when converged)
};
/// Newton on S(x) - x, S the stroke map (Jacobian by central differences of
/// whole periods, h = 1e-6), to 1e-10.
FixedPoint fixed_point(const Rower& rower, const PeriodicTorque& torque, const Eigen::Vector2d& guess, double rtol);

/// The seed's Figure 6 search: the fixed point at the guessed torque, then
/// (adjust = 1) a1, or (adjust = 2) a0 and a1, adjusted until the steady
/// stroke's largest knee angle is knee_max (and its smallest knee_min): one
/// Newton iteration on the state and the parameters together, by
/// continuation of the targets from the first orbit's extremes.
struct SteadySearch {
  PeriodicTorque torque{-12, -6, 0};  // N m; guesses of the adjusted ones
  Eigen::Vector2d state_guess{0.872664625997165, 0.0};  // q1 (rad), q1' (rad/s): 50 deg, at rest
  int adjust = 2;
  double knee_max = 0, knee_min = 0;  // rad
  double rtol = 1e-10;
};
struct SteadyStroke {
  bool converged = false;
  std::string failure;
  PeriodicTorque torque{0, 0, 0};
  FixedPoint first, fixed_point;  // at the guessed torque; at the final one
  int continuation_steps = 0, halved_steps = 0, newton_iterations = 0;
  ShootingResult last_step;
};
SteadyStroke find_steady_stroke(const Rower& rower, const SteadySearch& search);

}  // namespace biodyn::studies::rowing
