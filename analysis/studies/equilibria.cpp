// Zero-input equilibria of bicycle_1dof against the seat angle xi (seed 001,
// section 2.2 and Figure 2.2): for each xi, the crank angles where the
// reduced forcing F_r(theta4) at rest (theta4' = 0, zero joint torques)
// vanishes, that is where the legs balance under gravity, and whether each is
// stable (dF_r/dtheta4 < 0, a minimum of the potential energy) or not.
//
// Method: one revolution sampled by sweep_crank, roots bracketed by sign
// changes of F_r between samples and refined by Brent's method to 1e-10 rad;
// the slope by central differences at the root.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "biodyn/analysis/report.hpp"
#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/io.hpp"
#include "biodyn/analysis/cycling.hpp"
#include "biodyn/analysis/study.hpp"
#include "biodyn/analysis/studies/equilibria.hpp"

namespace biodyn::studies {
namespace {

constexpr double kTwoPi = 2 * 3.14159265358979323846;
constexpr double kRootTolerance = 1e-10;  // rad, on the crank angle of an equilibrium
constexpr double kSlopeStep = 1e-5;       // rad, central difference for dF_r/dtheta4



// F_r(theta4) at rest with zero joint torques over one revolution of
// `model`, sampled at `samples` steps, and its roots.
SeatEquilibria find_equilibria(const Model& model, int samples) {
  const ModelInfo& info = model.info();
  const int crank = model.independent_position("theta4");
  const int crank_q = info.independent_index[crank];
  Data data(model);
  // Reduced forcing at data.q (consistent) with theta4' = 0: gravity and the
  // resistance at rest (c0; zero by default, as in the seed's u_D = 0).
  auto rest_torque = [&] {
    data.qd.setZero();
    data.u.setZero();
    forward_dynamics(model, data);
    return data.reduced_forcing[crank];
  };
  SeatEquilibria result;
  result.xi = model.parameters()[model.parameter_index("xi")];
  std::vector<Eigen::VectorXd> q(samples + 1);
  Eigen::VectorXd start = Eigen::VectorXd::Zero(model.num_independent());
  sweep_crank(model, data, start, samples, kTwoPi, [&](int step, double theta4) {
    q[step] = data.q;
    result.theta4.push_back(theta4);
    result.torque.push_back(rest_torque());
  });
  // Between samples: Newton from the nearest sample (the sweep's branch).
  const double step = kTwoPi / samples;
  auto torque_at = [&](double theta4) {
    const long nearest = std::clamp(std::lround(theta4 / step), 0L, static_cast<long>(samples));
    data.q = q[nearest];
    data.q[crank_q] = theta4;
    try {
      solve_positions(model, data);
      return rest_torque();
    } catch (const Error& e) {
      throw Error(at_crank_angle(model, theta4, e));
    }
  };
  const std::vector<double>& f = result.torque;
  for (int i = 0; i < samples; ++i) {
    // A root exactly on a sample counts once, at that sample; sample
    // `samples` is sample 0 one turn on.
    double root;
    if (f[i] == 0) {
      root = result.theta4[i];
    } else if (f[i] * f[i + 1] < 0) {
      root = refine_root(torque_at, result.theta4[i], result.theta4[i + 1], f[i], f[i + 1], kRootTolerance);
    } else {
      continue;
    }
    const double slope = (torque_at(root + kSlopeStep) - torque_at(root - kSlopeStep)) / (2 * kSlopeStep);
    result.largest_residual = std::max(result.largest_residual, std::abs(torque_at(root)));
    result.roots.push_back({root >= kTwoPi ? root - kTwoPi : root, slope, slope < 0});
  }
  std::sort(result.roots.begin(), result.roots.end(),
            [](const Equilibrium& a, const Equilibrium& b) { return a.theta4 < b.theta4; });
  return result;
}

// The summary of one of the seed's seats.
nlohmann::ordered_json describe(const SeatEquilibria& seat, const char* position) {
  nlohmann::ordered_json j, list = nlohmann::ordered_json::array(), stable = nlohmann::ordered_json::array(),
                            unstable = nlohmann::ordered_json::array();
  for (const Equilibrium& e : seat.roots) {
    list.push_back({{"theta4", e.theta4}, {"stable", e.stable}, {"dFr_dtheta4", e.slope}});
    (e.stable ? stable : unstable).push_back(e.theta4);
  }
  j["position"] = position;
  j["xi"] = seat.xi;
  j["stable_theta4"] = stable;
  j["unstable_theta4"] = unstable;
  j["equilibria"] = list;
  double peak = 0;
  for (double t : seat.torque) peak = std::max(peak, std::abs(t));
  j["largest_rest_torque"] = peak;
  return j;
}

void check(const EquilibriaOptions& o) {
  auto fail = [](const std::string& what) { throw Error("equilibria: " + what); };
  for (const auto& [name, value] : {std::pair{"xi_min", o.xi_min_deg}, std::pair{"xi_max", o.xi_max_deg}})
    if (!(value >= 0 && value <= 180))
      fail(std::string(name) + " = " + number(value) + " deg is outside the seat angles [0, 180] deg");
  if (!(o.xi_min_deg <= o.xi_max_deg))
    fail("xi_min (" + number(o.xi_min_deg) + " deg) is above xi_max (" + number(o.xi_max_deg) + " deg)");
  if (!(o.step_deg >= 0.01)) fail("step must be a seat angle step of at least 0.01 deg (got " + number(o.step_deg) + ")");
  if (!(o.samples >= 16 && o.samples <= 1000000))
    fail("samples must be a whole number from 16 to 1000000 (got " + std::to_string(o.samples) + ")");
}

void plot_sweep(const std::string& csv, StudyOutput& out) {
  std::ostringstream script;
  script << "set title 'bicycle_1dof: zero-input equilibria against the seat angle'\n"
         << "set xlabel 'seat angle xi [deg] (direction of the hip from the crank centre)'\n"
         << "set ylabel 'equilibrium crank angle theta4 [deg]'\nset grid\n"
         << "set xrange [0:180]\nset yrange [0:400]\nset xtics 15\nset ytics 0,45,360\nset key outside right\n"
         << "set datafile separator ','\n"
         << "set arrow from 20,0 to 20,360 nohead dt 2 lc rgb 'gray40'\n"
         << "set arrow from 85,0 to 85,360 nohead dt 2 lc rgb 'gray40'\n"
         << "set label 'recumbent' at 20,380 center\nset label 'upright' at 85,380 center\n"
         << "set label 'forward (xi > 90)' at 135,380 center\n"
         << "plot " << gnuplot_string(csv)
         << " skip 1 using ($1*180/pi):($3 == 1 ? $2*180/pi : 1/0) with points pt 7 ps 0.6 lc rgb 'blue' "
         << "title 'stable (dFr/dtheta4 < 0)', \\\n"
         << "     '' skip 1 using ($1*180/pi):($3 == 0 ? $2*180/pi : 1/0) with points pt 6 ps 0.6 lc rgb 'red' "
            "title 'unstable'\n";
  render_plot(out.path("equilibria.png"), script.str(), 1100, 650);
}

void plot_torque(const std::string& csv, StudyOutput& out) {
  std::ostringstream script;
  script << "set title 'bicycle_1dof: reduced forcing at rest, zero input (gravity torque on the crank)'\n"
         << "set xlabel 'crank angle theta4 [deg]'\nset ylabel 'F_r [N m]'\nset grid\nset xrange [0:360]\n"
         << "set xtics 45\nset datafile separator ','\nset key outside right\n"
         << "plot " << gnuplot_string(csv) << " skip 1 using ($1*180/pi):2 with lines lw 2 title 'upright, xi = 85 deg', \\\n"
         << "     '' skip 1 using ($1*180/pi):3 with lines lw 2 title 'recumbent, xi = 20 deg', 0 notitle lc rgb 'black'\n";
  render_plot(out.path("rest_torque.png"), script.str(), 1000, 600);
}

void run(const StudyArgs& args, StudyOutput& out) {
  allow_options(args, "equilibria", {"step", "xi_min", "xi_max", "samples"});
  EquilibriaOptions o;
  o.step_deg = option(args, "step", o.step_deg);
  o.xi_min_deg = option(args, "xi_min", o.xi_min_deg);
  o.xi_max_deg = option(args, "xi_max", o.xi_max_deg);
  const double samples = option(args, "samples", o.samples);
  if (!(samples >= 16 && samples <= 1e6) || samples != std::floor(samples))
    throw Error("equilibria: samples must be a whole number from 16 to 1000000 (got " + number(samples) + ")");
  o.samples = static_cast<int>(samples);
  report_equilibria(compute_equilibria(configured_model("bicycle_1dof", args), o, &out.progress), out);
}

}  // namespace

EquilibriaResult compute_equilibria(const Model& base, const EquilibriaOptions& options, Progress* progress) {
  check(options);
  EquilibriaResult r;
  r.options = options;
  r.model = base.info().name;
  r.parameters = base.changed_parameters();
  auto at_seat = [&](double xi_deg) { return find_equilibria(base.with_parameter("xi", rad(xi_deg)), options.samples); };
  std::vector<double> seats;
  const int count = static_cast<int>(std::floor((options.xi_max_deg - options.xi_min_deg) / options.step_deg + 1e-9));
  for (int k = 0; k <= count; ++k) seats.push_back(options.xi_min_deg + k * options.step_deg);
  if (seats.back() < options.xi_max_deg - 1e-9) seats.push_back(options.xi_max_deg);
  r.fewest = SIZE_MAX;
  for (size_t k = 0; k < seats.size(); ++k) {
    if (progress) (*progress)("seat angle xi = " + number(seats[k]) + " deg, seat " + std::to_string(k + 1) + "/" +
                              std::to_string(seats.size()));
    SeatEquilibria seat = at_seat(seats[k]);
    r.fewest = std::min(r.fewest, seat.roots.size()), r.most = std::max(r.most, seat.roots.size());
    r.largest_residual = std::max(r.largest_residual, seat.largest_residual);
    // The legs are alike and half a turn apart, so F_r has period pi:
    // every equilibrium has a twin half a turn on, of the same kind.
    for (const Equilibrium& e : seat.roots) {
      double nearest = INFINITY;
      for (const Equilibrium& o : seat.roots)
        if (o.stable == e.stable)
          nearest = std::min(nearest, std::abs(std::remainder(o.theta4 - e.theta4 - kTwoPi / 2, kTwoPi)));
      r.twin_mismatch = std::max(r.twin_mismatch, nearest);
    }
    seat.theta4.clear(), seat.torque.clear();
    r.seats.push_back(std::move(seat));
  }
  // The seed's two named seats, whatever the grid.
  r.upright = at_seat(85), r.recumbent = at_seat(20);
  return r;
}

void report_equilibria(const EquilibriaResult& r, StudyOutput& out) {
  CsvWriter csv(out.path("equilibria.csv"), {"xi [rad]", "theta4 [rad]", "stable [1]", "dFr_dtheta4 [N m/rad]"});
  for (const SeatEquilibria& seat : r.seats)
    for (const Equilibrium& e : seat.roots) csv.row({seat.xi, e.theta4, e.stable ? 1.0 : 0.0, e.slope});
  csv.close();
  CsvWriter torque(out.path("rest_torque.csv"), {"theta4 [rad]", "Fr_upright [N m]", "Fr_recumbent [N m]"});
  for (size_t i = 0; i < r.upright.theta4.size(); ++i)
    torque.row({r.upright.theta4[i], r.upright.torque[i], r.recumbent.torque[i]});
  torque.close();

  const EquilibriaOptions& o = r.options;
  out.summary["model"] = r.model;
  out.summary["options"] = {{"step", rad(o.step_deg)}, {"xi_min", rad(o.xi_min_deg)}, {"xi_max", rad(o.xi_max_deg)}, {"samples", o.samples}};
  out.summary["changed_parameters"] = r.parameters.empty() ? "defaults (Table A.1)" : r.parameters;
  out.summary["note"] = "xi is swept; a preset's or --param value of xi is replaced";
  out.summary["xi"] = {{"from", rad(o.xi_min_deg)}, {"to", rad(o.xi_max_deg)}, {"step", rad(o.step_deg)},
                       {"seats", r.seats.size()}};
  out.summary["crank_samples"] = o.samples;
  out.summary["root_tolerance"] = kRootTolerance;
  out.summary["equilibria_per_seat"] = {{"fewest", r.fewest}, {"most", r.most}};
  out.summary["largest_rest_torque_at_roots"] = r.largest_residual;
  out.summary["half_turn_twin_mismatch"] = r.twin_mismatch;
  out.summary["upright"] = describe(r.upright, "upright (seed: xi = 85 deg)");
  out.summary["recumbent"] = describe(r.recumbent, "recumbent (seed: xi = 20 deg)");
  out.summary["units"] = {
      {"options.step", "rad"}, {"options.xi_min", "rad"}, {"options.xi_max", "rad"},
      {"xi.from", "rad"}, {"xi.to", "rad"}, {"xi.step", "rad"}, {"root_tolerance", "rad"},
      {"largest_rest_torque_at_roots", "N m"}, {"half_turn_twin_mismatch", "rad"},
      {"upright.xi", "rad"}, {"upright.stable_theta4", "rad"}, {"upright.unstable_theta4", "rad"},
      {"upright.equilibria.theta4", "rad"}, {"upright.equilibria.dFr_dtheta4", "N m/rad"},
      {"upright.largest_rest_torque", "N m"},
      {"recumbent.xi", "rad"}, {"recumbent.stable_theta4", "rad"}, {"recumbent.unstable_theta4", "rad"},
      {"recumbent.equilibria.theta4", "rad"}, {"recumbent.equilibria.dFr_dtheta4", "N m/rad"},
      {"recumbent.largest_rest_torque", "N m"}};
  plot_sweep(csv.path(), out);
  plot_torque(torque.path(), out);
  auto angles = [](const std::vector<Equilibrium>& roots, bool stable) {
    std::string s;
    for (const Equilibrium& e : roots)
      if (e.stable == stable) s += (s.empty() ? "" : ", ") + fixed(deg(e.theta4), 2);
    return s;
  };
  out.say(std::to_string(r.seats.size()) + " seat angles from " + number(o.xi_min_deg) + " to " + number(o.xi_max_deg) +
          " deg: " + std::to_string(r.fewest) + " to " + std::to_string(r.most) + " equilibria per seat");
  out.say("upright (xi = 85 deg): stable at theta4 = " + angles(r.upright.roots, true) + " deg, unstable at " +
          angles(r.upright.roots, false) + " deg");
  out.say("recumbent (xi = 20 deg): stable at theta4 = " + angles(r.recumbent.roots, true) + " deg, unstable at " +
          angles(r.recumbent.roots, false) + " deg");
}


BIODYN_REGISTER_STUDY(kEquilibria, "equilibria",
                      "seed 001 Figure 2.2: zero-input equilibrium crank angles against the seat angle xi",
                      "bicycle_1dof",
                      "step=1: seat angle step in deg; xi_min=0, xi_max=180: seat angles in deg, within [0, 180]; "
                      "samples=720: crank samples per revolution for the sign changes",
                      run, "step,xi_min,xi_max");

}  // namespace biodyn::studies
