// A periodic rowing stroke (seed 000, "Steady-State Analysis", Figure 6):
// the knee torque is periodic with the stroke period P = 3 s,
//   T(t) = a0 + a1 sin(2 pi t / P) + b1 cos(2 pi t / P),
// and a steady state is a fixed point of the stroke map
//   S: (q1, q1') at t = 0  ->  (q1, q1') at t = P,
// found by Newton shooting on S(x) - x = 0 (Jacobian by central differences
// of whole periods; the runtime has no CVODES sensitivities). The seed's
// flow then adjusts the torque until the largest included knee angle of the
// steady stroke is 164 deg. Here the state and the adjusted parameters are
// solved together (common/rowing: find_steady_stroke), by continuation of
// the targets from the first orbit's knee extremes. Two adjusted parameters
// by default, a0 and a1, with two targets: the largest knee angle 164 deg
// and the smallest the catch's 49.97 deg (Table I), so the stroke spans the
// seed's catch and finish; adjust=1 is the seed's flow with one target (a1).
//
// With no load at the slider the constant-torque equilibria are unstable
// (gravity extends the legs, and the torque that holds them grows as they
// extend), so the orbits found are saddles: plain iteration of the stroke map
// (the seed's SteadyStateIC.m) diverges from them, Newton does not. The
// study reports the monodromy matrix (the map's Jacobian at the fixed point)
// and how far several re-simulated periods come back.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "biodyn/error.hpp"
#include "biodyn/io.hpp"
#include "biodyn/analysis/cycling.hpp"
#include "biodyn/analysis/rowing.hpp"
#include "biodyn/analysis/study.hpp"

namespace biodyn::studies {
namespace {

using rowing::kPeriod;
using rowing::number;
using rowing::Rower;

nlohmann::ordered_json newton_json(const rowing::NewtonResult& r) {
  nlohmann::ordered_json j;
  j["converged"] = r.converged;
  j["iterations"] = r.iterations;
  j["residual_norms"] = r.residual_norms;
  if (!r.failure.empty()) j["failure"] = r.failure;
  return j;
}

void run(const StudyArgs& args, StudyOutput& out) {
  allow_options(args, "rowing_steady_state",
                {"a0", "a1", "b1", "q1", "q1_rate", "adjust", "knee_max", "knee_min", "rtol", "periods"});
  const auto wall_start = std::chrono::steady_clock::now();
  const Model model = configured_model("rowing_legs", args);
  const Rower rower(model);
  rowing::PeriodicTorque torque{option(args, "a0", -12), option(args, "a1", -6), option(args, "b1", 0)};
  const Eigen::Vector2d state_guess(rad(option(args, "q1", 50)), option(args, "q1_rate", 0));
  const double adjust = option(args, "adjust", 2);  // 0: none, 1: a1, 2: a0 and a1
  const double knee_max = rad(option(args, "knee_max", rowing::kFinishKneeDeg));
  const double knee_min = args.options.count("knee_min") ? rad(option(args, "knee_min", 0)) : rower.catch_knee;
  const double rtol = option(args, "rtol", 1e-10);
  const double periods_option = option(args, "periods", 5);
  if (adjust != 0 && adjust != 1 && adjust != 2)
    throw Error("rowing_steady_state: adjust must be 0 (fixed torque), 1 (a1 for knee_max) or 2 (a0 and a1 for "
                "knee_max and knee_min); got " + number(adjust));
  if (!(rtol >= 1e-13 && rtol <= 1e-6)) throw Error("rowing_steady_state: rtol must be from 1e-13 to 1e-6 (got " + number(rtol) + ")");
  if (!(periods_option >= 1 && periods_option <= 100) || periods_option != std::floor(periods_option))
    throw Error("rowing_steady_state: periods must be a whole number from 1 to 100 (got " + number(periods_option) + ")");
  if (!(knee_max > knee_min)) throw Error("rowing_steady_state: knee_max must exceed knee_min");
  for (double v : {torque.a0, torque.a1, torque.b1, state_guess[0], state_guess[1]})
    if (!std::isfinite(v)) throw Error("rowing_steady_state: the torque parameters and the guess must be finite");

  rowing::SteadySearch search;
  search.torque = torque;
  search.state_guess = state_guess;
  search.adjust = static_cast<int>(adjust);
  search.knee_max = knee_max;
  search.knee_min = knee_min;
  search.rtol = rtol;
  const rowing::SteadyStroke steady = rowing::find_steady_stroke(rower, search);
  const rowing::FixedPoint& first = steady.first;
  if (!steady.converged) {
    out.summary["converged"] = false;
    throw Error("rowing_steady_state: " + steady.failure);
  }
  torque = steady.torque;
  const rowing::FixedPoint& fp = steady.fixed_point;
  nlohmann::ordered_json adjust_json;
  if (adjust > 0) {
    adjust_json["continuation_steps"] = steady.continuation_steps;
    adjust_json["halved_steps"] = steady.halved_steps;
    adjust_json["newton_iterations"] = steady.newton_iterations;
    adjust_json["last_step"] = newton_json(steady.last_step);
    adjust_json["first_orbit_knee_deg"] = {deg(first.stroke.knee_min), deg(first.stroke.knee_max)};
  }

  // Several periods from the fixed point: how far the state comes back, and
  // the samples for the CSV and plots.
  const int periods = static_cast<int>(periods_option);
  rowing::StrokeOptions many = rowing::period_options(rtol);
  many.duration = periods * kPeriod;
  many.keep_samples = true;
  many.interval = 0.005;
  const CallbackInputs inputs = rowing::torque_inputs(rower, torque);
  const rowing::Stroke long_run = rowing::simulate_stroke(rower, inputs, fp.newton.x[0], fp.newton.x[1], many);
  // The state at each multiple of P (the samples fall on them: P / interval is whole).
  nlohmann::ordered_json returns = nlohmann::ordered_json::array();
  const int per_period = static_cast<int>(std::lround(kPeriod / many.interval));
  for (int k = 1; k <= periods && k * per_period < static_cast<int>(long_run.samples.size()); ++k) {
    const auto& s = long_run.samples[k * per_period];
    returns.push_back({{"t_s", s.t},
                       {"q1_error_rad", s.q[0] - fp.newton.x[0]},
                       {"q1_rate_error_rad_per_s", s.qd[0] - fp.newton.x[1]}});
  }
  // Monodromy matrix (the stroke map's Jacobian at the fixed point) and its
  // eigenvalues: the stability of the steady stroke.
  Eigen::Matrix2d monodromy;
  {
    const auto options = rowing::period_options(rtol);
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d plus = fp.newton.x, minus = fp.newton.x;
      plus[j] += 1e-6;
      minus[j] -= 1e-6;
      const auto sp = rowing::one_period(rower, torque, plus, options);
      const auto sm = rowing::one_period(rower, torque, minus, options);
      monodromy.col(j) = Eigen::Vector2d(sp.q1_end - sm.q1_end, sp.q1d_end - sm.q1d_end) / 2e-6;
    }
  }
  const Eigen::Vector2cd multipliers = monodromy.eigenvalues();

  CsvWriter csv(out.path("orbit.csv"),
                {"t_s", "q1_deg", "q2_deg", "q3_m", "q1_rate_rad_per_s", "knee_deg", "T_knee_N_m", "slider_power_W",
                 "knee_power_W", "kinetic_J", "potential_J", "total_J", "work_J"});
  const int ns = rower.num_segments;
  for (const auto& s : long_run.samples)
    csv.row({s.t, deg(s.q[0]), deg(s.q[1]), s.q[2], s.qd[0], deg(s.knee), s.torque, s.slider_power, s.knee_power,
             s.energy[2 * ns], s.energy[2 * ns + 1], s.energy[2 * ns + 2], s.work});
  csv.close();

  out.summary["model"] = model.name();
  out.summary["parameters"] = model.changed_parameters().empty() ? "defaults (Table III)" : model.changed_parameters();
  out.summary["period_s"] = kPeriod;
  out.summary["torque_curve"] = "T(t) = a0 + a1 sin(2 pi t / P) + b1 cos(2 pi t / P)";
  out.summary["adjusted"] = adjust == 2 ? "a0, a1" : adjust == 1 ? "a1" : "none";
  out.summary["targets_deg"] = {{"knee_max", deg(knee_max)}};
  if (adjust == 2) out.summary["targets_deg"]["knee_min"] = deg(knee_min);  // no NaN (null) when not a target
  out.summary["guess"] = {{"a0_N_m", option(args, "a0", -12)},
                          {"a1_N_m", option(args, "a1", -6)},
                          {"b1_N_m", option(args, "b1", 0)},
                          {"q1_deg", deg(state_guess[0])},
                          {"q1_rate_rad_per_s", state_guess[1]}};
  out.summary["converged"] = true;
  out.summary["torque_N_m"] = {{"a0", torque.a0}, {"a1", torque.a1}, {"b1", torque.b1}};
  out.summary["first_fixed_point"] = {{"q1_deg", deg(first.newton.x[0])},
                                      {"q1_rate_rad_per_s", first.newton.x[1]},
                                      {"newton", newton_json(first.newton)}};
  if (adjust > 0) out.summary["adjustment"] = adjust_json;
  out.summary["fixed_point"] = {{"q1_deg", deg(fp.newton.x[0])},
                                {"q1_rad", fp.newton.x[0]},
                                {"q1_rate_rad_per_s", fp.newton.x[1]},
                                {"newton", newton_json(fp.newton)}};
  out.summary["stroke"] = {{"knee_max_deg", deg(fp.stroke.knee_max)},
                           {"knee_max_time_s", fp.stroke.knee_max_time},
                           {"knee_min_deg", deg(fp.stroke.knee_min)},
                           {"knee_min_time_s", fp.stroke.knee_min_time},
                           {"work_per_period_J", fp.stroke.work},
                           {"energy_change_per_period_J", fp.stroke.energy_change},
                           {"max_energy_balance_error_J", fp.stroke.max_balance_error},
                           {"max_constraint_residual", fp.stroke.max_constraint_residual}};
  out.summary["monodromy"] = {{"matrix", {{monodromy(0, 0), monodromy(0, 1)}, {monodromy(1, 0), monodromy(1, 1)}}},
                              {"multipliers_abs", {std::abs(multipliers[0]), std::abs(multipliers[1])}},
                              {"stable", std::abs(multipliers[0]) < 1 && std::abs(multipliers[1]) < 1}};
  out.summary["returns"] = returns;
  out.summary["seed"] = "Figure 6 flow; the seed's search never converged (its q.m did not divide by M)";

  const std::string path = csv.path();
  std::ostringstream plot;
  plot << "set multiplot layout 3,1 title 'rowing_legs: steady stroke, T = " << number(torque.a0) << " + "
       << number(torque.a1) << " sin(2 pi t/3) + " << number(torque.b1) << " cos(2 pi t/3) N m, " << periods
       << " periods'\nset grid\nset datafile separator ','\nset xlabel 'time [s]'\n"
       << "set ylabel 'knee angle [deg]'\nplot " << gnuplot_string(path) << " skip 1 using 1:6 with lines lw 2 title 'knee', "
       << deg(knee_max) << " with lines dt 2 lc rgb 'red' title 'target max'\n"
       << "set ylabel 'T_knee [N m]'\nplot " << gnuplot_string(path) << " skip 1 using 1:7 with lines lw 2 title 'torque'\n"
       << "set ylabel 'energy [J]'\nplot " << gnuplot_string(path) << " skip 1 using 1:10 with lines title 'kinetic', '' skip 1 using 1:11 "
       << "with lines title 'potential', '' skip 1 using 1:12 with lines lw 2 title 'total'\nunset multiplot\n";
  render_plot(out.path("orbit.png"), plot.str(), 1100, 1000);
  std::ostringstream phase;
  phase << "set title 'phase portrait over " << periods << " periods from the fixed point'\nset grid\n"
        << "set datafile separator ','\nset xlabel 'q1 [deg]'\nset ylabel 'dq1/dt [rad/s]'\n"
        << "plot " << gnuplot_string(path) << " skip 1 using 2:5 with lines lw 2 title 'orbit', '-' with points pt 7 ps 2 title 'fixed point'\n"
        << deg(fp.newton.x[0]) << " " << fp.newton.x[1] << "\ne\n";
  render_plot(out.path("phase.png"), phase.str(), 900, 700);
  out.summary["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
}

}  // namespace

BIODYN_REGISTER_STUDY(kRowingSteadyState, "rowing_steady_state",
                      "seed 000 Figure 6: a periodic stroke by Newton shooting, torque adjusted to a 164 deg knee",
                      "rowing_legs",
                      "a0=-12,a1=-6,b1=0: torque a0 + a1 sin(2 pi t/3) + b1 cos(2 pi t/3) N m (guesses when adjusted); "
                      "q1=50: guess of q1 at t = 0 (deg); q1_rate=0: guess of its rate (rad/s); "
                      "adjust=2: 0 fixed torque, 1 a1 for knee_max (the seed's flow), 2 a0 and a1 for knee_max and "
                      "knee_min; knee_max=164, knee_min=catch (49.97): targets (deg); rtol=1e-10; periods=5: re-simulated",
                      run);

}  // namespace biodyn::studies
