// Extremal joint angles of the left leg over one crank revolution (seed 001,
// Table 2.1): the minimum and maximum hip angle theta1, calf angle theta2 and
// knee angle theta1 + pi - theta2 of bicycle_1dof and the crank angles where
// they occur, beside the seed's table; and a check that the knee stays in
// front (on the model's branch) over the whole revolution.
//
// Method: a fine sweep of the crank (sweep_crank, the loops closed from the
// previous step) locates each extremum to one step; the crank angle is then
// refined as the zero of the angle's rate d(angle)/d(theta4), which is an
// entry of the velocity map A (solve_velocities with theta4' = 1), by Brent's
// method in the two steps around the sampled extremum.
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
constexpr double kCrankTolerance = 1e-12;  // rad, on the crank angle of an extremum

// "%g" of a number, for messages.
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}


double wrap_degrees(double deg) {  // into [0, 360)
  const double w = std::fmod(deg, 360.0);
  return w < 0 ? w + 360.0 : w;
}
double signed_degrees(double deg) {  // into [-180, 180)
  return wrap_degrees(deg + 180.0) - 180.0;
}

// The left leg's angles at one crank angle (rad) and their rates per unit
// crank rate (dimensionless).
struct LegAngles {
  double value[3];  // theta1_l, theta2_l, knee_l
  double rate[3];   // d value / d theta4
};

const char* const kAngleNames[3] = {"theta1_l", "theta2_l", "knee_l"};

// Seed 001, Table 2.1 (upright, the parameters of its Appendix A), in whole
// degrees: {min value, crank angle, max value, crank angle} per angle.
const double kSeedTable[3][4] = {{13, 112, 60, 292}, {105, 230, 147, 40}, {62, 85, 126, 265}};

// The left leg of a model on one revolution of the crank: the sweep's
// samples, and evaluation between them by Newton from the nearest sample.
class LeftLeg {
 public:
  LeftLeg(const Model& model, int steps) : model_(model), data_(model), steps_(steps), step_(kTwoPi / steps) {
    crank_q_ = model.info().independent_index[model.independent_position("theta4")];
    theta1_ = model.coordinate_index("theta1_l");
    theta2_ = model.coordinate_index("theta2_l");
    knee_ = model.output_index("knee_l");
  }

  // Sweeps theta4 from 0 to 2 pi; `visit(step, theta4, angles, data)` sees
  // every sample with the loops closed.
  void sweep(const std::function<void(int, double, const LegAngles&, const Data&)>& visit) {
    samples_.assign(steps_ + 1, Eigen::VectorXd());
    Eigen::VectorXd start = Eigen::VectorXd::Zero(model_.num_independent());
    sweep_crank(model_, data_, start, steps_, kTwoPi, [&](int step, double theta4) {
      samples_[step] = data_.q;
      visit(step, theta4, angles_here(), data_);
    });
  }

  // The angles at any crank angle (rad), closing the loops from the sample
  // nearest to it (so on the sweep's branch). Errors name the crank angle.
  LegAngles at(double theta4) {
    const double turns = std::floor(theta4 / kTwoPi);
    const long nearest = std::lround((theta4 - turns * kTwoPi) / step_) % steps_;
    data_.q = samples_[nearest];
    data_.q[crank_q_] = theta4;
    try {
      solve_positions(model_, data_);
      return angles_here();
    } catch (const Error& e) {
      throw Error(at_crank_angle(model_, theta4, e));
    }
  }

  double step() const { return step_; }

 private:
  // Values and rates at data_.q (consistent).
  LegAngles angles_here() {
    data_.qd.setZero();
    data_.qd[crank_q_] = 1.0;
    solve_velocities(model_, data_);
    data_.qdd.setZero();
    data_.u.setZero();
    compute_outputs(model_, data_);
    LegAngles a;
    a.value[0] = data_.q[theta1_], a.rate[0] = data_.qd[theta1_];
    a.value[1] = data_.q[theta2_], a.rate[1] = data_.qd[theta2_];
    // knee_l = theta1_l + pi - theta2_l (its definition in the model file).
    a.value[2] = data_.outputs[knee_], a.rate[2] = a.rate[0] - a.rate[1];
    return a;
  }

  const Model& model_;
  Data data_;
  int steps_;
  double step_;
  int crank_q_, theta1_, theta2_, knee_;
  std::vector<Eigen::VectorXd> samples_;
};

struct Extremum {
  double value;  // rad
  double crank;  // rad, in [0, 2 pi)
};

// Refines the extremum of angle `k` sampled at step `i` (crank angle i *
// step): the zero of its rate between the neighbouring samples.
Extremum refine(LeftLeg& leg, int k, int i, const std::vector<LegAngles>& samples, const char* kind) {
  const int n = static_cast<int>(samples.size()) - 1;  // sample n is sample 0 one turn on
  const double a = (i - 1) * leg.step(), b = (i + 1) * leg.step();
  const double ra = samples[(i - 1 + n) % n].rate[k], rb = samples[(i + 1) % n].rate[k];
  if (ra * rb > 0) {
    std::ostringstream msg;
    msg << "extremal_angles: the " << kind << " of " << kAngleNames[k] << " near crank angle " << deg(i * leg.step())
        << " deg is not bracketed by a sign change of its rate; use more steps (--set steps=N)";
    throw Error(msg.str());
  }
  const double crank = refine_root([&](double t) { return leg.at(t).rate[k]; }, a, b, ra, rb, kCrankTolerance);
  const double value = leg.at(crank).value[k];
  const double wrapped = crank - kTwoPi * std::floor(crank / kTwoPi);
  return {value, wrapped};
}

void run(const StudyArgs& args, StudyOutput& out) {
  allow_options(args, "extremal_angles", {"steps"});
  const double steps_option = option(args, "steps", 3600);
  if (!(steps_option >= 36 && steps_option <= 1e6) || steps_option != std::floor(steps_option))
    throw Error("extremal_angles: steps must be a whole number from 36 to 1000000 (got " + number(steps_option) + ")");
  const int steps = static_cast<int>(steps_option);
  const Model model = configured_model("bicycle_1dof", args);
  const ModelInfo& info = model.info();
  LeftLeg leg(model, steps);

  // The sweep: the table, and the branch and continuity checks.
  std::vector<LegAngles> samples(steps + 1);
  CsvWriter csv(out.path("angles.csv"), {"theta4_deg", "theta1_l_deg", "theta2_l_deg", "knee_l_deg"});
  std::vector<double> branch_min(info.num_branch_conditions, INFINITY), branch_min_crank(info.num_branch_conditions);
  double knee_lo = INFINITY, knee_hi = -INFINITY, largest_jump = 0;
  Eigen::VectorXd q_start;
  double closure = 0;  // rad: largest change of a dependent angle over the whole turn
  leg.sweep([&](int step, double theta4, const LegAngles& angles, const Data& data) {
    samples[step] = angles;
    csv.row({deg(theta4), deg(angles.value[0]), deg(angles.value[1]), deg(angles.value[2])});
    Eigen::VectorXd branch(info.num_branch_conditions);
    info.branch_values(model.args(data.q.data()), branch.data());
    for (int c = 0; c < branch.size(); ++c)
      if (branch[c] < branch_min[c]) branch_min[c] = branch[c], branch_min_crank[c] = theta4;
    knee_lo = std::min(knee_lo, angles.value[2]), knee_hi = std::max(knee_hi, angles.value[2]);
    if (step > 0)
      for (int k = 0; k < 2; ++k)
        largest_jump = std::max(largest_jump, std::abs(angles.value[k] - samples[step - 1].value[k]));
    if (step == 0) q_start = data.q;
    // After one turn the legs must be back where they started: the same
    // branch, and no dependent angle wrapped by 2 pi.
    if (step == steps)
      for (int r = 0; r < info.num_dependent; ++r)
        closure = std::max(closure, std::abs(data.q[info.dependent_index[r]] - q_start[info.dependent_index[r]]));
  });
  csv.close();

  // Extrema: sampled, then refined.
  nlohmann::ordered_json extrema;
  std::ostringstream ours, seed;
  const bool seed_conditions = model.changed_parameters().empty();
  for (int k = 0; k < 3; ++k) {
    int lo = 0, hi = 0;
    for (int i = 1; i < steps; ++i) {
      if (samples[i].value[k] < samples[lo].value[k]) lo = i;
      if (samples[i].value[k] > samples[hi].value[k]) hi = i;
    }
    for (int m = 0; m < 2; ++m) {
      const char* kind = m == 0 ? "min" : "max";
      const Extremum e = refine(leg, k, m == 0 ? lo : hi, samples, kind);
      const double seed_value = kSeedTable[k][2 * m], seed_crank = kSeedTable[k][2 * m + 1];
      nlohmann::ordered_json entry;
      entry["value_deg"] = deg(e.value);
      entry["crank_deg"] = deg(e.crank);
      entry["seed_value_deg"] = seed_value;
      entry["seed_crank_deg"] = seed_crank;
      entry["value_minus_seed_deg"] = deg(e.value) - seed_value;
      entry["crank_minus_seed_deg"] = signed_degrees(deg(e.crank) - seed_crank);
      // Near a flat extremum the crank angle is ill-conditioned: the angle at
      // the seed's crank angle shows how far the seed's point is from our curve.
      entry["value_at_seed_crank_deg"] = deg(leg.at(rad(seed_crank)).value[k]);
      if (k == 0) {
        // Appendix C of the seed: the hip angle is extremal where the calf and
        // the crank are in line (theta2 = theta4 or theta4 - pi).
        const LegAngles at = leg.at(e.crank);
        entry["theta2_minus_theta4_deg"] = wrap_degrees(deg(at.value[1] - e.crank));
      }
      extrema[std::string(kAngleNames[k]) + "_" + kind] = entry;
      ours << deg(e.crank) << "," << deg(e.value) << "\n";
      seed << seed_crank << "," << seed_value << "\n";
    }
  }

  // Knee in front of the line ankle -> hip over the whole revolution.
  nlohmann::ordered_json branch_json;
  bool holds = knee_lo > 0 && knee_hi < M_PI && closure < 1e-9;
  for (int c = 0; c < info.num_branch_conditions; ++c) {
    holds = holds && branch_min[c] > 0;
    branch_json.push_back({{"condition", info.branch_conditions[c].doc},
                           {"min_value", branch_min[c]},
                           {"at_crank_deg", deg(branch_min_crank[c])}});
  }

  out.summary["model"] = info.name;
  out.summary["parameters"] = seed_conditions ? "defaults (upright, Table A.1)" : model.changed_parameters();
  out.summary["seed_conditions"] = seed_conditions;
  out.summary["xi_deg"] = deg(model.parameters()[model.parameter_index("xi")]);
  out.summary["steps"] = steps;
  out.summary["crank_tolerance_rad"] = kCrankTolerance;
  out.summary["extrema"] = extrema;
  out.summary["knee_in_front"] = {{"holds", holds},
                                  {"knee_l_range_deg", {deg(knee_lo), deg(knee_hi)}},
                                  {"largest_step_change_deg", deg(largest_jump)},
                                  {"closure_after_one_turn_deg", deg(closure)},
                                  {"branch_conditions", branch_json}};

  std::ostringstream script;
  script << "set title 'bicycle_1dof, left leg over one revolution"
         << (seed_conditions ? "" : " (" + model.changed_parameters() + ")")
         << "'\nset xlabel 'crank angle theta4 [deg]'\nset ylabel 'angle [deg]'\nset grid\n"
         << "set xrange [0:360]\nset xtics 45\nset key outside right\nset datafile separator ','\n"
         << "$ours << EOD\n"
         << ours.str() << "EOD\n$seed << EOD\n"
         << seed.str() << "EOD\n"
         << "plot " << gnuplot_string(csv.path()) << " skip 1 using 1:2 with lines lw 2 title 'theta1 (hip)', \\\n"
         << "     '' skip 1 using 1:3 with lines lw 2 title 'theta2 (calf)', \\\n"
         << "     '' skip 1 using 1:4 with lines lw 2 title 'knee = theta1 + 180 - theta2', \\\n"
         << "     $ours using 1:2 with points pt 7 ps 1.5 lc rgb 'black' title 'extrema (this study)', \\\n"
         << "     $seed using 1:2 with points pt 6 ps 2.5 lw 2 lc rgb 'red' title 'seed Table 2.1'\n";
  render_plot(out.path("angles.png"), script.str(), 1100, 650);
  // The position solve checks the branch conditions at every step, so this
  // catches only a knee angle leaving (0, pi) or a leg not returning.
  if (!holds)
    throw Error("extremal_angles: the knee does not stay in front over the revolution (see " + out.finish() + ")");
}

}  // namespace

BIODYN_REGISTER_STUDY(kExtremalAngles, "extremal_angles",
                      "seed 001 Table 2.1: extremal hip, calf and knee angles of the left leg over one revolution",
                      "bicycle_1dof", "steps=3600: crank steps of the sweep (refined by Brent on the velocity map)",
                      run);

}  // namespace biodyn::studies
