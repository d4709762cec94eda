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
#include "biodyn/analysis/studies/rowing_stroke.hpp"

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

RowingStrokeResult compute_rowing_stroke(const rowing::Rower& rower, const RowingStrokeOptions& options) {
  RowingStrokeResult r;
  r.calibrated = !options.ramp;
  r.ramp = options.ramp.value_or(options.ramp_guess);
  if (r.calibrated) {
    r.calibration = rowing::calibrate_ramp(rower, options.ramp_guess, options.stroke);
    if (!r.calibration.converged)
      throw Error("rowing_stroke: the ramp calibration did not converge: " + r.calibration.failure);
    r.ramp = {r.calibration.x[0], r.calibration.x[1]};
  }
  r.ramp_stroke = rowing::stroke_from_catch(rower, r.ramp, options.stroke);
  if (!options.knots.t.empty()) r.user_stroke = rowing::stroke_from_catch(rower, options.knots, options.stroke);
  return r;
}

namespace {

using rowing::kPeriod;
using rowing::Rower;

constexpr int kMaxKnots = 16;

nlohmann::ordered_json slider_power_json(const rowing::Stroke& s) {
  double peak = -INFINITY, peak_time = 0, low = INFINITY, low_time = 0;
  for (const auto& p : s.samples) {
    if (p.slider_power > peak) peak = p.slider_power, peak_time = p.t;
    if (p.slider_power < low) low = p.slider_power, low_time = p.t;
  }
  return {{"max", peak}, {"max_time", peak_time}, {"max_fraction_of_stroke", peak_time / s.end_time},
          {"min", low}, {"min_time", low_time}};
}

nlohmann::ordered_json stroke_json(const Rower& rower, const rowing::Stroke& s) {
  const int ns = rower.num_segments;
  const auto& first = s.samples.front();
  const auto& last = s.samples.back();
  double max_work = 0;
  Eigen::VectorXd peak_energy = Eigen::VectorXd::Constant(first.energy.size(), -INFINITY);
  for (const auto& p : s.samples) {
    max_work = std::max({max_work, std::abs(p.work), std::abs(p.energy[2 * ns + 2] - first.energy[2 * ns + 2])});
    peak_energy = peak_energy.cwiseMax(p.energy);
  }
  const char* const bodies[] = {"shank", "thigh", "torso"};
  nlohmann::ordered_json per_body;
  for (int b = 0; b < ns; ++b)
    per_body[bodies[b]] = {{"kinetic_max", peak_energy[b]},     {"potential_max", peak_energy[ns + b]},
                           {"kinetic_start", first.energy[b]},  {"potential_start", first.energy[ns + b]},
                           {"kinetic_end", last.energy[b]},     {"potential_end", last.energy[ns + b]}};
  nlohmann::ordered_json j;
  j["end"] = s.end;
  j["end_time"] = s.end_time;
  j["end_state"] = {{"q1", s.q1_end}, {"q1_rate", s.q1d_end}, {"knee", last.knee}, {"slider_velocity", last.qd[2]}};
  j["finish_found"] = s.finish_found;
  if (s.finish_found) j["finish"] = {{"time", s.finish_time}, {"knee", s.finish_knee}};
  j["knee_max"] = s.knee_max;
  j["knee_max_time"] = s.knee_max_time;
  j["slider_power"] = slider_power_json(s);
  j["energy"] = {{"kinetic_start", first.energy[2 * ns]}, {"potential_start", first.energy[2 * ns + 1]},
                 {"total_start", first.energy[2 * ns + 2]}, {"kinetic_end", last.energy[2 * ns]},
                 {"potential_end", last.energy[2 * ns + 1]}, {"total_end", last.energy[2 * ns + 2]}};
  j["per_body"] = per_body;
  j["work"] = s.work;
  j["energy_change"] = s.energy_change;
  j["energy_balance"] = {{"max_abs_error", s.max_balance_error},
                         {"max_relative_error", max_work > 0 ? s.max_balance_error / max_work : 0.0},
                         {"relative_to", "the largest |work| or |E(t) - E(0)| along the stroke"}};
  j["max_constraint_residual"] = s.max_constraint_residual;
  j["steps"] = s.steps;
  j["rhs_evaluations"] = s.rhs_evaluations;
  return j;
}

// Columns of the stroke CSV (SI), in order; the plots address them by number.
const std::vector<std::string>& csv_header() {
  static const std::vector<std::string> h = {
      header_cell("t", "s"),          header_cell("q1", "rad"),           header_cell("q2", "rad"),
      header_cell("q3", "m"),         header_cell("q1_rate", "rad/s"),    header_cell("slider_velocity", "m/s"),
      header_cell("knee", "rad"),     header_cell("T_knee", "N m"),       header_cell("kinetic_shank", "J"),
      header_cell("kinetic_thigh", "J"), header_cell("kinetic_torso", "J"), header_cell("potential_shank", "J"),
      header_cell("potential_thigh", "J"), header_cell("potential_torso", "J"), header_cell("kinetic", "J"),
      header_cell("potential", "J"),  header_cell("total", "J"),          header_cell("work", "J"),
      header_cell("slider_force", "N"), header_cell("slider_power", "W"), header_cell("knee_power", "W")};
  return h;
}

void write_csv(const Rower& rower, const rowing::Stroke& s, const std::string& path) {
  const int ns = rower.num_segments;
  CsvWriter csv(path, csv_header());
  for (const auto& p : s.samples) {
    std::vector<double> row = {p.t, p.q[0], p.q[1], p.q[2], p.qd[0], p.qd[2], p.knee, p.torque};
    for (int k = 0; k < 2 * ns + 3; ++k) row.push_back(p.energy[k]);
    row.insert(row.end(), {p.work, p.slider_force, p.slider_power, p.knee_power});
    csv.row(row);
  }
  csv.close();
}

void plots(StudyOutput& out, const std::string& name, const std::string& title, const std::string& csv) {
  const std::string head = "set grid\nset datafile separator ','\nset xlabel 'time [s]'\nset key outside right\n";
  const std::string data = gnuplot_string(csv) + " skip 1 using 1:";
  auto in_deg = [&](int column) { return "($" + std::to_string(column) + "*180/pi)"; };
  std::ostringstream knee;
  knee << "set multiplot layout 2,1 title '" << title << "'\n" << head
       << "set ylabel 'knee angle [deg]'\nplot " << data << in_deg(7) << " with lines lw 2 title 'knee', "
       << rowing::kFinishKneeDeg << " with lines dt 2 lc rgb 'red' title '164 deg'\n"
       << "set ylabel 'T_knee [N m]'\nplot " << data << "8 with lines lw 2 title 'knee torque'\n"
       << "unset multiplot\n";
  render_plot(out.path(name + "_knee.png"), knee.str(), 1100, 800);
  std::ostringstream coords;
  coords << "set multiplot layout 2,1 title '" << title << "'\n" << head << "set ylabel 'angle [deg]'\nplot " << data
         << in_deg(2) << " with lines lw 2 title 'q1 (shank)', '' skip 1 using 1:" << in_deg(3)
         << " with lines lw 2 title 'q2 (thigh)'\nset ylabel 'q3 [m]'\nplot " << data
         << "4 with lines lw 2 title 'q3 (slider)'\nunset multiplot\n";
  render_plot(out.path(name + "_coordinates.png"), coords.str(), 1100, 800);
  std::ostringstream energy;
  energy << "set multiplot layout 2,1 title '" << title << ": energies'\n" << head << "set ylabel 'kinetic [J]'\nplot "
         << data << "9 with lines title 'shank', '' skip 1 using 1:10 with lines title 'thigh', "
         << "'' skip 1 using 1:11 with lines title 'torso', '' skip 1 using 1:15 with lines lw 2 title 'system'\n"
         << "set ylabel 'potential, total [J]'\nplot " << data
         << "12 with lines title 'V shank', '' skip 1 using 1:13 with lines title 'V thigh', "
         << "'' skip 1 using 1:14 with lines title 'V torso', '' skip 1 using 1:16 with lines lw 2 title 'V system', "
         << "'' skip 1 using 1:17 with lines lw 3 title 'total', '' skip 1 using 1:($17-$18) with lines dt 2 lw 2 "
         << "title 'total - work'\nunset multiplot\n";
  render_plot(out.path(name + "_energy.png"), energy.str(), 1100, 900);
  std::ostringstream power;
  power << "set title '" << title << ": power at the slider'\n" << head << "set ylabel 'power [W]'\nplot " << data
        << "20 with lines lw 2 title 'slider m3 q3\"\" q3\"', '' skip 1 using 1:21 with lines title 'knee torque'\n";
  render_plot(out.path(name + "_power.png"), power.str(), 1100, 600);
}

// "t3", "u3": the option names of knot k. (Appending, not "t" + to_string:
// GCC 12 warns falsely, -Wrestrict, on that operator+.)
std::string knot_key(char variable, int k) {
  std::string key(1, variable);
  key += std::to_string(k);
  return key;
}

// The user curve's knots t1,u1,t2,u2,... from the options, in order.
rowing::Knots read_knots(const StudyArgs& args) {
  rowing::Knots knots;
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
      throw Error("rowing_stroke: knot times must increase, but " + tk + " = " + rowing::number(t) + " s follows " +
                  rowing::number(knots.t.back()) + " s");
    knots.t.push_back(t), knots.u.push_back(u);
  }
  return knots;
}

RowingStrokeOptions read_options(const StudyArgs& args) {
  std::vector<std::string> keys = {"ramp_torque", "ramp_zero", "duration", "rtol", "interval"};
  for (int k = 1; k <= kMaxKnots; ++k) keys.push_back(knot_key('t', k)), keys.push_back(knot_key('u', k));
  allow_options(args, "rowing_stroke", keys);
  RowingStrokeOptions o;
  o.stroke.duration = option(args, "duration", 2 * kPeriod);
  o.stroke.rtol = option(args, "rtol", 1e-10);
  o.stroke.interval = option(args, "interval", 0.002);
  if (!(o.stroke.duration > 0) || !std::isfinite(o.stroke.duration))
    throw Error("rowing_stroke: duration must be positive (got " + rowing::number(o.stroke.duration) + " s)");
  if (!(o.stroke.rtol >= 1e-13 && o.stroke.rtol <= 1e-4))
    throw Error("rowing_stroke: rtol must be from 1e-13 to 1e-4 (got " + rowing::number(o.stroke.rtol) + ")");
  if (!(o.stroke.interval > 0 && o.stroke.interval <= 0.1))
    throw Error("rowing_stroke: interval must be in (0, 0.1] s (got " + rowing::number(o.stroke.interval) + ")");
  o.knots = read_knots(args);
  const bool given = args.options.count("ramp_torque") || args.options.count("ramp_zero");
  if (given && !(args.options.count("ramp_torque") && args.options.count("ramp_zero")))
    throw Error("rowing_stroke: give both ramp_torque (N m) and ramp_zero (s), or neither (calibrated)");
  const rowing::Ramp ramp{option(args, "ramp_torque", 10), option(args, "ramp_zero", 0.4)};
  if (!(ramp.zero > 0) || !std::isfinite(ramp.zero) || !std::isfinite(ramp.torque))
    throw Error("rowing_stroke: ramp_zero must be positive and ramp_torque finite");
  if (given) o.ramp = ramp;
  else o.ramp_guess = ramp;
  return o;
}

// Units of the summary's figures, by key (docs/outputs.md).
const std::map<std::string, std::string>& summary_units() {
  static const std::map<std::string, std::string> u = {
      {"T0", "N m"}, {"t_zero", "s"},
      {"residual_norms", "1"}, {"rtol", "1"}, {"end_time", "s"}, {"q1", "rad"}, {"q1_rate", "rad/s"},
      {"knee", "rad"}, {"slider_velocity", "m/s"}, {"time", "s"}, {"knee_max", "rad"}, {"knee_max_time", "s"},
      {"max", "W"}, {"max_time", "s"}, {"max_fraction_of_stroke", "1"}, {"min", "W"}, {"min_time", "s"},
      {"kinetic_start", "J"}, {"potential_start", "J"}, {"total_start", "J"}, {"kinetic_end", "J"},
      {"potential_end", "J"}, {"total_end", "J"}, {"kinetic_max", "J"}, {"potential_max", "J"}, {"work", "J"},
      {"energy_change", "J"}, {"max_abs_error", "J"}, {"max_relative_error", "1"},
      {"max_constraint_residual", "m"}, {"knot_times", "s"}, {"knot_torques", "N m"}, {"period", "s"},
      {"finish_knee", "rad"}, {"wall_time", "s"}, {"duration", "s"}, {"interval", "s"}};
  return u;
}

void report(const Rower& rower, const RowingStrokeOptions& options, const RowingStrokeResult& r, StudyOutput& out) {
  const Model& model = rower.model;
  out.summary["model"] = model.name();
  out.summary["changed_parameters"] = model.changed_parameters().empty() ? "defaults (Table III)" : model.changed_parameters();
  out.summary["start"] = {{"q1", rower.catch_q1}, {"q1_rate", 0.0}, {"knee", rower.catch_knee}};
  out.summary["options"] = {{"rtol", options.stroke.rtol}, {"duration", options.stroke.duration},
                            {"interval", options.stroke.interval}};
  out.summary["events"] = "terminal: knee back at the catch angle (falling); knee at 180 deg (rising); time limit " +
                          rowing::number(options.stroke.duration) + " s";
  {
    const std::string csv = out.path("ramp.csv");
    write_csv(rower, r.ramp_stroke, csv);
    nlohmann::ordered_json j = {{"curve", "T(t) = T0 (1 - t / t_zero)"},
                                {"T0", r.ramp.torque},
                                {"t_zero", r.ramp.zero},
                                {"calibrated", r.calibrated}};
    if (r.calibrated)
      j["calibration"] = {{"guess", {{"T0", options.ramp_guess.torque}, {"t_zero", options.ramp_guess.zero}}},
                          {"conditions", "finish (knee turning) at 164 deg; knee back at the catch angle at t = 3 s"},
                          {"converged", r.calibration.converged},
                          {"iterations", r.calibration.iterations},
                          {"residual_norms", r.calibration.residual_norms}};
    j["stroke"] = stroke_json(rower, r.ramp_stroke);
    out.summary["ramp"] = j;
    plots(out, "ramp", "rowing_legs: the seed ramp T = " + rowing::number(r.ramp.torque) + " (1 - t/" + rowing::number(r.ramp.zero) +
                           ") N m", csv);
  }
  if (r.user_stroke) {
    const std::string csv = out.path("user.csv");
    write_csv(rower, *r.user_stroke, csv);
    out.summary["user"] = {{"curve", "linear between knots, held beyond them"},
                           {"knot_times", options.knots.t},
                           {"knot_torques", options.knots.u},
                           {"stroke", stroke_json(rower, *r.user_stroke)}};
    plots(out, "user", "rowing_legs: user knee torque curve", csv);
  } else {
    out.summary["user"] = "none given (--set t1=..,u1=..,t2=..,u2=..)";
  }
  out.summary["seed"] = {{"period", kPeriod},
                         {"finish_knee", rowing::kFinishKneeDeg * kPi / 180},
                         {"figure_10", "slider power largest at about 30% of the stroke"},
                         {"figure_9", "the slider has the most kinetic energy, the thigh the most potential"},
                         {"note", "the seed's figures came from its q.m without the division by M"}};
  const auto& s = r.ramp_stroke;
  out.say("ramp T = " + rowing::number(r.ramp.torque) + " (1 - t/" + rowing::number(r.ramp.zero) + ") N m" +
          (r.calibrated ? " (calibrated)" : "") + ": stroke ends at " + s.end + " after " + rowing::number(s.end_time) +
          " s, finish " + (s.finish_found ? rowing::number(s.finish_time) + " s at knee " + rowing::number(deg(s.finish_knee)) + " deg"
                                          : std::string("not reached")));
  out.say("energy balance: largest |E(t) - E(0) - W(t)| " + rowing::number(s.max_balance_error) + " J");
}

void run(const StudyArgs& args, StudyOutput& out) {
  const RowingStrokeOptions options = read_options(args);
  const auto wall_start = std::chrono::steady_clock::now();
  const Model model = configured_model("rowing_legs", args);
  const Rower rower(model);
  out.progress(options.ramp ? "one stroke under the given ramp" : "calibrating the ramp (Newton on two strokes' conditions)", true);
  const RowingStrokeResult result = compute_rowing_stroke(rower, options);
  report(rower, options, result, out);
  out.summary["wall_time"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  out.summary["units"] = units_of(out.summary, summary_units());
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
