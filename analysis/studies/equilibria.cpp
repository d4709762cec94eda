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

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/io.hpp"
#include "biodyn/analysis/cycling.hpp"
#include "biodyn/analysis/study.hpp"

namespace biodyn::studies {
namespace {

constexpr double kTwoPi = 2 * 3.14159265358979323846;
constexpr double kRootTolerance = 1e-10;  // rad, on the crank angle of an equilibrium
constexpr double kSlopeStep = 1e-5;       // rad, central difference for dF_r/dtheta4

// "%g" of a number, for messages.
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}


struct Equilibrium {
  double theta4;  // rad, in [0, 2 pi)
  double slope;   // dF_r/dtheta4, N m/rad
  bool stable;    // slope < 0
};

// The equilibria of one seat, and the rest torque on the sweep's samples.
struct SeatEquilibria {
  double xi;                       // rad
  std::vector<Equilibrium> roots;  // by crank angle
  std::vector<double> theta4;      // samples, rad
  std::vector<double> torque;      // F_r at rest with zero inputs, N m
  double largest_residual = 0;     // max |F_r| at the refined roots, N m
};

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

nlohmann::ordered_json describe(const SeatEquilibria& seat, const char* position) {
  nlohmann::ordered_json j, list = nlohmann::ordered_json::array(), stable = nlohmann::ordered_json::array(),
                            unstable = nlohmann::ordered_json::array();
  for (const Equilibrium& e : seat.roots) {
    list.push_back({{"theta4_deg", deg(e.theta4)}, {"stable", e.stable}, {"dFr_dtheta4_Nm_per_rad", e.slope}});
    (e.stable ? stable : unstable).push_back(deg(e.theta4));
  }
  j["position"] = position;
  j["xi_deg"] = deg(seat.xi);
  j["stable_theta4_deg"] = stable;
  j["unstable_theta4_deg"] = unstable;
  j["equilibria"] = list;
  double peak = 0;
  for (double t : seat.torque) peak = std::max(peak, std::abs(t));
  j["largest_rest_torque_Nm"] = peak;
  return j;
}

void run(const StudyArgs& args, StudyOutput& out) {
  allow_options(args, "equilibria", {"step", "xi_min", "xi_max", "samples"});
  const double step = option(args, "step", 1), xi_min = option(args, "xi_min", 0), xi_max = option(args, "xi_max", 180);
  const double samples_option = option(args, "samples", 720);
  auto fail = [](const std::string& what) { throw Error("equilibria: " + what); };
  for (const auto& [name, value] : {std::pair{"xi_min", xi_min}, std::pair{"xi_max", xi_max}})
    if (!(value >= 0 && value <= 180))
      fail(std::string(name) + " = " + number(value) + " deg is outside the seat angles [0, 180] deg");
  if (!(xi_min <= xi_max)) fail("xi_min (" + number(xi_min) + " deg) is above xi_max (" + number(xi_max) + " deg)");
  if (!(step >= 0.01)) fail("step must be a seat angle step of at least 0.01 deg (got " + number(step) + ")");
  if (!(samples_option >= 16 && samples_option <= 1e6) || samples_option != std::floor(samples_option))
    fail("samples must be a whole number from 16 to 1000000 (got " + number(samples_option) + ")");
  const int samples = static_cast<int>(samples_option);

  // The user's preset and parameters, with xi replaced by the sweep.
  const Model base = configured_model("bicycle_1dof", args);
  auto at_seat = [&](double xi_deg) { return find_equilibria(base.with_parameter("xi", rad(xi_deg)), samples); };

  std::vector<double> seats;
  const int count = static_cast<int>(std::floor((xi_max - xi_min) / step + 1e-9));
  for (int k = 0; k <= count; ++k) seats.push_back(xi_min + k * step);
  if (seats.back() < xi_max - 1e-9) seats.push_back(xi_max);

  CsvWriter csv(out.path("equilibria.csv"), {"xi_deg", "theta4_deg", "stable", "dFr_dtheta4_Nm_per_rad"});
  size_t fewest = SIZE_MAX, most = 0;
  double largest_residual = 0, pair_mismatch = 0;
  for (double xi : seats) {
    const SeatEquilibria seat = at_seat(xi);
    fewest = std::min(fewest, seat.roots.size()), most = std::max(most, seat.roots.size());
    largest_residual = std::max(largest_residual, seat.largest_residual);
    for (const Equilibrium& e : seat.roots) {
      csv.row({xi, deg(e.theta4), e.stable ? 1.0 : 0.0, e.slope});
      // The legs are alike and half a turn apart, so F_r has period pi:
      // every equilibrium has a twin half a turn on, of the same kind.
      double nearest = INFINITY;
      for (const Equilibrium& o : seat.roots)
        if (o.stable == e.stable)
          nearest = std::min(nearest, std::abs(std::remainder(o.theta4 - e.theta4 - kTwoPi / 2, kTwoPi)));
      pair_mismatch = std::max(pair_mismatch, nearest);
    }
  }
  csv.close();

  // The seed's two named seats, whatever the grid.
  const SeatEquilibria upright = at_seat(85), recumbent = at_seat(20);
  CsvWriter torque(out.path("rest_torque.csv"), {"theta4_deg", "Fr_upright_Nm", "Fr_recumbent_Nm"});
  for (int i = 0; i <= samples; ++i) torque.row({deg(upright.theta4[i]), upright.torque[i], recumbent.torque[i]});
  torque.close();

  out.summary["model"] = base.info().name;
  out.summary["parameters"] = base.changed_parameters().empty() ? "defaults (Table A.1)" : base.changed_parameters();
  out.summary["note"] = "xi is swept; a preset's or --param value of xi is replaced";
  out.summary["xi_deg"] = {{"from", xi_min}, {"to", xi_max}, {"step", step}, {"seats", seats.size()}};
  out.summary["crank_samples"] = samples;
  out.summary["root_tolerance_rad"] = kRootTolerance;
  out.summary["equilibria_per_seat"] = {{"fewest", fewest}, {"most", most}};
  out.summary["largest_rest_torque_at_roots_Nm"] = largest_residual;
  out.summary["half_turn_twin_mismatch_deg"] = deg(pair_mismatch);
  out.summary["upright"] = describe(upright, "upright (seed: xi = 85 deg)");
  out.summary["recumbent"] = describe(recumbent, "recumbent (seed: xi = 20 deg)");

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
         << "plot " << gnuplot_string(csv.path()) << " skip 1 using 1:($3 == 1 ? $2 : 1/0) with points pt 7 ps 0.6 lc rgb 'blue' "
         << "title 'stable (dFr/dtheta4 < 0)', \\\n"
         << "     '' skip 1 using 1:($3 == 0 ? $2 : 1/0) with points pt 6 ps 0.6 lc rgb 'red' title 'unstable'\n";
  render_plot(out.path("equilibria.png"), script.str(), 1100, 650);

  std::ostringstream torque_script;
  torque_script
      << "set title 'bicycle_1dof: reduced forcing at rest, zero input (gravity torque on the crank)'\n"
      << "set xlabel 'crank angle theta4 [deg]'\nset ylabel 'F_r [N m]'\nset grid\nset xrange [0:360]\n"
      << "set xtics 45\nset datafile separator ','\nset key top right\n"
      << "plot " << gnuplot_string(torque.path()) << " skip 1 using 1:2 with lines lw 2 title 'upright, xi = 85 deg', \\\n"
      << "     '' skip 1 using 1:3 with lines lw 2 title 'recumbent, xi = 20 deg', 0 notitle lc rgb 'black'\n";
  render_plot(out.path("rest_torque.png"), torque_script.str(), 1000, 600);
}

}  // namespace

BIODYN_REGISTER_STUDY(kEquilibria, "equilibria",
                      "seed 001 Figure 2.2: zero-input equilibrium crank angles against the seat angle xi",
                      "bicycle_1dof",
                      "step=1: seat angle step in deg; xi_min=0, xi_max=180: seat angles in deg, within [0, 180]; "
                      "samples=720: crank samples per revolution for the sign changes",
                      run);

}  // namespace biodyn::studies
