// feedback_linearization: the seed's fixed-ankle feedback linearisation of
// bicycle_3dof (seed 001, sections 3.7, 3.7.2, 3.8 and 4.4). Both feet are
// held at one angle theta3 (rates and accelerations zero) while the crank
// accelerates from rest at K4c, so theta4(t) = theta4_0 + K4c t^2 / 2 and a
// revolution takes T = sqrt(4 pi / K4c). The motion is prescribed: at every
// time q_ind, qd_ind and v = qdd_ind = (0, 0, K4c) are known, and the inputs
// follow from qdd_ind = f + G u as the minimum-norm solution
// u = G^+ (v - f) (G is 3 x 6; G G^+ = I needs rank 3).
//
// Writes feedback_linearization_profiles.csv and _profiles.png (the six
// torques at theta3 = 30 deg, the seed's Figures 3.4, 3.5, 4.2, 4.3),
// feedback_linearization_effort.csv and _effort.png (the effort
// integral(u^T u dt) over one revolution against the fixed ankle angle for
// the upright, raised and recumbent seats: Figures 3.8, 3.10, 4.5).
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <boost/math/tools/minima.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/io.hpp"
#include "biodyn/analysis/cycling.hpp"
#include "biodyn/analysis/study.hpp"

namespace biodyn::studies {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();


double centered(double a) { return std::remainder(a, 2 * kPi); }  // (-pi, pi]

std::string format(const char* pattern, double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, pattern, value);
  return buf;
}


struct MotionOptions {
  double acceleration;                                                   ///< K4c, rad/s^2
  double start;                                                          ///< theta4_0, rad
  int steps;                                                             ///< Simpson intervals in time (even)
  double duration() const { return std::sqrt(4 * kPi / acceleration); }  ///< s
};

// One time of the motion: the state, the inputs and how well G is ranked.
struct Node {
  double time, crank, crank_rate;  // s, rad, rad/s
  Eigen::Matrix<double, 6, 1> u;   // N m, model input order
  double sigma3, sigma1;           // singular values of G
  double phi[2];                   // rad, [0, 2 pi)
};

// The error for an ankle angle at which a leg cannot reach the pedal: the
// first crank angle of the motion where that happens (0.1 deg steps).
void check_reach(const CyclistLegs& legs, double foot, const MotionOptions& motion) {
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
struct Effort {
  double value, double_step_value;
  double relative_change() const { return std::abs(value - double_step_value) / value; }
};

Effort effort(const Model& model, const CyclistLegs& legs, Data& data, double foot, const MotionOptions& motion,
              const std::function<void(const Node&)>& visit = nullptr) {
  check_reach(legs, foot, motion);
  const int crank_q = legs.crank();
  const double duration = motion.duration(), h = duration / motion.steps;
  const Eigen::Vector3d v(0, 0, motion.acceleration);  // qdd_ind wanted: feet still, crank at K4c
  double sum = 0, coarse_sum = 0;
  Node node;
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

struct FootRange {
  std::string name;
  double gamma1, gamma2;  // rad
};

struct Seat {
  std::string name, label;
  Model model;
  double seed_optimum_deg;  // the seed's Figures 3.8, 3.10, 4.5
  bool profile;             // the seed shows torque profiles for this seat
};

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
  return lo >= range.gamma1 && hi <= range.gamma2;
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

// The effort over a grid of ankle angles (deg steps `step`) where the loops
// close over the whole revolution, its minimum refined by Brent's method,
// and for each foot range the ankle angles that keep both feet inside it and
// the least effort among them. Rows go to `csv` (if given) with `seat` first.
void sweep_seat(const Seat& seat, const MotionOptions& motion, double step, const std::vector<FootRange>& ranges,
                CsvWriter* csv, double seat_index, nlohmann::ordered_json& js, Progress& progress) {
  const CyclistLegs legs(seat.model);
  Data data(seat.model);
  js["changed_parameters"] = seat.model.changed_parameters();
  const auto closes = [&](double foot) { return legs.closes_whole_revolution(foot); };
  const auto closing = intervals(closes, step);
  js["ankle_angles_where_the_loops_close"] = intervals_json(closing);
  const auto cost = [&](double foot) { return effort(seat.model, legs, data, foot, motion).value; };
  const int n = static_cast<int>(std::round(360 / step));
  double best = std::numeric_limits<double>::infinity(), best_foot = kNaN;
  std::vector<std::pair<double, double>> grid;  // (foot rad, effort)
  for (int i = 0; i < n; ++i) {
    const double foot = rad(-180 + i * 360.0 / n);
    progress("effort of the " + seat.name + " seat, ankle angle " + format("%g", deg(foot)) + " deg (" +
             std::to_string(i + 1) + "/" + std::to_string(n) + ")" +
             (std::isfinite(best) ? ", least so far " + format("%.2f", best) + " at " + format("%.2f", deg(best_foot)) + " deg" : ""));
    if (!closes(foot)) {
      // A row of empty cells breaks the plotted line where the loops cannot close.
      if (csv) csv->row_with_gaps({seat_index, foot, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN});
      continue;
    }
    double lowest_sigma = 1e9, largest_u = 0;
    const Effort e = effort(seat.model, legs, data, foot, motion, [&](const Node& node) {
      lowest_sigma = std::min(lowest_sigma, node.sigma3);
      largest_u = std::max(largest_u, node.u.cwiseAbs().maxCoeff());
    });
    if (csv) {
      const auto [phi_lo, phi_hi] = phi_extremes(legs, foot);
      csv->row({seat_index, foot, e.value, e.relative_change(), lowest_sigma, largest_u, phi_lo, phi_hi,
                static_cast<double>(phi_lo >= ranges[0].gamma1 && phi_hi <= ranges[0].gamma2),
                static_cast<double>(phi_lo >= ranges[1].gamma1 && phi_hi <= ranges[1].gamma2)});
    }
    grid.push_back({foot, e.value});
    if (e.value < best) best = e.value, best_foot = foot;
  }
  if (grid.empty()) {
    js["optimum"] = "the loops do not close over a revolution at any fixed ankle angle";
    return;
  }
  // Refined within one grid step of a grid minimum, inside `interval`.
  const auto refine = [&](double foot, const std::pair<double, double>& interval) {
    const double lo = rad(interval.first), hi = rad(interval.second);
    const double f = foot + 2 * kPi * std::ceil((lo - foot) / (2 * kPi));  // the same angle, in [lo, lo + 2 pi)
    // Brent's minimiser (Boost.Math) to 2^-30 relative: far below the 0.01
    // deg the tables print.
    std::uintmax_t iterations = 200;
    return boost::math::tools::brent_find_minima(cost, std::max(lo + 1e-9, f - rad(step)),
                                                 std::min(hi - 1e-9, f + rad(step)), 30, iterations)
        .first;
  };
  for (const auto& interval : closing) {
    if (!contains(interval, best_foot)) continue;
    const double refined = refine(best_foot, interval), refined_value = cost(refined);
    if (refined_value < best) best = refined_value, best_foot = refined;
  }
  const auto [phi_lo, phi_hi] = phi_extremes(legs, best_foot);
  auto& jo = js["optimum"];
  jo["theta3"] = centered(best_foot);
  jo["effort"] = best;
  jo["phi_over_revolution"] = {phi_lo, phi_hi};
  for (const FootRange& range : ranges) jo["inside"][range.name] = phi_lo >= range.gamma1 && phi_hi <= range.gamma2;
  js["seed_optimum_theta3"] = rad(seat.seed_optimum_deg);
  if (closes(rad(seat.seed_optimum_deg)))
    js["effort_at_seed_optimum"] = cost(rad(seat.seed_optimum_deg));
  else
    js["effort_at_seed_optimum"] = "the loops do not close over a revolution";
  for (const FootRange& range : ranges) {
    auto& jr = js["inside_range"][range.name];
    const auto in_range = [&](double foot) { return inside(legs, foot, range); };
    const auto allowed = intervals(in_range, step);
    jr["ankle_angles"] = intervals_json(allowed);
    double range_best = std::numeric_limits<double>::infinity(), range_foot = kNaN;
    std::pair<double, double> where{};
    for (const auto& interval : allowed) {
      for (const auto& [foot, value] : grid)
        if (contains(interval, foot) && value < range_best) range_best = value, range_foot = foot, where = interval;
      // The ends of the interval lie between grid angles: candidates too.
      for (double end : {interval.first, interval.second})
        if (const double value = cost(rad(end)); value < range_best)
          range_best = value, range_foot = rad(end), where = interval;
    }
    if (!std::isfinite(range_best)) {
      jr["optimum"] = "no fixed ankle angle keeps both feet inside the range over a revolution";
      continue;
    }
    // Keep the refined angle unless a candidate (an end of the interval) is better.
    const double refined = refine(range_foot, where), refined_value = cost(refined);
    if (refined_value < range_best) range_best = refined_value, range_foot = refined;
    jr["optimum"] = {{"theta3", centered(range_foot)}, {"effort", range_best}};
  }
}

// What a run works with: the options, the three seats and the two foot
// ranges.
struct Context {
  MotionOptions motion;
  double profile_foot, ankle_step;
  bool sweep;
  std::vector<Seat> seats;
  std::vector<FootRange> ranges;
};

// The options (checked), seats and ranges, and the summary's first keys.
Context setup(const StudyArgs& args, StudyOutput& out) {
  allow_options(args, "feedback_linearization", {"K4c", "theta4_0", "theta3", "steps", "ankle_step", "sweep"});
  MotionOptions motion{option(args, "K4c", 10), rad(option(args, "theta4_0", 0)),
                       static_cast<int>(option(args, "steps", 800))};
  const double profile_foot = rad(option(args, "theta3", 30));
  const double ankle_step = option(args, "ankle_step", 1);
  const bool sweep = option(args, "sweep", 1) != 0;
  if (!(motion.acceleration > 0))
    throw Error("study feedback_linearization: K4c must be > 0 rad/s^2 (the crank accelerates from rest), got " +
                format("%g", motion.acceleration));
  if (motion.steps < 4 || motion.steps % 4)
    throw Error(
        "study feedback_linearization: steps must be a multiple of 4 (Simpson's rule, also on every other node)");
  if (!(ankle_step > 0 && ankle_step <= 90))
    throw Error("study feedback_linearization: ankle_step must be in (0, 90] deg");

  // The user's preset and parameters apply to every seat; raised then sets
  // d = 0.8 m and recumbent xi = 20 deg.
  const Model base = configured_model("bicycle_3dof", args);
  std::vector<Seat> seats = {{"upright", "", base, 10, true},
                             {"raised", "", base.with_preset("raised"), 60, false},
                             {"recumbent", "", base.with_preset("recumbent"), 45, true}};
  for (Seat& seat : seats) {
    const auto p = [&](const char* name) { return seat.model.parameters()[seat.model.parameter_index(name)]; };
    seat.label = seat.name + " (d = " + format("%g", p("d")) + " m, xi = " + format("%g", deg(p("xi"))) + " deg)";
  }
  std::vector<FootRange> ranges;
  for (const char* preset : {"physiological", "seed_compatible"}) {
    const Model m = base.with_preset(preset);
    ranges.push_back(
        {preset, m.parameters()[m.parameter_index("gamma1")], m.parameters()[m.parameter_index("gamma2")]});
  }
  out.summary["model"] = "bicycle_3dof";
  out.summary["options"] = {{"K4c", motion.acceleration}, {"theta4_0", motion.start}, {"theta3", profile_foot},
                            {"steps", motion.steps}, {"ankle_step", rad(ankle_step)}, {"sweep", sweep ? 1 : 0}};
  out.summary["K4c"] = motion.acceleration;
  out.summary["theta4_0"] = motion.start;
  out.summary["revolution_time"] = motion.duration();
  out.summary["simpson_steps"] = motion.steps;
  out.summary["input_law"] = "u = G^+ (v - f), v = (0, 0, K4c), G^+ the Moore-Penrose pseudo-inverse (minimum norm u)";
  for (const FootRange& r : ranges) out.summary["foot_ranges"][r.name] = {r.gamma1, r.gamma2};
  return {motion, profile_foot, ankle_step, sweep, seats, ranges};
}

// (a) Torque profiles at the profile ankle angle, into `profiles_csv`.
void write_profiles(const Context& c, const std::string& profiles_csv, StudyOutput& out) {
  // Plain references, not a structured binding: a lambda below uses `ranges`
  // (clang 14 cannot capture a structured binding).
  [[maybe_unused]] const MotionOptions& motion = c.motion;
  [[maybe_unused]] const double profile_foot = c.profile_foot, ankle_step = c.ankle_step;
  [[maybe_unused]] const bool sweep = c.sweep;
  [[maybe_unused]] const std::vector<Seat>& seats = c.seats;
  [[maybe_unused]] const std::vector<FootRange>& ranges = c.ranges;
  // (a) Torque profiles at the profile ankle angle.
  {
    CsvWriter csv(profiles_csv, {"seat [1]", "t [s]", "theta4 [rad]", "theta4_rate [rad/s]", "u_al [N m]", "u_ar [N m]",
                                 "u_hl [N m]", "u_hr [N m]", "u_kl [N m]", "u_kr [N m]", "u_squared [N^2 m^2]",
                                 "sigma3 [rad/(N m s^2)]", "phi_l [rad]", "phi_r [rad]"});
    for (size_t k = 0; k < seats.size(); ++k) {
      const Seat& seat = seats[k];
      const CyclistLegs legs(seat.model);
      Data data(seat.model);
      auto& jp = out.summary["profile"][seat.name];
      jp["theta3"] = profile_foot;
      if (!seat.profile && !legs.closes_whole_revolution(profile_foot)) {
        try {
          check_reach(legs, profile_foot, motion);
        } catch (const Error& e) {
          jp["skipped"] = e.what();  // the seed shows no profile for this seat
        }
        continue;
      }
      Eigen::Matrix<double, 6, 1> peak = Eigen::Matrix<double, 6, 1>::Zero();
      double peak_total = 0, peak_crank = 0, lowest_sigma = 1e9, lowest_sigma_crank = 0;
      std::vector<std::pair<double, double>> outside[2];  // crank angle (deg) ranges outside each foot range
      // The profiles are the seed's figures: an ankle angle at which a
      // profile seat's loops cannot close is the user's error.
      Effort value{};
      try {
        value = effort(seat.model, legs, data, profile_foot, motion, [&](const Node& n) {
          csv.row({static_cast<double>(k), n.time, n.crank, n.crank_rate, n.u[0], n.u[1], n.u[2], n.u[3], n.u[4], n.u[5],
                   n.u.squaredNorm(), n.sigma3, n.phi[0], n.phi[1]});
          peak = peak.cwiseMax(n.u.cwiseAbs());
          if (n.u.squaredNorm() > peak_total) peak_total = n.u.squaredNorm(), peak_crank = n.crank;
          if (n.sigma3 < lowest_sigma) lowest_sigma = n.sigma3, lowest_sigma_crank = n.crank;
          for (int q = 0; q < 2; ++q) {
            const bool out_of_range =
                std::min(n.phi[0], n.phi[1]) < ranges[q].gamma1 || std::max(n.phi[0], n.phi[1]) > ranges[q].gamma2;
            if (!out_of_range) continue;
            if (!outside[q].empty() && deg(n.crank) - outside[q].back().second < 2.5)
              outside[q].back().second = deg(n.crank);
            else
              outside[q].push_back({deg(n.crank), deg(n.crank)});
          }
        });
      } catch (const Error& e) {
        throw Error("study feedback_linearization, " + seat.label + ": " + e.what());
      }
      jp["effort"] = value.value;
      jp["effort_relative_change_double_step"] = value.relative_change();
      for (int j = 0; j < 6; ++j) jp["peak_abs_torque"][seat.model.info().inputs[j].name] = peak[j];
      jp["crank_angle_of_largest_u_squared"] = peak_crank;
      jp["smallest_sigma3"] = lowest_sigma;
      jp["crank_angle_of_smallest_sigma3"] = lowest_sigma_crank;
      for (int q = 0; q < 2; ++q)
        jp["crank_angles_with_a_foot_outside_range"][ranges[q].name] = intervals_json(outside[q]);
    }
  }
}

// (b) into `effort_csv` (when sweeping).
void write_effort(const Context& c, const std::string& effort_csv, StudyOutput& out) {
  const auto& [motion, profile_foot, ankle_step, sweep, seats, ranges] = c;
  // (b) Effort against the fixed ankle angle, and the optimum again with the
  // crank starting a quarter turn later (the seed does not state theta4_0;
  // a half turn only swaps the legs and changes nothing).
  if (sweep) {
    CsvWriter csv(effort_csv,
                  {"seat [1]", "theta3 [rad]", "effort [N^2 m^2 s]", "effort_relative_change_double_step [1]",
                   "smallest_sigma3 [rad/(N m s^2)]", "largest_abs_u [N m]", "phi_min [rad]", "phi_max [rad]",
                   "inside_physiological [1]", "inside_seed_compatible [1]"});
    MotionOptions shifted = motion;
    shifted.start += kPi / 2;
    shifted.steps = std::max(4, motion.steps / 2 - (motion.steps / 2) % 2);
    for (size_t k = 0; k < seats.size(); ++k) {
      auto& js = out.summary["effort"][seats[k].name];
      sweep_seat(seats[k], motion, ankle_step, ranges, &csv, static_cast<double>(k), js, out.progress);
      nlohmann::ordered_json other;
      sweep_seat(seats[k], shifted, 2 * ankle_step, {}, nullptr, 0, other, out.progress);
      js["optimum_with_theta4_0_a_quarter_turn_later"] = {{"theta4_0", shifted.start},
                                                          {"theta3", other["optimum"]["theta3"]},
                                                          {"effort", other["optimum"]["effort"]}};
    }
  }
}

void plots(const Context& c, const std::string& profiles_csv, const std::string& effort_csv, StudyOutput& out) {
  const auto& [motion, profile_foot, ankle_step, sweep, seats, ranges] = c;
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
void finish_summary(const Context& c, StudyOutput& out) {
  const auto& [motion, profile_foot, ankle_step, sweep, seats, ranges] = c;
  nlohmann::ordered_json units = {{"options.K4c", "rad/s^2"}, {"options.theta4_0", "rad"}, {"options.theta3", "rad"},
                                  {"options.ankle_step", "rad"}, {"K4c", "rad/s^2"}, {"theta4_0", "rad"},
                                  {"revolution_time", "s"}, {"foot_ranges", "rad"}, {"seed.revolution_time", "s"},
                                  {"seed.optimum_theta3", "rad"}, {"seed.optimum_theta3.*", "rad"},
                                  {"foot_ranges.*", "rad"}};
  for (const Seat& seat : seats) {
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
  for (const Seat& seat : seats) {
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

void run(const StudyArgs& args, StudyOutput& out) {
  const Context c = setup(args, out);
  const std::string profiles_csv = out.path("profiles.csv");
  write_profiles(c, profiles_csv, out);
  const std::string effort_csv = out.path("effort.csv");
  write_effort(c, effort_csv, out);
  plots(c, profiles_csv, effort_csv, out);
  finish_summary(c, out);
}

}  // namespace

BIODYN_REGISTER_STUDY(
    kFeedbackLinearization, "feedback_linearization",
    "fixed-ankle feedback linearisation: torque profiles and effort vs ankle angle (seed 001, 3.7, 3.8, 4.4)",
    "bicycle_3dof",
    "K4c=10: crank acceleration, rad/s^2; theta4_0=0: start crank angle, deg; theta3=30: ankle angle of "
    "the profiles, deg; steps=800: Simpson intervals (multiple of 4); ankle_step=1: effort grid, deg; sweep=1: 0 skips "
    "the effort sweep",
    run);

}  // namespace biodyn::studies
