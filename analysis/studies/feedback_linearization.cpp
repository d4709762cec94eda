// feedback_linearization: the seed's fixed-ankle feedback linearisation of
// bicycle_3dof (seed 001, sections 3.7, 3.7.2, 3.8 and 4.4). Both feet are
// held at one angle theta3 (rates and accelerations zero) while the crank
// accelerates from rest at K4c, so theta4(t) = theta4_0 + K4c t^2 / 2 and a
// revolution takes T = sqrt(4 pi / K4c). The motion is prescribed: at every
// time q_ind, qd_ind and v = qdd_ind = (0, 0, K4c) are known, and the inputs
// follow from qdd_ind = f + G u as the minimum-norm solution
// u = G^+ (v - f) (G is 3 x 6; G G^+ = I needs rank 3).
//
// compute_feedback_linearization does the work and returns plain results;
// report_feedback_linearization writes feedback_linearization_profiles.csv and _profiles.png (the six
// torques at theta3 = 30 deg, the seed's Figures 3.4, 3.5, 4.2, 4.3),
// feedback_linearization_effort.csv and _effort.png (the effort
// integral(u^T u dt) over one revolution against the fixed ankle angle for
// the upright, raised and recumbent seats: Figures 3.8, 3.10, 4.5).
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <boost/math/tools/minima.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "biodyn/analysis/studies/feedback_linearization.hpp"
#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/io.hpp"
#include "biodyn/analysis/cycling.hpp"
#include "biodyn/analysis/report.hpp"
#include "biodyn/analysis/study.hpp"

namespace biodyn::studies {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double centered(double a) { return std::remainder(a, 2 * kPi); }  // (-pi, pi]

// The error for an ankle angle at which a leg cannot reach the pedal: the
// first crank angle of the motion where that happens (0.1 deg steps).
void check_reach(const CyclistLegs& legs, double foot, const FeedbackMotion& motion) {
  if (legs.closes_whole_revolution(foot)) return;
  for (int k = 0; k <= 3600; ++k) {
    const double crank = motion.start + rad(0.1 * k);
    for (int side = 0; side < 2; ++side) {
      const double distance = legs.reach(side, foot, crank);
      if (legs.reaches(distance)) continue;
      throw Error("fixed ankle angle theta3 = " + format("%.2f", deg(foot)) + " deg: at crank angle theta4 = " +
                  format("%.2f", deg(wrap_positive(crank))) + " deg the " + (side ? "right" : "left") +
                  " leg cannot reach its pedal (hip to ankle " + format("%.4f", distance) + " m, legs " +
                  format("%.2f", legs.leg_length()) + " m); the loops must close over the whole revolution");
    }
  }
}

// The effort integral(u^T u dt) over one revolution (N^2 m^2 s) by Simpson's
// rule on `steps` equal intervals of time (the integrand is smooth in t, not
// in theta4, whose rate is zero at the start), and by Simpson's rule on every
// other node (twice the step; NaN unless steps is a multiple of 4), whose
// difference estimates the quadrature error. `visit` sees every node.
FeedbackEffort effort(const Model& model, const CyclistLegs& legs, Data& data, double foot, const FeedbackMotion& motion,
              const std::function<void(const FeedbackNode&)>& visit = nullptr) {
  check_reach(legs, foot, motion);
  const int crank_q = legs.crank();
  const double duration = motion.duration(), h = duration / motion.steps;
  const Eigen::Vector3d v(0, 0, motion.acceleration);  // qdd_ind wanted: feet still, crank at K4c
  double sum = 0, coarse_sum = 0;
  FeedbackNode node;
  for (int i = 0; i <= motion.steps; ++i) {
    node.time = i * h;
    node.crank = motion.start + 0.5 * motion.acceleration * node.time * node.time;
    node.crank_rate = motion.acceleration * node.time;
    try {
      // Branch continuity: Newton from the previous node (the crank moves at
      // most K4c T h per step, 0.9 deg with the default 800 steps).
      if (i == 0) {
        {
          const double x[3] = {foot, foot, node.crank};
          legs.close(model, data, x);
        }
      } else {
        data.q[crank_q] = node.crank;
        solve_positions(model, data);
      }
      data.qd.setZero();
      data.qd[crank_q] = node.crank_rate;
      solve_velocities(model, data);
      data.u.setZero();
      forward_dynamics(model, data);
      compute_g_matrix(model, data);
    } catch (const Error& e) {
      throw Error("fixed ankle angle theta3 = " + format("%.2f", deg(foot)) +
                  " deg: " + at_crank_angle(model, node.crank, e));
    }
    // Minimum-norm inputs u = G^T (G G^T)^-1 (v - f), the Moore-Penrose
    // solution of G u = v - f for a G of rank 3. The singular values of G
    // are the square roots of the eigenvalues of the 3 x 3 Gram matrix.
    const Eigen::Matrix<double, 3, 6> g = data.g_matrix;
    const Eigen::Matrix3d gram = g * g.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
    eigen.computeDirect(gram, Eigen::EigenvaluesOnly);
    node.sigma1 = std::sqrt(std::max(0.0, eigen.eigenvalues()[2]));
    node.sigma3 = std::sqrt(std::max(0.0, eigen.eigenvalues()[0]));
    if (!(node.sigma3 > 1e-6 * node.sigma1)) {
      throw Error("fixed ankle angle theta3 = " + format("%.2f", deg(foot)) +
                  " deg: at crank angle theta4 = " + format("%.2f", deg(wrap_positive(node.crank))) +
                  " deg the g-matrix has rank < 3 (sigma3 = " + format("%.3g", node.sigma3) +
                  "): feedback linearisation needs G G^+ = I");
    }
    const Eigen::Vector3d r = v - Eigen::Vector3d(data.drift);
    node.u = g.transpose() * gram.llt().solve(r);
    for (int side = 0; side < 2; ++side) node.phi[side] = wrap_positive(kPi - data.q[legs.calf(side)] + foot);
    const double weight = (i == 0 || i == motion.steps) ? 1 : (i % 2 ? 4 : 2);
    sum += weight * node.u.squaredNorm();
    if (i % 2 == 0) coarse_sum += ((i == 0 || i == motion.steps) ? 1 : (i % 4 ? 4 : 2)) * node.u.squaredNorm();
    if (visit) visit(node);
  }
  return {sum * h / 3, motion.steps % 4 ? kNaN : coarse_sum * 2 * h / 3};
}

// phi of both feet over a revolution with the feet at `foot`, from the closed
// form at 0.25 deg steps of the crank (over a revolution the right foot takes
// the left foot's configurations, so one leg suffices).
std::pair<double, double> phi_extremes(const CyclistLegs& legs, double foot) {
  double lo = 1e9, hi = -1e9;
  for (int k = 0; k < 1440; ++k) {
    const double phi = legs.phi(0, foot, rad(0.25 * k));
    lo = std::min(lo, phi), hi = std::max(hi, phi);
  }
  return {lo, hi};
}

bool inside(const CyclistLegs& legs, double foot, const FootRange& range) {
  if (!legs.closes_whole_revolution(foot)) return false;
  const auto [lo, hi] = phi_extremes(legs, foot);
  return range.holds(lo, hi);
}

// The edge between ankle angles a (where test holds) and b (where it does
// not), to 1e-9 rad.
double edge(const std::function<bool(double)>& test, double a, double b) {
  for (int it = 0; it < 60 && std::abs(b - a) > 1e-9; ++it) {
    const double m = 0.5 * (a + b);
    (test(m) ? a : b) = m;
  }
  return a;
}

// The intervals of a grid of ankle angles (deg) where `test` holds, with
// their ends refined by bisection; in deg.
std::vector<std::pair<double, double>> intervals(const std::function<bool(double)>& test, double step) {
  std::vector<std::pair<double, double>> found;
  const int n = static_cast<int>(std::round(360 / step));
  bool previous = test(rad(-180));
  double start = previous ? -180 : kNaN;
  for (int k = 1; k <= n; ++k) {
    const double a = -180 + (k - 1) * 360.0 / n, b = -180 + k * 360.0 / n;
    const bool now = test(rad(b));
    if (now && !previous) start = deg(edge(test, rad(b), rad(a)));
    if (!now && previous) found.push_back({start, deg(edge(test, rad(a), rad(b)))});
    previous = now;
  }
  if (previous) found.push_back({start, 180});
  // An interval through 180 deg is one interval, written with its start in
  // [-180, 180) and its end beyond 180.
  if (found.size() > 1 && found.front().first == -180 && found.back().second == 180) {
    found.back().second = found.front().second + 360;
    found.erase(found.begin());
  }
  return found;
}

// Whether the ankle angle `foot` (rad) lies in [a, b] (deg, b - a < 360, b
// possibly beyond 180).
bool contains(const std::pair<double, double>& interval, double foot) {
  const double f = deg(foot), shifted = f + 360 * std::ceil((interval.first - f) / 360);
  return shifted <= interval.second;
}

nlohmann::ordered_json intervals_json(const std::vector<std::pair<double, double>>& list) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (const auto& [a, b] : list) j.push_back({rad(a), rad(b)});  // deg in, rad out
  return j;
}


// The profile of one seat at the profile ankle angle: every node, the peaks,
// and the crank angles at which a foot leaves each range.
FeedbackProfile compute_profile(const FeedbackSeat& seat, const FeedbackLinearizationResult& r) {
  const FeedbackLinearizationOptions& o = r.options;
  const CyclistLegs legs(seat.model);
  Data data(seat.model);
  FeedbackProfile p;
  if (!seat.profile && !legs.closes_whole_revolution(o.profile_foot)) {
    try {
      check_reach(legs, o.profile_foot, o.motion);
    } catch (const Error& e) {
      p.skipped = e.what();  // the seed shows no profile for this seat
    }
    if (p.skipped.empty()) p.skipped = "the loops do not close over a revolution";
    return p;
  }
  double largest_u_squared = 0;
  // The profiles are the seed's figures: an ankle angle at which a profile
  // seat's loops cannot close is the user's error.
  try {
    p.effort = effort(seat.model, legs, data, o.profile_foot, o.motion, [&](const FeedbackNode& n) {
      p.nodes.push_back(n);
      p.peak = p.peak.cwiseMax(n.u.cwiseAbs());
      if (n.u.squaredNorm() > largest_u_squared) largest_u_squared = n.u.squaredNorm(), p.crank_of_largest_u_squared = n.crank;
      if (n.sigma3 < p.smallest_sigma3) p.smallest_sigma3 = n.sigma3, p.crank_of_smallest_sigma3 = n.crank;
      for (size_t q = 0; q < r.ranges.size() && q < 2; ++q) {
        if (r.ranges[q].holds(std::min(n.phi[0], n.phi[1]), std::max(n.phi[0], n.phi[1]))) continue;
        auto& out = p.outside[q];
        if (!out.empty() && deg(n.crank) - out.back().second < 2.5)
          out.back().second = deg(n.crank);
        else
          out.push_back({deg(n.crank), deg(n.crank)});
      }
    });
  } catch (const Error& e) {
    throw Error("study feedback_linearization, " + seat.label + ": " + e.what());
  }
  return p;
}

// The least effort within one grid step of `foot`, inside `interval` (deg),
// by Brent's minimiser (Boost.Math) to 2^-30 relative: far below the 0.01 deg
// the tables print.
double refine(const std::function<double(double)>& cost, double foot, const std::pair<double, double>& interval,
              double step) {
  const double lo = rad(interval.first), hi = rad(interval.second);
  const double f = foot + 2 * kPi * std::ceil((lo - foot) / (2 * kPi));  // the same angle, in [lo, lo + 2 pi)
  std::uintmax_t iterations = 200;
  return boost::math::tools::brent_find_minima(cost, std::max(lo + 1e-9, f - rad(step)),
                                               std::min(hi - 1e-9, f + rad(step)), 30, iterations)
      .first;
}

// The least effort among the ankle angles inside `allowed`: the grid's, the
// intervals' ends (they lie between grid angles), then refined.
std::optional<FeedbackOptimum> range_optimum(const std::function<double(double)>& cost,
                                             const std::vector<std::pair<double, double>>& allowed,
                                             const std::vector<FeedbackEffortRow>& rows, double step) {
  double best = std::numeric_limits<double>::infinity(), best_foot = kNaN;
  std::pair<double, double> where{};
  for (const auto& interval : allowed) {
    for (const FeedbackEffortRow& row : rows)
      if (row.closes && contains(interval, row.foot) && row.effort.value < best)
        best = row.effort.value, best_foot = row.foot, where = interval;
    for (double end : {interval.first, interval.second})
      if (const double value = cost(rad(end)); value < best) best = value, best_foot = rad(end), where = interval;
  }
  if (!std::isfinite(best)) return std::nullopt;
  // Keep the refined angle unless a candidate (an end of the interval) is better.
  const double refined = refine(cost, best_foot, where, step), refined_value = cost(refined);
  if (refined_value < best) best = refined_value, best_foot = refined;
  return FeedbackOptimum{centered(best_foot), best};
}

// The effort over a grid of ankle angles (deg steps `step`) where the loops
// close over the whole revolution, its minimum refined by Brent's method,
// and for each foot range the ankle angles that keep both feet inside it and
// the least effort among them.
FeedbackSweep sweep_seat(const FeedbackSeat& seat, const FeedbackMotion& motion, double step,
                         const std::vector<FootRange>& ranges, Progress* progress) {
  const CyclistLegs legs(seat.model);
  Data data(seat.model);
  FeedbackSweep sweep;
  const auto closes = [&](double foot) { return legs.closes_whole_revolution(foot); };
  sweep.closing = intervals(closes, step);
  const auto cost = [&](double foot) { return effort(seat.model, legs, data, foot, motion).value; };
  const int n = static_cast<int>(std::round(360 / step));
  double best = std::numeric_limits<double>::infinity(), best_foot = kNaN;
  for (int i = 0; i < n; ++i) {
    FeedbackEffortRow row{rad(-180 + i * 360.0 / n), false, {}};
    if (progress)
      (*progress)("effort of the " + seat.name + " seat, ankle angle " + format("%g", deg(row.foot)) + " deg (" +
                  std::to_string(i + 1) + "/" + std::to_string(n) + ")" +
                  (std::isfinite(best) ? ", least so far " + format("%.2f", best) + " at " +
                                             format("%.2f", deg(best_foot)) + " deg"
                                       : ""));
    row.closes = closes(row.foot);
    if (row.closes) {
      row.smallest_sigma3 = 1e9;
      row.effort = effort(seat.model, legs, data, row.foot, motion, [&](const FeedbackNode& node) {
        row.smallest_sigma3 = std::min(row.smallest_sigma3, node.sigma3);
        row.largest_abs_u = std::max(row.largest_abs_u, node.u.cwiseAbs().maxCoeff());
      });
      std::tie(row.phi_min, row.phi_max) = phi_extremes(legs, row.foot);
      for (size_t q = 0; q < ranges.size() && q < 2; ++q) row.inside[q] = ranges[q].holds(row.phi_min, row.phi_max);
      if (row.effort.value < best) best = row.effort.value, best_foot = row.foot;
    }
    sweep.rows.push_back(row);
  }
  if (!std::isfinite(best)) return sweep;
  for (const auto& interval : sweep.closing) {
    if (!contains(interval, best_foot)) continue;
    const double refined = refine(cost, best_foot, interval, step), refined_value = cost(refined);
    if (refined_value < best) best = refined_value, best_foot = refined;
  }
  sweep.optimum = FeedbackOptimum{centered(best_foot), best};
  std::tie(sweep.phi_min, sweep.phi_max) = phi_extremes(legs, best_foot);
  if (closes(rad(seat.seed_optimum_deg))) sweep.effort_at_seed_optimum = cost(rad(seat.seed_optimum_deg));
  for (const FootRange& range : ranges) {
    FeedbackSweep::InRange in;
    in.allowed = intervals([&](double foot) { return inside(legs, foot, range); }, step);
    in.optimum = range_optimum(cost, in.allowed, sweep.rows, step);
    sweep.in_range.push_back(std::move(in));
  }
  return sweep;
}

}  // namespace

FeedbackLinearizationOptions feedback_linearization_options(const StudyArgs& args) {
  allow_options(args, "feedback_linearization", {"K4c", "theta4_0", "theta3", "steps", "ankle_step", "sweep"});
  FeedbackLinearizationOptions o;
  o.motion = {option(args, "K4c", 10), rad(option(args, "theta4_0", 0)), static_cast<int>(option(args, "steps", 800))};
  o.profile_foot = rad(option(args, "theta3", 30));
  o.ankle_step = option(args, "ankle_step", 1);
  o.sweep = option(args, "sweep", 1) != 0;
  if (!(o.motion.acceleration > 0))
    throw Error("study feedback_linearization: K4c must be > 0 rad/s^2 (the crank accelerates from rest), got " +
                format("%g", o.motion.acceleration));
  if (o.motion.steps < 4 || o.motion.steps % 4)
    throw Error(
        "study feedback_linearization: steps must be a multiple of 4 (Simpson's rule, also on every other node)");
  if (!(o.ankle_step > 0 && o.ankle_step <= 90))
    throw Error("study feedback_linearization: ankle_step must be in (0, 90] deg");
  return o;
}

FeedbackLinearizationResult compute_feedback_linearization(const Model& base,
                                                           const FeedbackLinearizationOptions& options,
                                                           Progress* progress) {
  FeedbackLinearizationResult r;
  r.options = options;
  // The user's preset and parameters apply to every seat; raised then sets
  // d = 0.8 m and recumbent xi = 20 deg.
  r.seats = {{"upright", "", base, 10, true},
             {"raised", "", base.with_preset("raised"), 60, false},
             {"recumbent", "", base.with_preset("recumbent"), 45, true}};
  for (FeedbackSeat& seat : r.seats) {
    const auto p = [&](const char* name) { return seat.model.parameters()[seat.model.parameter_index(name)]; };
    seat.label = seat.name + " (d = " + format("%g", p("d")) + " m, xi = " + format("%g", deg(p("xi"))) + " deg)";
  }
  r.ranges = foot_ranges(base);
  for (const FeedbackSeat& seat : r.seats) r.profiles.push_back(compute_profile(seat, r));
  if (!options.sweep) return r;
  // The optimum again with the crank starting a quarter turn later (the seed
  // does not state theta4_0; a half turn only swaps the legs and changes
  // nothing), on half the grid and half the steps.
  FeedbackMotion shifted = options.motion;
  shifted.start += kPi / 2;
  shifted.steps = std::max(4, options.motion.steps / 2 - (options.motion.steps / 2) % 2);
  for (const FeedbackSeat& seat : r.seats) {
    FeedbackSweep sweep = sweep_seat(seat, options.motion, options.ankle_step, r.ranges, progress);
    sweep.shifted_start = shifted.start;
    sweep.shifted_optimum = sweep_seat(seat, shifted, 2 * options.ankle_step, {}, progress).optimum;
    r.sweeps.push_back(std::move(sweep));
  }
  return r;
}

namespace {

// The summary's first keys: the model, the options and the motion.
void summary_head(const FeedbackLinearizationResult& r, StudyOutput& out) {
  const FeedbackLinearizationOptions& o = r.options;
  out.summary["model"] = "bicycle_3dof";
  out.summary["options"] = {{"K4c", o.motion.acceleration}, {"theta4_0", o.motion.start}, {"theta3", o.profile_foot},
                            {"steps", o.motion.steps}, {"ankle_step", rad(o.ankle_step)}, {"sweep", o.sweep ? 1 : 0}};
  out.summary["K4c"] = o.motion.acceleration;
  out.summary["theta4_0"] = o.motion.start;
  out.summary["revolution_time"] = o.motion.duration();
  out.summary["simpson_steps"] = o.motion.steps;
  out.summary["input_law"] = "u = G^+ (v - f), v = (0, 0, K4c), G^+ the Moore-Penrose pseudo-inverse (minimum norm u)";
  for (const FootRange& range : r.ranges) out.summary["foot_ranges"][range.name] = {range.gamma1, range.gamma2};
}

// (a) The torque profiles at the profile ankle angle: the table and the summary.
void report_profiles(const FeedbackLinearizationResult& r, const std::string& path, StudyOutput& out) {
  CsvWriter csv(path, {"seat [1]", "t [s]", "theta4 [rad]", "theta4_rate [rad/s]", "u_al [N m]", "u_ar [N m]",
                       "u_hl [N m]", "u_hr [N m]", "u_kl [N m]", "u_kr [N m]", "u_squared [N^2 m^2]",
                       "sigma3 [rad/(N m s^2)]", "phi_l [rad]", "phi_r [rad]"});
  for (size_t k = 0; k < r.seats.size(); ++k) {
    const FeedbackProfile& p = r.profiles[k];
    auto& jp = out.summary["profile"][r.seats[k].name];
    jp["theta3"] = r.options.profile_foot;
    if (!p.skipped.empty()) {
      jp["skipped"] = p.skipped;
      continue;
    }
    for (const FeedbackNode& n : p.nodes)
      csv.row({static_cast<double>(k), n.time, n.crank, n.crank_rate, n.u[0], n.u[1], n.u[2], n.u[3], n.u[4], n.u[5],
               n.u.squaredNorm(), n.sigma3, n.phi[0], n.phi[1]});
    jp["effort"] = p.effort.value;
    jp["effort_relative_change_double_step"] = p.effort.relative_change();
    for (int j = 0; j < 6; ++j) jp["peak_abs_torque"][r.seats[k].model.info().inputs[j].name] = p.peak[j];
    jp["crank_angle_of_largest_u_squared"] = p.crank_of_largest_u_squared;
    jp["smallest_sigma3"] = p.smallest_sigma3;
    jp["crank_angle_of_smallest_sigma3"] = p.crank_of_smallest_sigma3;
    for (size_t q = 0; q < r.ranges.size() && q < 2; ++q)
      jp["crank_angles_with_a_foot_outside_range"][r.ranges[q].name] = intervals_json(p.outside[q]);
  }
}

nlohmann::ordered_json optimum_json(const FeedbackOptimum& o) { return {{"theta3", o.theta3}, {"effort", o.effort}}; }

// (b) The effort against the fixed ankle angle: the table (a row of empty
// cells breaks the plotted line where the loops cannot close) and the summary.
void report_effort(const FeedbackLinearizationResult& r, const std::string& path, StudyOutput& out) {
  CsvWriter csv(path, {"seat [1]", "theta3 [rad]", "effort [N^2 m^2 s]", "effort_relative_change_double_step [1]",
                       "smallest_sigma3 [rad/(N m s^2)]", "largest_abs_u [N m]", "phi_min [rad]", "phi_max [rad]",
                       "inside_physiological [1]", "inside_seed_compatible [1]"});
  for (size_t k = 0; k < r.seats.size(); ++k) {
    const FeedbackSeat& seat = r.seats[k];
    const FeedbackSweep& s = r.sweeps[k];
    for (const FeedbackEffortRow& row : s.rows) {
      const double index = static_cast<double>(k);
      if (!row.closes)
        csv.row_with_gaps({index, row.foot, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN});
      else
        csv.row({index, row.foot, row.effort.value, row.effort.relative_change(), row.smallest_sigma3,
                 row.largest_abs_u, row.phi_min, row.phi_max, static_cast<double>(row.inside[0]),
                 static_cast<double>(row.inside[1])});
    }
    auto& js = out.summary["effort"][seat.name];
    js["changed_parameters"] = seat.model.changed_parameters();
    js["ankle_angles_where_the_loops_close"] = intervals_json(s.closing);
    if (!s.optimum) {
      js["optimum"] = "the loops do not close over a revolution at any fixed ankle angle";
    } else {
      auto& jo = js["optimum"];
      jo = optimum_json(*s.optimum);
      jo["phi_over_revolution"] = {s.phi_min, s.phi_max};
      for (const FootRange& range : r.ranges) jo["inside"][range.name] = range.holds(s.phi_min, s.phi_max);
      js["seed_optimum_theta3"] = rad(seat.seed_optimum_deg);
      if (s.effort_at_seed_optimum)
        js["effort_at_seed_optimum"] = *s.effort_at_seed_optimum;
      else
        js["effort_at_seed_optimum"] = "the loops do not close over a revolution";
      for (size_t q = 0; q < r.ranges.size(); ++q) {
        auto& jr = js["inside_range"][r.ranges[q].name];
        jr["ankle_angles"] = intervals_json(s.in_range[q].allowed);
        if (s.in_range[q].optimum)
          jr["optimum"] = optimum_json(*s.in_range[q].optimum);
        else
          jr["optimum"] = "no fixed ankle angle keeps both feet inside the range over a revolution";
      }
    }
    auto& shifted = js["optimum_with_theta4_0_a_quarter_turn_later"];
    shifted["theta4_0"] = s.shifted_start;
    if (s.shifted_optimum)
      shifted.update(optimum_json(*s.shifted_optimum));
    else
      shifted["optimum"] = "the loops do not close over a revolution at any fixed ankle angle";
  }
}

void plots(const FeedbackLinearizationResult& r, const std::string& profiles_csv, const std::string& effort_csv, StudyOutput& out) {
  const FeedbackMotion& motion = r.options.motion;
  const double profile_foot = r.options.profile_foot;
  const bool sweep = r.options.sweep;
  const std::vector<FeedbackSeat>& seats = r.seats;
  // Plots. Profiles: left limb (u_al, u_hl, u_kl) and right limb for the
  // seats the seed shows.
  {
    std::ostringstream gp;
    gp << "set datafile separator ','\nset multiplot layout 2,2\nset grid\nset key outside right\nd(x) = x * 180 / pi\n"
       << "set xlabel 'crank angle theta4 [deg] (TDC of the left pedal 90, of the right 270)'\nset ylabel 'torque [N "
          "m]'\n"
       << "set xtics 45\nset xrange [" << deg(motion.start) << ":" << deg(motion.start) + 360 << "]\n";
    for (size_t k = 0; k < seats.size(); ++k) {
      if (!seats[k].profile) continue;
      for (int side = 0; side < 2; ++side) {
        const int a = 5 + side, hcol = 7 + side, kcol = 9 + side;
        gp << "set title '" << seats[k].name << ", " << (side ? "right" : "left") << " limb, ankles fixed at "
           << format("%g", deg(profile_foot)) << " deg, K4c = " << format("%g", motion.acceleration) << " rad/s^2'\n"
           << "plot " << gnuplot_string(profiles_csv) << " skip 1 using ($1==" << k << " ? d($3) : NaN):" << a
           << " with lines lw 2 title 'ankle', \\\n"
           << "     " << gnuplot_string(profiles_csv) << " skip 1 using ($1==" << k << " ? d($3) : NaN):" << hcol
           << " with lines lw 2 title 'hip', \\\n"
           << "     " << gnuplot_string(profiles_csv) << " skip 1 using ($1==" << k << " ? d($3) : NaN):" << kcol
           << " with lines lw 2 title 'knee'\n";
      }
    }
    gp << "unset multiplot\n";
    render_plot(out.path("profiles.png"), gp.str(), 1400, 1000);
  }
  if (sweep) {
    std::ostringstream gp;
    // Ankle angles below -90 deg are drawn +360 deg, so that every seat's
    // interval of closing loops is one piece.
    gp << "set datafile separator ','\nset grid\nset key below\nwrap(a) = a < -90 ? a + 360 : a\nd(x) = x * 180 / pi\n"
       << "set xlabel 'fixed ankle angle theta3 [deg]'\nset ylabel 'effort integral(u^T u dt) over a revolution [N^2 "
          "m^2 s]'\n"
       << "set title 'feedback linearisation, K4c = " << format("%g", motion.acceleration)
       << " rad/s^2, theta4_0 = " << format("%g", deg(motion.start))
       << " deg; dots: both feet in 70..140 deg; dashed: seed optima; "
       << "circles: our optima'\nset xrange [-90:270]\nset xtics 30\nset yrange [0:*]\n";
    const char* colours[] = {"#1f77b4", "#2ca02c", "#d62728"};
    for (size_t k = 0; k < seats.size(); ++k) {
      gp << "set arrow from " << seats[k].seed_optimum_deg << ", graph 0 to " << seats[k].seed_optimum_deg
         << ", graph 1 nohead dt 2 lc rgb '" << colours[k] << "'\n";
      const auto& optimum = out.summary["effort"][seats[k].name]["optimum"];
      if (optimum.is_object()) {
        const double x = deg(optimum["theta3"].get<double>());
        gp << "set label at " << (x < -90 ? x + 360 : x) << ", " << optimum["effort"].get<double>()
           << " '' point pt 6 ps 2.5 lw 2 lc rgb '" << colours[k] << "'\n";
      }
    }
    gp << "plot ";
    for (size_t k = 0; k < seats.size(); ++k) {
      gp << (k ? ", \\\n     " : "") << gnuplot_string(effort_csv) << " skip 1 using ($1==" << k
         << " ? wrap(d($2)) : NaN):3 with lines lw 2 lc rgb '" << colours[k] << "' title '" << seats[k].label
         << "', \\\n     " << gnuplot_string(effort_csv) << " skip 1 using ($1==" << k
         << " && $9==1 ? wrap(d($2)) : NaN):3 with points pt 7 ps 0.4 lc rgb '" << colours[k] << "' notitle";
    }
    gp << "\n";
    render_plot(out.path("effort.png"), gp.str(), 1200, 750);
  }
}

// The units of the summary's numbers, the seed's statements, and the text
// summary.
void finish_summary(const FeedbackLinearizationResult& r, StudyOutput& out) {
  const double profile_foot = r.options.profile_foot;
  const bool sweep = r.options.sweep;
  const std::vector<FeedbackSeat>& seats = r.seats;
  const std::vector<FootRange>& ranges = r.ranges;
  nlohmann::ordered_json units = {{"options.K4c", "rad/s^2"}, {"options.theta4_0", "rad"}, {"options.theta3", "rad"},
                                  {"options.ankle_step", "rad"}, {"K4c", "rad/s^2"}, {"theta4_0", "rad"},
                                  {"revolution_time", "s"}, {"foot_ranges", "rad"}, {"seed.revolution_time", "s"},
                                  {"seed.optimum_theta3", "rad"}, {"seed.optimum_theta3.*", "rad"},
                                  {"foot_ranges.*", "rad"}};
  for (const FeedbackSeat& seat : seats) {
    const std::string p = "profile." + seat.name + ".", e = "effort." + seat.name + ".";
    for (const char* key : {"theta3", "crank_angle_of_largest_u_squared", "crank_angle_of_smallest_sigma3",
                            "crank_angles_with_a_foot_outside_range"})
      units[p + key] = "rad";
    units[p + "effort"] = "N^2 m^2 s";
    units[p + "effort_relative_change_double_step"] = "1";
    units[p + "peak_abs_torque"] = units[p + "peak_abs_torque.*"] = "N m";
    units[p + "crank_angles_with_a_foot_outside_range.*"] = "rad";
    units[p + "smallest_sigma3"] = "rad/(N m s^2)";
    for (const char* key : {"ankle_angles_where_the_loops_close", "optimum.theta3", "optimum.phi_over_revolution",
                            "seed_optimum_theta3",
                            "optimum_with_theta4_0_a_quarter_turn_later.theta4_0",
                            "optimum_with_theta4_0_a_quarter_turn_later.theta3"})
      units[e + key] = "rad";
    for (const char* key : {"optimum.effort", "effort_at_seed_optimum", "optimum_with_theta4_0_a_quarter_turn_later.effort"})
      units[e + key] = "N^2 m^2 s";
    for (const FootRange& r : ranges) {
      const std::string in = e + "inside_range." + r.name + ".";
      units[in + "ankle_angles"] = units[in + "optimum.theta3"] = "rad";
      units[in + "optimum.effort"] = "N^2 m^2 s";
    }
  }
  out.summary["units"] = units;
  out.summary["seed"] = {{"revolution_time", 1.2},
                         {"optimum_theta3", {{"upright", rad(10)}, {"raised", rad(60)}, {"recumbent", rad(45)}}},
                         {"profiles",
                          "larger torque at the top of the cycle (TDC) than at the bottom (upright, "
                          "Figures 3.4, 3.5); recumbent: larger near theta4 ~ 0 and ~ 180 deg (Figures "
                          "4.2, 4.3)"}};
  for (const FeedbackSeat& seat : seats) {
    const auto& profile = out.summary["profile"][seat.name];
    std::string line = seat.name + ": effort " +
                       (profile.contains("effort") ? format("%.2f", profile["effort"].get<double>()) + " N^2 m^2 s" : "not computed") +
                       " at theta3 = " + format("%g", deg(profile_foot)) + " deg";
    if (sweep && out.summary["effort"][seat.name]["optimum"].is_object()) {
      const auto& optimum = out.summary["effort"][seat.name]["optimum"];
      line += "; least " + format("%.2f", optimum["effort"].get<double>()) + " at theta3 = " +
              format("%.2f", deg(optimum["theta3"].get<double>())) + " deg (seed: " + format("%g", seat.seed_optimum_deg) + " deg)";
    }
    out.say(line);
  }
}

}  // namespace

void report_feedback_linearization(const FeedbackLinearizationResult& result, StudyOutput& out) {
  summary_head(result, out);
  const std::string profiles_csv = out.path("profiles.csv");
  report_profiles(result, profiles_csv, out);
  const std::string effort_csv = result.options.sweep ? out.path("effort.csv") : std::string();
  if (result.options.sweep) report_effort(result, effort_csv, out);
  plots(result, profiles_csv, effort_csv, out);
  finish_summary(result, out);
}

namespace {

void run(const StudyArgs& args, StudyOutput& out) {
  const FeedbackLinearizationOptions options = feedback_linearization_options(args);
  report_feedback_linearization(
      compute_feedback_linearization(configured_model("bicycle_3dof", args), options, &out.progress), out);
}

}  // namespace

BIODYN_REGISTER_STUDY(
    kFeedbackLinearization, "feedback_linearization",
    "fixed-ankle feedback linearisation: torque profiles and effort vs ankle angle (seed 001, 3.7, 3.8, 4.4)",
    "bicycle_3dof",
    "K4c=10: crank acceleration, rad/s^2; theta4_0=0: start crank angle, deg; theta3=30: ankle angle of "
    "the profiles, deg; steps=800: Simpson intervals (multiple of 4); ankle_step=1: effort grid, deg; sweep=1: 0 skips "
    "the effort sweep",
    run, "theta4_0,theta3,ankle_step");

}  // namespace biodyn::studies
