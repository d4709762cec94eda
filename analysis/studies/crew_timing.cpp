// Crew timing (seed 000, "Analyzing the Effect of Timing"): the power at the
// slider of one rower over a stroke, repeated every period P = 3 s, for k
// rowers each a phase offset d later than the one before,
//   S(t) = sum_{j=0}^{k-1} P1(t - j d)   (P1 periodic),
// and the peak and the RMS fluctuation of S about its mean against d. The
// seed proposes exactly this and never ran it (no torque curve was found).
//
// One rower's curve is the seed's single stroke (curve=0, the default:
// rowing_stroke's calibrated ramp, from rest at the catch, finish at 164 deg,
// back at the catch at 3 s, not at rest) or the periodic stroke that
// rowing_steady_state finds from its defaults (curve=1), sampled every P / N and averaged over the N cells between samples.
// Offsets are whole cells, so shifting is exact; the mean over a period and
// the RMS are sums over the cells (the test checks them against an
// independent integration). Peaks are those of the cell averages (below the
// sampled peak by O(dt^2)).
#include "biodyn/analysis/studies/crew_timing.hpp"

#include <algorithm>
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

std::vector<double> summed_power(const std::vector<double>& one, int k, int shift) {
  const int n = static_cast<int>(one.size());
  std::vector<double> s(n, 0.0);
  for (int j = 0; j < k; ++j) {
    const int d = static_cast<int>((static_cast<long>(j) * shift) % n);
    for (int i = 0; i < n; ++i) s[i] += one[(i - d + n) % n];
  }
  return s;
}

Fluctuation fluctuation(const std::vector<double>& s) {
  Fluctuation f{0, -INFINITY, INFINITY, 0};
  for (double v : s) f.mean += v, f.peak = std::max(f.peak, v), f.minimum = std::min(f.minimum, v);
  f.mean /= static_cast<double>(s.size());
  for (double v : s) f.rms += (v - f.mean) * (v - f.mean);
  f.rms = std::sqrt(f.rms / static_cast<double>(s.size()));
  return f;
}

namespace {

// One rower's period: the single stroke (curve 0) or the steady one (1),
// sampled at i dt; only the time limit P ends the run (the single stroke is
// back at the catch at about P, calibrated so).
void one_rower(const rowing::Rower& rower, const CrewTimingOptions& o, CrewTimingResult& r) {
  rowing::StrokeOptions options;
  options.interval = r.dt;
  options.duration = kPeriod;
  options.stop_at_catch = false;
  if (o.curve == 0) {
    r.ramp = o.ramp.value_or(o.ramp_guess);
    if (!o.ramp) {
      const rowing::ShootingResult c = rowing::calibrate_ramp(rower, o.ramp_guess, options);
      if (!c.converged) throw Error("crew_timing: the ramp calibration did not converge: " + c.failure);
      r.ramp = {c.x[0], c.x[1]};
    }
    r.stroke = rowing::stroke_from_catch(rower, r.ramp, options);
  } else {
    rowing::SteadySearch search;  // rowing_steady_state's defaults
    search.knee_max = rad(rowing::kFinishKneeDeg);
    search.knee_min = rower.catch_knee;
    const rowing::SteadyStroke steady = rowing::find_steady_stroke(rower, search);
    if (!steady.converged) throw Error("crew_timing: no steady stroke: " + steady.failure);
    r.torque = steady.torque;
    r.fixed_point = steady.fixed_point.newton.x;
    const CallbackInputs inputs = rowing::torque_inputs(rower, steady.torque);
    r.stroke = rowing::simulate_stroke(rower, inputs, r.fixed_point[0], r.fixed_point[1], options);
  }
  if (r.stroke.end != "time")
    throw Error("crew_timing: the stroke ended early (" + r.stroke.end + " at " + rowing::number(r.stroke.end_time) + " s)");
}

// The power averaged over each cell [i dt, (i + 1) dt): the trapezoid of its
// ends. The single stroke does not end at rest, so P jumps at the period;
// cells put the jump (and, with offsets in whole cells, every rower's jump)
// on a cell boundary, so sums over cells integrate each smooth piece to O(dt^2).
std::vector<double> cell_averages(const rowing::Stroke& stroke, int n, double dt) {
  std::vector<double> at;  // P(i dt), i = 0 .. n
  for (const auto& p : stroke.samples) {
    const long i = std::lround(p.t / dt);
    if (std::abs(p.t - i * dt) < 1e-9 && i == static_cast<long>(at.size()) && i <= n) at.push_back(p.slider_power);
  }
  if (static_cast<int>(at.size()) != n + 1)
    throw Error("crew_timing: expected " + std::to_string(n + 1) + " samples of the stroke, got " + std::to_string(at.size()));
  std::vector<double> one(n);
  for (int i = 0; i < n; ++i) one[i] = 0.5 * (at[i] + at[i + 1]);
  return one;
}

}  // namespace

CrewTimingResult compute_crew_timing(const rowing::Rower& rower, const CrewTimingOptions& o) {
  CrewTimingResult r;
  const int n = o.samples;
  r.dt = kPeriod / n;
  r.step = static_cast<int>(std::lround(o.offset_step / r.dt));
  one_rower(rower, o, r);
  r.one = cell_averages(r.stroke, n, r.dt);
  r.single = fluctuation(r.one);
  // Peak and RMS against the offset, for k = 2 .. max_rowers, offsets from 0
  // to P / k (beyond it the crew's pattern repeats shifted).
  for (int k = 2; k <= o.max_rowers; ++k) {
    CrewTimingResult::Crew crew{k, {}, 0, {0, 0, 0, INFINITY}, 0, INFINITY};
    for (int shift = 0; shift <= n / k; shift += r.step) {
      const Fluctuation f = fluctuation(summed_power(r.one, k, shift));
      if (shift == 0) crew.synchronised = f;
      const double d = shift * r.dt;
      r.table.push_back({k, d, f, f.rms / crew.synchronised.rms});
      if (f.rms < crew.smallest_rms.rms) crew.smallest_rms = f, crew.smallest_rms_offset = d;
      if (f.peak < crew.smallest_peak) crew.smallest_peak = f.peak, crew.smallest_peak_offset = d;
    }
    r.crews.push_back(crew);
  }
  return r;
}

namespace {

CrewTimingOptions read_options(const StudyArgs& args) {
  allow_options(args, "crew_timing", {"samples", "max_rowers", "offset_step", "ramp_torque", "ramp_zero", "curve"});
  const double samples = option(args, "samples", 3000);
  const double rowers = option(args, "max_rowers", 8);
  CrewTimingOptions o;
  o.offset_step = option(args, "offset_step", 0.01);
  if (!(samples >= 100 && samples <= 1e6) || samples != std::floor(samples))
    throw Error("crew_timing: samples must be a whole number from 100 to 1e6 (got " + rowing::number(samples) + ")");
  if (!(rowers >= 2 && rowers <= 16) || rowers != std::floor(rowers))
    throw Error("crew_timing: max_rowers must be a whole number from 2 to 16 (got " + rowing::number(rowers) + ")");
  o.samples = static_cast<int>(samples), o.max_rowers = static_cast<int>(rowers);
  const double dt = kPeriod / o.samples;
  const int step = static_cast<int>(std::lround(o.offset_step / dt));
  if (!(o.offset_step > 0) || step < 1 || std::abs(step * dt - o.offset_step) > 1e-9 * kPeriod)
    throw Error("crew_timing: offset_step must be a positive multiple of the sampling step " + rowing::number(dt) +
                " s (got " + rowing::number(o.offset_step) + ")");
  const double curve = option(args, "curve", 0);
  if (curve != 0 && curve != 1)
    throw Error("crew_timing: curve must be 0 (the single stroke of rowing_stroke) or 1 (the steady stroke of "
                "rowing_steady_state); got " + rowing::number(curve));
  o.curve = static_cast<int>(curve);
  const rowing::Ramp ramp{option(args, "ramp_torque", 10), option(args, "ramp_zero", 0.4)};
  const bool given = args.options.count("ramp_torque") || args.options.count("ramp_zero");
  if (given && o.curve == 1) throw Error("crew_timing: ramp_torque and ramp_zero are for curve=0");
  if (given && !(args.options.count("ramp_torque") && args.options.count("ramp_zero")))
    throw Error("crew_timing: give both ramp_torque (N m) and ramp_zero (s), or neither (calibrated)");
  if (given) o.ramp = ramp;
  else o.ramp_guess = ramp;
  return o;
}

nlohmann::ordered_json fluctuation_json(const Fluctuation& f) {
  return {{"peak", f.peak}, {"rms", f.rms}, {"mean", f.mean}};
}

nlohmann::ordered_json one_rower_json(const CrewTimingOptions& o, const CrewTimingResult& r) {
  nlohmann::ordered_json j;
  if (o.curve == 0) {
    j = {{"curve", "rowing_stroke's ramp T0 (1 - t / t_zero), from rest at the catch"},
         {"T0", r.ramp.torque}, {"t_zero", r.ramp.zero}, {"calibrated", !o.ramp}};
  } else {
    j = {{"curve", "rowing_steady_state's periodic stroke, from its fixed point"},
         {"a0", r.torque.a0}, {"a1", r.torque.a1}, {"b1", r.torque.b1},
         {"fixed_point_q1", r.fixed_point[0]}, {"fixed_point_q1_rate", r.fixed_point[1]}};
  }
  j["samples_per_period"] = o.samples;
  j["power_mean"] = r.single.mean;
  j["power_peak"] = r.single.peak;
  j["power_min"] = r.single.minimum;
  j["power_rms"] = r.single.rms;
  j["stroke_work"] = r.stroke.work;
  j["slider_kinetic_end"] = r.stroke.samples.back().energy[2];
  return j;
}

void write_tables(const CrewTimingOptions& o, const CrewTimingResult& r, const std::string& table_path,
                  const std::string& one_path) {
  CsvWriter table(table_path, {header_cell("rowers", "1"), header_cell("offset", "s"), header_cell("offset_fraction_of_period", "1"),
                               header_cell("mean", "W"), header_cell("peak", "W"), header_cell("min", "W"), header_cell("rms", "W"),
                               header_cell("rms_relative_to_synchronised", "1")});
  for (const auto& row : r.table)
    table.row({static_cast<double>(row.rowers), row.offset, row.offset / kPeriod, row.f.mean, row.f.peak,
               row.f.minimum, row.f.rms, row.rms_relative});
  table.close();
  CsvWriter csv(one_path, {header_cell("cell_start", "s"), header_cell("slider_power", "W"), header_cell("crew8_sync", "W"),
                           header_cell("crew8_offset_0p1s", "W"), header_cell("crew8_even", "W")});
  const int n = o.samples, k = std::min(8, o.max_rowers);
  const auto even = summed_power(r.one, k, n / k), sync = summed_power(r.one, k, 0);
  const auto tenth = summed_power(r.one, k, static_cast<int>(std::lround(0.1 / r.dt)));
  for (int i = 0; i < n; ++i) csv.row({i * r.dt, r.one[i], sync[i], tenth[i], even[i]});
  csv.close();
}

void plots(const CrewTimingOptions& o, const std::string& table_path, const std::string& one_path, StudyOutput& out) {
  std::ostringstream plot;
  plot << "set multiplot layout 2,1 title 'crew of k rowers, each offset by d: summed slider power'\nset grid\n"
       << "set datafile separator ','\nset key outside right\nset xlabel 'offset d / period'\n"
       << "set ylabel 'RMS fluctuation / synchronised'\nplot ";
  for (int k = 2; k <= o.max_rowers; ++k)
    plot << (k > 2 ? ", " : "") << gnuplot_string(table_path) << " skip 1 using ($1 == " << k << " ? $3 : NaN):8 with lines lw 2 title 'k = " << k << "'";
  plot << "\nset ylabel 'peak summed power [W]'\nplot ";
  for (int k = 2; k <= o.max_rowers; ++k)
    plot << (k > 2 ? ", " : "") << gnuplot_string(table_path) << " skip 1 using ($1 == " << k << " ? $3 : NaN):5 with lines lw 2 title 'k = " << k << "'";
  plot << "\nunset multiplot\n";
  render_plot(out.path("fluctuation.png"), plot.str(), 1100, 900);
  std::ostringstream curves;
  curves << "set title 'slider power: one rower and crews of " << std::min(8, o.max_rowers) << "'\nset grid\n"
         << "set datafile separator ','\nset key outside right\nset xlabel 'time [s]'\nset ylabel 'power [W]'\n"
         << "plot " << gnuplot_string(one_path) << " skip 1 using 1:2 with lines lw 2 title 'one rower', '' skip 1 using 1:3 with lines "
         << "title 'synchronised', '' skip 1 using 1:4 with lines title 'offset 0.1 s', '' skip 1 using 1:5 with lines "
         << "title 'evenly spread'\n";
  render_plot(out.path("curves.png"), curves.str(), 1100, 650);
}

void report(const Model& model, const CrewTimingOptions& o, const CrewTimingResult& r, StudyOutput& out) {
  const std::string table_path = out.path("fluctuation.csv"), one_path = out.path("one_rower.csv");
  write_tables(o, r, table_path, one_path);
  nlohmann::ordered_json crews = nlohmann::ordered_json::array();
  for (const auto& c : r.crews)
    crews.push_back({{"rowers", c.rowers},
                     {"synchronised", fluctuation_json(c.synchronised)},
                     {"smallest_rms", {{"offset", c.smallest_rms_offset}, {"rms", c.smallest_rms.rms}, {"peak", c.smallest_rms.peak}}},
                     {"smallest_peak", {{"offset", c.smallest_peak_offset}, {"peak", c.smallest_peak}}}});
  out.summary["model"] = model.name();
  out.summary["options"] = {{"samples", o.samples}, {"max_rowers", o.max_rowers}, {"offset_step", o.offset_step}, {"curve", o.curve}};
  out.summary["one_rower"] = one_rower_json(o, r);
  out.summary["offsets"] = "rower j starts j * offset later; offsets 0 to P/k in steps of " + rowing::number(r.step * r.dt) + " s";
  out.summary["crews"] = crews;
  out.summary["note"] = o.curve == 0 ? "the single stroke is not periodic (it ends at the catch moving), so its repeated "
                                       "power curve jumps at the period and has a positive mean"
                                     : "the steady stroke is periodic: its power curve is continuous and has zero mean";
  plots(o, table_path, one_path, out);
  const auto& last = r.crews.back();
  out.say("one rower: slider power peak " + rowing::number(r.single.peak) + " W, RMS " + rowing::number(r.single.rms) + " W");
  out.say("crew of " + std::to_string(last.rowers) + ": RMS " + rowing::number(last.synchronised.rms) + " W synchronised, " +
          rowing::number(last.smallest_rms.rms) + " W at the best offset " + rowing::number(last.smallest_rms_offset) + " s");
}

const std::map<std::string, std::string>& summary_units() {
  static const std::map<std::string, std::string> u = {
      {"offset_step", "s"}, {"T0", "N m"}, {"t_zero", "s"}, {"a0", "N m"}, {"a1", "N m"}, {"b1", "N m"},
      {"fixed_point_q1", "rad"}, {"fixed_point_q1_rate", "rad/s"}, {"power_mean", "W"}, {"power_peak", "W"},
      {"power_min", "W"}, {"power_rms", "W"}, {"stroke_work", "J"}, {"slider_kinetic_end", "J"}, {"peak", "W"},
      {"rms", "W"}, {"mean", "W"}, {"offset", "s"}, {"wall_time", "s"}};
  return u;
}

void run(const StudyArgs& args, StudyOutput& out) {
  const CrewTimingOptions options = read_options(args);
  const auto wall_start = std::chrono::steady_clock::now();
  const Model model = configured_model("rowing_legs", args);
  const rowing::Rower rower(model);
  out.progress(options.curve == 0 ? "one rower: the single stroke (ramp calibration)" : "one rower: the steady stroke", true);
  const CrewTimingResult result = compute_crew_timing(rower, options);
  report(model, options, result, out);
  out.summary["wall_time"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  out.summary["units"] = units_of(out.summary, summary_units());
}

}  // namespace

BIODYN_REGISTER_STUDY(kCrewTiming, "crew_timing",
                      "seed 000 \"Analyzing the Effect of Timing\": summed slider power of k rowers against the phase offset",
                      "rowing_legs",
                      "curve=0: one rower's stroke, 0 the single stroke (rowing_stroke), 1 the steady stroke "
                      "(rowing_steady_state); samples=3000: per 3 s period; max_rowers=8; offset_step=0.01: s; "
                      "ramp_torque,ramp_zero: the single stroke's ramp (default: calibrated as in rowing_stroke)",
                      run);

}  // namespace biodyn::studies
