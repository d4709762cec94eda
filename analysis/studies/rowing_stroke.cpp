// One rowing stroke from rest at the catch (seed 000, "Transient Analysis",
// Figures 5 and 7 to 10): rowing_legs driven by a knee torque curve in time,
// the knee angle, the kinetic and potential energy of each body and of the
// system, the power at the slider P = m3 q3'' q3' (force times slider
// velocity; the seed differentiated the velocity numerically, here q3'' is
// the model's), and the energy balance: the work of the torque (integrated
// by the simulator as a state) against the change of the total energy.
//
// The seed's curve is "a linear ramp" set by the stroke period, the drive's
// duration and a non-zero torque at t = 0 (its Figure 5, whose numbers are
// lost with the figure): here T(t) = T0 (1 - t / t_zero), extension torque
// until t_zero, flexion after. Without the figure, T0 and t_zero are fixed by
// what the seed asks of the stroke: the knee turns at the finish at 164 deg
// and is back at the catch angle (49.97 deg) at the end of the 3 s period
// (20 strokes/min), two conditions solved by Newton for the two numbers.
// A user curve (knots t1,u1,t2,u2,... in s and N m, linear between them,
// held beyond the last) runs beside it.
//
// The stroke ends at a terminal event: the knee back at its catch angle
// (falling), or the knee at full extension (180 deg; the legs are not meant
// to pass 164 deg), or the time limit.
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

constexpr int kMaxKnots = 16;

struct Knots {
  std::vector<double> t, u;
  double operator()(double x) const {
    if (x <= t.front()) return u.front();
    for (size_t k = 1; k < t.size(); ++k)
      if (x <= t[k]) return u[k - 1] + (u[k] - u[k - 1]) * (x - t[k - 1]) / (t[k] - t[k - 1]);
    return u.back();
  }
};

nlohmann::ordered_json stroke_json(const Rower& rower, const rowing::Stroke& s) {
  const int ns = rower.num_segments;
  const auto& first = s.samples.front();
  const auto& last = s.samples.back();
  double peak_power = -INFINITY, peak_time = 0, min_power = INFINITY, min_time = 0;
  double max_work = 0;
  Eigen::VectorXd peak_energy = Eigen::VectorXd::Constant(first.energy.size(), -INFINITY);
  for (const auto& p : s.samples) {
    if (p.slider_power > peak_power) peak_power = p.slider_power, peak_time = p.t;
    if (p.slider_power < min_power) min_power = p.slider_power, min_time = p.t;
    max_work = std::max({max_work, std::abs(p.work), std::abs(p.energy[2 * ns + 2] - first.energy[2 * ns + 2])});
    peak_energy = peak_energy.cwiseMax(p.energy);
  }
  const char* const bodies[] = {"shank", "thigh", "torso"};
  nlohmann::ordered_json per_body;
  for (int b = 0; b < ns; ++b)
    per_body[bodies[b]] = {{"kinetic_max_J", peak_energy[b]},
                           {"potential_max_J", peak_energy[ns + b]},
                           {"kinetic_start_J", first.energy[b]},
                           {"potential_start_J", first.energy[ns + b]},
                           {"kinetic_end_J", last.energy[b]},
                           {"potential_end_J", last.energy[ns + b]}};
  nlohmann::ordered_json j;
  j["end"] = s.end;
  j["end_time_s"] = s.end_time;
  j["end_state"] = {{"q1_deg", deg(s.q1_end)}, {"q1_rate_rad_per_s", s.q1d_end},
                    {"knee_deg", deg(last.knee)}, {"slider_velocity_m_per_s", last.qd[2]}};
  j["finish_found"] = s.finish_found;
  if (s.finish_found) j["finish"] = {{"t_s", s.finish_time}, {"knee_deg", deg(s.finish_knee)}};
  j["knee_max_deg"] = deg(s.knee_max);
  j["knee_max_time_s"] = s.knee_max_time;
  j["slider_power"] = {{"max_W", peak_power},
                       {"max_at_s", peak_time},
                       {"max_at_fraction_of_stroke", peak_time / s.end_time},
                       {"min_W", min_power},
                       {"min_at_s", min_time}};
  j["energy_J"] = {{"kinetic_start", first.energy[2 * ns]}, {"potential_start", first.energy[2 * ns + 1]},
                   {"total_start", first.energy[2 * ns + 2]}, {"kinetic_end", last.energy[2 * ns]},
                   {"potential_end", last.energy[2 * ns + 1]}, {"total_end", last.energy[2 * ns + 2]}};
  j["per_body"] = per_body;
  j["work_J"] = s.work;
  j["energy_change_J"] = s.energy_change;
  j["energy_balance"] = {{"max_abs_error_J", s.max_balance_error},
                         {"max_relative_error", max_work > 0 ? s.max_balance_error / max_work : 0.0},
                         {"relative_to", "the largest |work| or |E(t) - E(0)| along the stroke"}};
  j["max_constraint_residual"] = s.max_constraint_residual;
  j["steps"] = s.steps;
  j["rhs_evaluations"] = s.rhs_evaluations;
  return j;
}

void write_csv(const Rower& rower, const rowing::Stroke& s, const std::string& path) {
  const int ns = rower.num_segments;
  CsvWriter csv(path, {"t_s", "q1_deg", "q2_deg", "q3_m", "q1_rate_rad_per_s", "slider_velocity_m_per_s",
                       "knee_deg", "T_knee_N_m", "kinetic_shank_J", "kinetic_thigh_J", "kinetic_torso_J",
                       "potential_shank_J", "potential_thigh_J", "potential_torso_J", "kinetic_J", "potential_J",
                       "total_J", "work_J", "slider_force_N", "slider_power_W", "knee_power_W"});
  for (const auto& p : s.samples) {
    std::vector<double> row = {p.t, deg(p.q[0]), deg(p.q[1]), p.q[2], p.qd[0], p.qd[2], deg(p.knee), p.torque};
    for (int k = 0; k < 2 * ns + 3; ++k) row.push_back(p.energy[k]);
    row.insert(row.end(), {p.work, p.slider_force, p.slider_power, p.knee_power});
    csv.row(row);
  }
  csv.close();
}

void plots(StudyOutput& out, const std::string& name, const std::string& title, const std::string& csv) {
  const std::string head = "set grid\nset datafile separator ','\nset xlabel 'time [s]'\nset key outside right\n";
  std::ostringstream knee;
  knee << "set multiplot layout 2,1 title '" << title << "'\n" << head
       << "set ylabel 'knee angle [deg]'\nplot " << gnuplot_string(csv) << " skip 1 using 1:7 with lines lw 2 title 'knee', "
       << rowing::kFinishKneeDeg << " with lines dt 2 lc rgb 'red' title '164 deg'\n"
       << "set ylabel 'T_knee [N m]'\nplot " << gnuplot_string(csv) << " skip 1 using 1:8 with lines lw 2 title 'knee torque'\n"
       << "unset multiplot\n";
  render_plot(out.path(name + "_knee.png"), knee.str(), 1100, 800);
  std::ostringstream coords;
  coords << "set multiplot layout 2,1 title '" << title << "'\n" << head
         << "set ylabel 'angle [deg]'\nplot " << gnuplot_string(csv) << " skip 1 using 1:2 with lines lw 2 title 'q1 (shank)', '' "
         << "skip 1 using 1:3 with lines lw 2 title 'q2 (thigh)'\nset ylabel 'q3 [m]'\nplot " << gnuplot_string(csv)
         << " skip 1 using 1:4 with lines lw 2 title 'q3 (slider)'\nunset multiplot\n";
  render_plot(out.path(name + "_coordinates.png"), coords.str(), 1100, 800);
  std::ostringstream energy;
  energy << "set multiplot layout 2,1 title '" << title << ": energies'\n" << head << "set ylabel 'kinetic [J]'\nplot "
         << gnuplot_string(csv) << " skip 1 using 1:9 with lines title 'shank', '' skip 1 using 1:10 with lines title 'thigh', "
         << "'' skip 1 using 1:11 with lines title 'torso', '' skip 1 using 1:15 with lines lw 2 title 'system'\n"
         << "set ylabel 'potential, total [J]'\nplot " << gnuplot_string(csv)
         << " skip 1 using 1:12 with lines title 'V shank', '' skip 1 using 1:13 with lines title 'V thigh', "
         << "'' skip 1 using 1:14 with lines title 'V torso', '' skip 1 using 1:16 with lines lw 2 title 'V system', "
         << "'' skip 1 using 1:17 with lines lw 3 title 'total', '' skip 1 using 1:($17-$18) with lines dt 2 lw 2 "
         << "title 'total - work'\nunset multiplot\n";
  render_plot(out.path(name + "_energy.png"), energy.str(), 1100, 900);
  std::ostringstream power;
  power << "set title '" << title << ": power at the slider'\n" << head << "set ylabel 'power [W]'\nplot " << gnuplot_string(csv)
        << " skip 1 using 1:20 with lines lw 2 title 'slider m3 q3\"\" q3\"', '' skip 1 using 1:21 with lines "
        << "title 'knee torque'\n";
  render_plot(out.path(name + "_power.png"), power.str(), 1100, 600);
}

// "t3", "u3": the option names of knot k. (Appending, not "t" + to_string:
// GCC 12 warns falsely, -Wrestrict, on that operator+.)
std::string knot_key(char variable, int k) {
  std::string key(1, variable);
  key += std::to_string(k);
  return key;
}

void run(const StudyArgs& args, StudyOutput& out) {
  std::vector<std::string> keys = {"ramp_torque", "ramp_zero", "duration", "rtol", "interval"};
  for (int k = 1; k <= kMaxKnots; ++k) keys.push_back(knot_key('t', k)), keys.push_back(knot_key('u', k));
  allow_options(args, "rowing_stroke", keys);
  const auto wall_start = std::chrono::steady_clock::now();
  const Model model = configured_model("rowing_legs", args);
  const Rower rower(model);
  rowing::StrokeOptions options;
  options.duration = option(args, "duration", 2 * kPeriod);
  options.rtol = option(args, "rtol", 1e-10);
  options.interval = option(args, "interval", 0.002);
  if (!(options.duration > 0) || !std::isfinite(options.duration))
    throw Error("rowing_stroke: duration must be positive (got " + number(options.duration) + " s)");
  if (!(options.rtol >= 1e-13 && options.rtol <= 1e-4))
    throw Error("rowing_stroke: rtol must be from 1e-13 to 1e-4 (got " + number(options.rtol) + ")");
  if (!(options.interval > 0 && options.interval <= 0.1))
    throw Error("rowing_stroke: interval must be in (0, 0.1] s (got " + number(options.interval) + ")");

  // The user curve's knots, in order.
  Knots knots;
  for (int k = 1; k <= kMaxKnots; ++k) {
    const std::string tk = knot_key('t', k), uk = knot_key('u', k);
    const bool has_t = args.options.count(tk), has_u = args.options.count(uk);
    if (has_t != has_u) throw Error("rowing_stroke: knot " + std::to_string(k) + " needs both " + tk + " and " + uk);
    if (!has_t) {
      for (int later = k + 1; later <= kMaxKnots; ++later)
        if (args.options.count(knot_key('t', later)))
          throw Error("rowing_stroke: knot " + knot_key('t', later) + " given without " + tk +
                      " (knots are t1, t2, ... in order)");
      break;
    }
    const double t = option(args, tk, 0), u = option(args, uk, 0);
    if (!std::isfinite(t) || !std::isfinite(u)) throw Error("rowing_stroke: knot " + tk + ", " + uk + " must be finite");
    if (!knots.t.empty() && !(t > knots.t.back()))
      throw Error("rowing_stroke: knot times must increase, but " + tk + " = " + number(t) + " s follows " +
                  number(knots.t.back()) + " s");
    knots.t.push_back(t), knots.u.push_back(u);
  }

  // The seed's ramp: given, or calibrated.
  const bool given = args.options.count("ramp_torque") || args.options.count("ramp_zero");
  if (given && !(args.options.count("ramp_torque") && args.options.count("ramp_zero")))
    throw Error("rowing_stroke: give both ramp_torque (N m) and ramp_zero (s), or neither (calibrated)");
  rowing::Ramp ramp{option(args, "ramp_torque", 10), option(args, "ramp_zero", 0.4)};
  if (!(ramp.zero > 0) || !std::isfinite(ramp.zero) || !std::isfinite(ramp.torque))
    throw Error("rowing_stroke: ramp_zero must be positive and ramp_torque finite");
  nlohmann::ordered_json calibration;
  if (!given) {
    const rowing::NewtonResult r = rowing::calibrate_ramp(rower, ramp, options);
    calibration = {{"guess", {{"T0_N_m", ramp.torque}, {"t_zero_s", ramp.zero}}},
                   {"conditions", "finish (knee turning) at 164 deg; knee back at the catch angle at t = 3 s"},
                   {"converged", r.converged},
                   {"iterations", r.iterations},
                   {"residual_norms", r.residual_norms}};
    if (!r.converged) throw Error("rowing_stroke: the ramp calibration did not converge: " + r.failure);
    ramp = {r.x[0], r.x[1]};
  }

  out.summary["model"] = model.name();
  out.summary["parameters"] = model.changed_parameters().empty() ? "defaults (Table III)" : model.changed_parameters();
  out.summary["start"] = {{"q1_deg", deg(rower.catch_q1)}, {"q1_rate_rad_per_s", 0.0}, {"knee_deg", deg(rower.catch_knee)}};
  out.summary["rtol"] = options.rtol;
  out.summary["events"] = "terminal: knee back at the catch angle (falling); knee at 180 deg (rising); time limit " +
                          number(options.duration) + " s";
  {
    const rowing::Stroke s = rowing::stroke_from_catch(rower, ramp, options);
    const std::string csv = out.path("ramp.csv");
    write_csv(rower, s, csv);
    nlohmann::ordered_json j = {{"curve", "T(t) = T0 (1 - t / t_zero)"},
                                {"T0_N_m", ramp.torque},
                                {"t_zero_s", ramp.zero},
                                {"calibrated", !given}};
    if (!given) j["calibration"] = calibration;
    j["stroke"] = stroke_json(rower, s);
    out.summary["ramp"] = j;
    plots(out, "ramp", "rowing_legs: the seed ramp T = " + number(ramp.torque) + " (1 - t/" + number(ramp.zero) +
                           ") N m", csv);
  }
  if (!knots.t.empty()) {
    const rowing::Stroke s = rowing::stroke_from_catch(rower, knots, options);
    const std::string csv = out.path("user.csv");
    write_csv(rower, s, csv);
    nlohmann::ordered_json j = {{"curve", "linear between knots, held beyond them"},
                                {"knots_s", knots.t},
                                {"knots_N_m", knots.u},
                                {"stroke", stroke_json(rower, s)}};
    out.summary["user"] = j;
    plots(out, "user", "rowing_legs: user knee torque curve", csv);
  } else {
    out.summary["user"] = "none given (--set t1=..,u1=..,t2=..,u2=..)";
  }
  out.summary["seed"] = {{"period_s", kPeriod},
                         {"finish_knee_deg", rowing::kFinishKneeDeg},
                         {"figure_10", "slider power largest at about 30% of the stroke"},
                         {"figure_9", "the slider has the most kinetic energy, the thigh the most potential"},
                         {"note", "the seed's figures came from its q.m without the division by M"}};
  out.summary["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
}

}  // namespace

BIODYN_REGISTER_STUDY(kRowingStroke, "rowing_stroke",
                      "seed 000 Figures 5, 7-10: one stroke from rest at the catch, knee angle, energies, slider power",
                      "rowing_legs",
                      "ramp_torque,ramp_zero: the ramp T0 (1 - t/t_zero) in N m and s (default: calibrated so the "
                      "finish is at 164 deg and the knee back at the catch at 3 s, from 10 and 0.4); "
                      "t1,u1,t2,u2,...: a user curve (s, N m; up to 16 knots, linear); duration=6: time limit (s); "
                      "rtol=1e-10; interval=0.002: s between samples",
                      run);

}  // namespace biodyn::studies
