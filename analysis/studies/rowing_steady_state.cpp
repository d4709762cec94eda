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
#include "biodyn/analysis/studies/rowing_steady_state.hpp"

#include <chrono>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "biodyn/analysis/cycling.hpp"
#include "biodyn/analysis/report.hpp"
#include "biodyn/analysis/study.hpp"
#include "biodyn/error.hpp"
#include "biodyn/io.hpp"

namespace biodyn::studies {

using rowing::kPeriod;
using rowing::Rower;

RowingSteadyResult compute_rowing_steady_state(const Rower& rower, const RowingSteadyOptions& options) {
  RowingSteadyResult r;
  r.steady = rowing::find_steady_stroke(rower, options.search);
  if (!r.steady.converged) throw Error("rowing_steady_state: " + r.steady.failure);
  const Eigen::Vector2d x = r.steady.fixed_point.newton.x;
  const double rtol = options.search.rtol;
  // Several periods from the fixed point: how far the state comes back, and
  // the samples for the CSV and plots.
  rowing::StrokeOptions many = rowing::period_options(rtol);
  many.duration = options.periods * kPeriod;
  many.keep_samples = true;
  many.interval = 0.005;
  const CallbackInputs inputs = rowing::torque_inputs(rower, r.steady.torque);
  r.long_run = rowing::simulate_stroke(rower, inputs, x[0], x[1], many);
  // The state at each multiple of P (the samples fall on them: P / interval is whole).
  const int per_period = static_cast<int>(std::lround(kPeriod / many.interval));
  for (int k = 1; k <= options.periods && k * per_period < static_cast<int>(r.long_run.samples.size()); ++k) {
    const auto& s = r.long_run.samples[k * per_period];
    r.returns.push_back({s.t, s.q[0] - x[0], s.qd[0] - x[1]});
  }
  // Monodromy matrix (the stroke map's Jacobian at the fixed point) and its
  // eigenvalues: the stability of the steady stroke.
  const auto period = rowing::period_options(rtol);
  for (int j = 0; j < 2; ++j) {
    Eigen::Vector2d plus = x, minus = x;
    plus[j] += 1e-6;
    minus[j] -= 1e-6;
    const auto sp = rowing::one_period(rower, r.steady.torque, plus, period);
    const auto sm = rowing::one_period(rower, r.steady.torque, minus, period);
    r.monodromy.col(j) = Eigen::Vector2d(sp.q1_end - sm.q1_end, sp.q1d_end - sm.q1d_end) / 2e-6;
  }
  r.multipliers = r.monodromy.eigenvalues();
  return r;
}

namespace {

nlohmann::ordered_json newton_json(const rowing::ShootingResult& r) {
  nlohmann::ordered_json j;
  j["converged"] = r.converged;
  j["iterations"] = r.iterations;
  j["residual_norms"] = r.residual_norms;
  if (!r.failure.empty()) j["failure"] = r.failure;
  return j;
}

RowingSteadyOptions read_options(const StudyArgs& args, const Rower& rower) {
  allow_options(args, "rowing_steady_state",
                {"a0", "a1", "b1", "q1", "q1_rate", "adjust", "knee_max", "knee_min", "rtol", "periods"});
  RowingSteadyOptions o;
  rowing::SteadySearch& search = o.search;
  search.torque = {option(args, "a0", -12), option(args, "a1", -6), option(args, "b1", 0)};
  search.state_guess = Eigen::Vector2d(rad(option(args, "q1", 50)), option(args, "q1_rate", 0));
  const double adjust = option(args, "adjust", 2);  // 0: none, 1: a1, 2: a0 and a1
  search.knee_max = rad(option(args, "knee_max", rowing::kFinishKneeDeg));
  search.knee_min = args.options.count("knee_min") ? rad(option(args, "knee_min", 0)) : rower.catch_knee;
  search.rtol = option(args, "rtol", 1e-10);
  const double periods = option(args, "periods", 5);
  if (adjust != 0 && adjust != 1 && adjust != 2)
    throw Error("rowing_steady_state: adjust must be 0 (fixed torque), 1 (a1 for knee_max) or 2 (a0 and a1 for "
                "knee_max and knee_min); got " + rowing::number(adjust));
  if (!(search.rtol >= 1e-13 && search.rtol <= 1e-6))
    throw Error("rowing_steady_state: rtol must be from 1e-13 to 1e-6 (got " + rowing::number(search.rtol) + ")");
  if (!(periods >= 1 && periods <= 100) || periods != std::floor(periods))
    throw Error("rowing_steady_state: periods must be a whole number from 1 to 100 (got " + rowing::number(periods) + ")");
  if (!(search.knee_max > search.knee_min)) throw Error("rowing_steady_state: knee_max must exceed knee_min");
  for (double v : {search.torque.a0, search.torque.a1, search.torque.b1, search.state_guess[0], search.state_guess[1]})
    if (!std::isfinite(v)) throw Error("rowing_steady_state: the torque parameters and the guess must be finite");
  search.adjust = static_cast<int>(adjust);
  o.periods = static_cast<int>(periods);
  return o;
}

void write_orbit_csv(const Rower& rower, const rowing::Stroke& run, const std::string& path) {
  CsvWriter csv(path, {header_cell("t", "s"), header_cell("q1", "rad"), header_cell("q2", "rad"), header_cell("q3", "m"),
                       header_cell("q1_rate", "rad/s"), header_cell("knee", "rad"), header_cell("T_knee", "N m"),
                       header_cell("slider_power", "W"), header_cell("knee_power", "W"), header_cell("kinetic", "J"),
                       header_cell("potential", "J"), header_cell("total", "J"), header_cell("work", "J")});
  const int ns = rower.num_segments;
  for (const auto& s : run.samples)
    csv.row({s.t, s.q[0], s.q[1], s.q[2], s.qd[0], s.knee, s.torque, s.slider_power, s.knee_power,
             s.energy[2 * ns], s.energy[2 * ns + 1], s.energy[2 * ns + 2], s.work});
  csv.close();
}

void plots(const RowingSteadyOptions& o, const RowingSteadyResult& r, const std::string& csv, StudyOutput& out) {
  const rowing::PeriodicTorque& torque = r.steady.torque;
  const std::string data = gnuplot_string(csv) + " skip 1 using ";
  std::ostringstream plot;
  plot << "set multiplot layout 3,1 title 'rowing_legs: steady stroke, T = " << rowing::number(torque.a0) << " + "
       << rowing::number(torque.a1) << " sin(2 pi t/3) + " << rowing::number(torque.b1) << " cos(2 pi t/3) N m, " << o.periods
       << " periods'\nset grid\nset datafile separator ','\nset xlabel 'time [s]'\nset key outside right\n"
       << "set ylabel 'knee angle [deg]'\nplot " << data << "1:($6*180/pi) with lines lw 2 title 'knee', "
       << deg(o.search.knee_max) << " with lines dt 2 lc rgb 'red' title 'target max'\n"
       << "set ylabel 'T_knee [N m]'\nplot " << data << "1:7 with lines lw 2 title 'torque'\n"
       << "set ylabel 'energy [J]'\nplot " << data << "1:10 with lines title 'kinetic', '' skip 1 using 1:11 "
       << "with lines title 'potential', '' skip 1 using 1:12 with lines lw 2 title 'total'\nunset multiplot\n";
  render_plot(out.path("orbit.png"), plot.str(), 1100, 1000);
  const Eigen::Vector2d x = r.steady.fixed_point.newton.x;
  std::ostringstream phase;
  phase << "set title 'phase portrait over " << o.periods << " periods from the fixed point'\nset grid\n"
        << "set datafile separator ','\nset xlabel 'q1 [deg]'\nset ylabel 'dq1/dt [rad/s]'\nset key outside right\n"
        << "plot " << data << "($2*180/pi):5 with lines lw 2 title 'orbit', '-' with points pt 7 ps 2 title 'fixed point'\n"
        << deg(x[0]) << " " << x[1] << "\ne\n";
  render_plot(out.path("phase.png"), phase.str(), 900, 700);
}

nlohmann::ordered_json adjustment_json(const rowing::SteadyStroke& steady) {
  return {{"continuation_steps", steady.continuation_steps},
          {"halved_steps", steady.halved_steps},
          {"newton_iterations", steady.newton_iterations},
          {"last_step", newton_json(steady.last_step)},
          {"first_orbit_knee", {steady.first.stroke.knee_min, steady.first.stroke.knee_max}}};
}

void report(const Model& model, const RowingSteadyOptions& o, const RowingSteadyResult& r, StudyOutput& out) {
  const std::string csv = out.path("orbit.csv");
  write_orbit_csv(Rower(model), r.long_run, csv);
  const rowing::FixedPoint &first = r.steady.first, &fp = r.steady.fixed_point;
  const rowing::PeriodicTorque& torque = r.steady.torque;
  const int adjust = o.search.adjust;
  out.summary["model"] = model.name();
  out.summary["changed_parameters"] = model.changed_parameters().empty() ? "defaults (Table III)" : model.changed_parameters();
  out.summary["period"] = kPeriod;
  out.summary["torque_curve"] = "T(t) = a0 + a1 sin(2 pi t / P) + b1 cos(2 pi t / P)";
  out.summary["adjusted"] = adjust == 2 ? "a0, a1" : adjust == 1 ? "a1" : "none";
  out.summary["targets"] = {{"knee_max", o.search.knee_max}};
  if (adjust == 2) out.summary["targets"]["knee_min"] = o.search.knee_min;  // no NaN (null) when not a target
  out.summary["guess"] = {{"a0", o.search.torque.a0}, {"a1", o.search.torque.a1}, {"b1", o.search.torque.b1},
                          {"q1", o.search.state_guess[0]}, {"q1_rate", o.search.state_guess[1]}};
  out.summary["options"] = {{"rtol", o.search.rtol}, {"periods", o.periods}, {"adjust", adjust}};
  out.summary["converged"] = true;
  out.summary["torque"] = {{"a0", torque.a0}, {"a1", torque.a1}, {"b1", torque.b1}};
  out.summary["first_fixed_point"] = {
      {"q1", first.newton.x[0]}, {"q1_rate", first.newton.x[1]}, {"newton", newton_json(first.newton)}};
  if (adjust > 0) out.summary["adjustment"] = adjustment_json(r.steady);
  out.summary["fixed_point"] = {{"q1", fp.newton.x[0]}, {"q1_rate", fp.newton.x[1]}, {"newton", newton_json(fp.newton)}};
  out.summary["stroke"] = {{"knee_max", fp.stroke.knee_max},
                           {"knee_max_time", fp.stroke.knee_max_time},
                           {"knee_min", fp.stroke.knee_min},
                           {"knee_min_time", fp.stroke.knee_min_time},
                           {"work_per_period", fp.stroke.work},
                           {"energy_change_per_period", fp.stroke.energy_change},
                           {"max_energy_balance_error", fp.stroke.max_balance_error},
                           {"max_constraint_residual", fp.stroke.max_constraint_residual}};
  const Eigen::Matrix2d& m = r.monodromy;
  out.summary["monodromy"] = {{"matrix", {{m(0, 0), m(0, 1)}, {m(1, 0), m(1, 1)}}},
                              {"multipliers_abs", {std::abs(r.multipliers[0]), std::abs(r.multipliers[1])}},
                              {"stable", std::abs(r.multipliers[0]) < 1 && std::abs(r.multipliers[1]) < 1}};
  nlohmann::ordered_json returns = nlohmann::ordered_json::array();
  for (const auto& ret : r.returns)
    returns.push_back({{"time", ret.t}, {"q1_error", ret.q1_error}, {"q1_rate_error", ret.q1_rate_error}});
  out.summary["returns"] = returns;
  out.summary["seed"] = "Figure 6 flow; the seed's search never converged (its q.m did not divide by M)";
  plots(o, r, csv, out);
  out.say("steady stroke: T = " + rowing::number(torque.a0) + " + " + rowing::number(torque.a1) + " sin(2 pi t/3) + " +
          rowing::number(torque.b1) + " cos(2 pi t/3) N m, q1(0) = " + rowing::number(deg(fp.newton.x[0])) + " deg, knee " +
          rowing::number(deg(fp.stroke.knee_min)) + " to " + rowing::number(deg(fp.stroke.knee_max)) + " deg");
  out.say(std::string("Floquet multipliers |") + rowing::number(std::abs(r.multipliers[0])) + "|, |" +
          rowing::number(std::abs(r.multipliers[1])) + "|: " +
          (std::abs(r.multipliers[0]) < 1 && std::abs(r.multipliers[1]) < 1 ? "stable" : "unstable (a saddle)"));
}

const std::map<std::string, std::string>& summary_units() {
  static const std::map<std::string, std::string> u = {
      {"period", "s"}, {"knee_max", "rad"}, {"knee_min", "rad"}, {"a0", "N m"}, {"a1", "N m"}, {"b1", "N m"},
      {"q1", "rad"}, {"q1_rate", "rad/s"}, {"rtol", "1"}, {"residual_norms", "1"}, {"first_orbit_knee", "rad"},
      {"knee_max_time", "s"}, {"knee_min_time", "s"}, {"work_per_period", "J"}, {"energy_change_per_period", "J"},
      {"max_energy_balance_error", "J"}, {"max_constraint_residual", "m"}, {"matrix", "1"},
      {"multipliers_abs", "1"}, {"time", "s"}, {"q1_error", "rad"}, {"q1_rate_error", "rad/s"}, {"wall_time", "s"}};
  return u;
}

void run(const StudyArgs& args, StudyOutput& out) {
  const auto wall_start = std::chrono::steady_clock::now();
  const Model model = configured_model("rowing_legs", args);
  const Rower rower(model);
  const RowingSteadyOptions options = read_options(args, rower);
  out.progress("Newton shooting on the stroke map, then the torque adjusted by continuation", true);
  const RowingSteadyResult result = compute_rowing_steady_state(rower, options);
  report(model, options, result, out);
  out.summary["wall_time"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  out.summary["units"] = units_of(out.summary, summary_units());
}

}  // namespace

BIODYN_REGISTER_STUDY(kRowingSteadyState, "rowing_steady_state",
                      "seed 000 Figure 6: a periodic stroke by Newton shooting, torque adjusted to a 164 deg knee",
                      "rowing_legs",
                      "a0=-12,a1=-6,b1=0: torque a0 + a1 sin(2 pi t/3) + b1 cos(2 pi t/3) N m (guesses when adjusted); "
                      "q1=50: guess of q1 at t = 0 (deg); q1_rate=0: guess of its rate (rad/s); "
                      "adjust=2: 0 fixed torque, 1 a1 for knee_max (the seed's flow), 2 a0 and a1 for knee_max and "
                      "knee_min; knee_max=164, knee_min=catch (49.97): targets (deg); rtol=1e-10; periods=5: re-simulated",
                      run, "q1,knee_max,knee_min");

}  // namespace biodyn::studies
