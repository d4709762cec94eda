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
#include <algorithm>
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

struct Fluctuation {
  double mean, peak, minimum, rms;  // W; rms about the mean
};

// S for k rowers offset by `shift` samples each, over one period of N samples.
std::vector<double> summed(const std::vector<double>& one, int k, int shift) {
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

void run(const StudyArgs& args, StudyOutput& out) {
  allow_options(args, "crew_timing", {"samples", "max_rowers", "offset_step", "ramp_torque", "ramp_zero", "curve"});
  const auto wall_start = std::chrono::steady_clock::now();
  const double samples_option = option(args, "samples", 3000);
  const double rowers_option = option(args, "max_rowers", 8);
  const double offset_step = option(args, "offset_step", 0.01);
  if (!(samples_option >= 100 && samples_option <= 1e6) || samples_option != std::floor(samples_option))
    throw Error("crew_timing: samples must be a whole number from 100 to 1e6 (got " + number(samples_option) + ")");
  if (!(rowers_option >= 2 && rowers_option <= 16) || rowers_option != std::floor(rowers_option))
    throw Error("crew_timing: max_rowers must be a whole number from 2 to 16 (got " + number(rowers_option) + ")");
  const int n = static_cast<int>(samples_option), max_rowers = static_cast<int>(rowers_option);
  const double dt = kPeriod / n;
  const int step = static_cast<int>(std::lround(offset_step / dt));
  if (!(offset_step > 0) || step < 1 || std::abs(step * dt - offset_step) > 1e-9 * kPeriod)
    throw Error("crew_timing: offset_step must be a positive multiple of the sampling step " + number(dt) +
                " s (got " + number(offset_step) + ")");

  // One rower: the calibrated ramp stroke (or the ramp given).
  const Model model = configured_model("rowing_legs", args);
  const rowing::Rower rower(model);
  rowing::StrokeOptions options;
  options.interval = dt;
  options.duration = kPeriod;
  const double curve = option(args, "curve", 0);
  if (curve != 0 && curve != 1)
    throw Error("crew_timing: curve must be 0 (the single stroke of rowing_stroke) or 1 (the steady stroke of "
                "rowing_steady_state); got " + number(curve));
  rowing::Ramp ramp{option(args, "ramp_torque", 10), option(args, "ramp_zero", 0.4)};
  const bool given = args.options.count("ramp_torque") || args.options.count("ramp_zero");
  if (given && curve == 1) throw Error("crew_timing: ramp_torque and ramp_zero are for curve=0");
  if (given && !(args.options.count("ramp_torque") && args.options.count("ramp_zero")))
    throw Error("crew_timing: give both ramp_torque (N m) and ramp_zero (s), or neither (calibrated)");
  nlohmann::ordered_json one_json;
  rowing::Stroke stroke;
  // Samples at i dt, i <= n; only the time limit P ends the run (the single
  // stroke is back at the catch at about P, calibrated so).
  options.stop_at_catch = false;
  if (curve == 0) {
    if (!given) {
      const rowing::NewtonResult r = rowing::calibrate_ramp(rower, ramp, options);
      if (!r.converged) throw Error("crew_timing: the ramp calibration did not converge: " + r.failure);
      ramp = {r.x[0], r.x[1]};
    }
    stroke = rowing::stroke_from_catch(rower, ramp, options);
    one_json = {{"curve", "rowing_stroke's ramp T0 (1 - t / t_zero), from rest at the catch"},
                {"T0_N_m", ramp.torque},
                {"t_zero_s", ramp.zero},
                {"calibrated", !given}};
  } else {
    rowing::SteadySearch search;  // rowing_steady_state's defaults
    search.knee_max = rad(rowing::kFinishKneeDeg);
    search.knee_min = rower.catch_knee;
    const rowing::SteadyStroke steady = rowing::find_steady_stroke(rower, search);
    if (!steady.converged) throw Error("crew_timing: no steady stroke: " + steady.failure);
    const CallbackInputs inputs = rowing::torque_inputs(rower, steady.torque);
    const Eigen::Vector2d x = steady.fixed_point.newton.x;
    stroke = rowing::simulate_stroke(rower, inputs, x[0], x[1], options);
    one_json = {{"curve", "rowing_steady_state's periodic stroke, from its fixed point"},
                {"a0_N_m", steady.torque.a0},
                {"a1_N_m", steady.torque.a1},
                {"b1_N_m", steady.torque.b1},
                {"fixed_point_q1_deg", deg(x[0])},
                {"fixed_point_q1_rate_rad_per_s", x[1]}};
  }
  if (stroke.end != "time")
    throw Error("crew_timing: the stroke ended early (" + stroke.end + " at " + number(stroke.end_time) + " s)");
  std::vector<double> at;  // P(i dt), i = 0 .. n
  for (const auto& p : stroke.samples) {
    const long i = std::lround(p.t / dt);
    if (std::abs(p.t - i * dt) < 1e-9 && i == static_cast<long>(at.size()) && i <= n) at.push_back(p.slider_power);
  }
  if (static_cast<int>(at.size()) != n + 1)
    throw Error("crew_timing: expected " + std::to_string(n + 1) + " samples of the stroke, got " + std::to_string(at.size()));
  // Cell i covers [i dt, (i + 1) dt): the trapezoid average of its ends.
  // The stroke does not end at rest, so P jumps at the period; cells put the
  // jump (and, with offsets in whole cells, every rower's jump) on a cell
  // boundary, so sums over cells integrate each smooth piece to O(dt^2).
  std::vector<double> one(n);
  for (int i = 0; i < n; ++i) one[i] = 0.5 * (at[i] + at[i + 1]);
  const Fluctuation single = fluctuation(one);

  // Peak and RMS against the offset, for k = 2 .. max_rowers, offsets from 0
  // to P / k (beyond it the crew's pattern repeats shifted).
  const std::string table_path = out.path("fluctuation.csv");
  CsvWriter table(table_path, {"rowers", "offset_s", "offset_fraction_of_period", "mean_W", "peak_W", "min_W", "rms_W",
                               "rms_relative_to_synchronised"});
  nlohmann::ordered_json crews = nlohmann::ordered_json::array();
  for (int k = 2; k <= max_rowers; ++k) {
    const int last = n / k;
    Fluctuation best{0, 0, 0, INFINITY}, sync{};
    double best_offset = 0, best_peak = INFINITY, best_peak_offset = 0;
    for (int shift = 0; shift <= last; shift += step) {
      const Fluctuation f = fluctuation(summed(one, k, shift));
      if (shift == 0) sync = f;
      const double d = shift * dt;
      table.row({static_cast<double>(k), d, d / kPeriod, f.mean, f.peak, f.minimum, f.rms, f.rms / sync.rms});
      if (f.rms < best.rms) best = f, best_offset = d;
      if (f.peak < best_peak) best_peak = f.peak, best_peak_offset = d;
    }
    crews.push_back({{"rowers", k},
                     {"synchronised", {{"peak_W", sync.peak}, {"rms_W", sync.rms}, {"mean_W", sync.mean}}},
                     {"smallest_rms", {{"offset_s", best_offset}, {"rms_W", best.rms}, {"peak_W", best.peak}}},
                     {"smallest_peak", {{"offset_s", best_peak_offset}, {"peak_W", best_peak}}}});
  }
  table.close();
  const std::string one_path = out.path("one_rower.csv");
  {
    CsvWriter csv(one_path, {"cell_start_s", "slider_power_W", "crew8_sync_W", "crew8_offset_0p1s_W", "crew8_even_W"});
    const int k = std::min(8, max_rowers);
    const auto even = summed(one, k, n / k), sync = summed(one, k, 0);
    const int tenth = static_cast<int>(std::lround(0.1 / dt));
    const auto tenth_sum = summed(one, k, tenth);
    for (int i = 0; i < n; ++i) csv.row({i * dt, one[i], sync[i], tenth_sum[i], even[i]});
  }

  out.summary["model"] = model.name();
  one_json["samples_per_period"] = n;
  one_json["power_mean_W"] = single.mean;
  one_json["power_peak_W"] = single.peak;
  one_json["power_min_W"] = single.minimum;
  one_json["power_rms_W"] = single.rms;
  one_json["stroke_work_J"] = stroke.work;
  one_json["slider_kinetic_end_J"] = stroke.samples.back().energy[2];
  out.summary["one_rower"] = one_json;
  out.summary["offsets"] = "rower j starts j * offset later; offsets 0 to P/k in steps of " + number(step * dt) + " s";
  out.summary["crews"] = crews;
  out.summary["note"] = curve == 0 ? "the single stroke is not periodic (it ends at the catch moving), so its repeated "
                                     "power curve jumps at the period and has a positive mean"
                                   : "the steady stroke is periodic: its power curve is continuous and has zero mean";

  std::ostringstream plot;
  plot << "set multiplot layout 2,1 title 'crew of k rowers, each offset by d: summed slider power'\nset grid\n"
       << "set datafile separator ','\nset key outside right\nset xlabel 'offset d / period'\n"
       << "set ylabel 'RMS fluctuation / synchronised'\nplot ";
  for (int k = 2; k <= max_rowers; ++k)
    plot << (k > 2 ? ", " : "") << gnuplot_string(table_path) << " skip 1 using ($1 == " << k << " ? $3 : NaN):8 with lines lw 2 title 'k = " << k << "'";
  plot << "\nset ylabel 'peak summed power [W]'\nplot ";
  for (int k = 2; k <= max_rowers; ++k)
    plot << (k > 2 ? ", " : "") << gnuplot_string(table_path) << " skip 1 using ($1 == " << k << " ? $3 : NaN):5 with lines lw 2 title 'k = " << k << "'";
  plot << "\nunset multiplot\n";
  render_plot(out.path("fluctuation.png"), plot.str(), 1100, 900);
  std::ostringstream curves;
  curves << "set title 'slider power: one rower and crews of " << std::min(8, max_rowers) << "'\nset grid\n"
         << "set datafile separator ','\nset key outside right\nset xlabel 'time [s]'\nset ylabel 'power [W]'\n"
         << "plot " << gnuplot_string(one_path) << " skip 1 using 1:2 with lines lw 2 title 'one rower', '' skip 1 using 1:3 with lines "
         << "title 'synchronised', '' skip 1 using 1:4 with lines title 'offset 0.1 s', '' skip 1 using 1:5 with lines "
         << "title 'evenly spread'\n";
  render_plot(out.path("curves.png"), curves.str(), 1100, 650);
  out.summary["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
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
