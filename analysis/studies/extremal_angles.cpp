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
#include "biodyn/analysis/report.hpp"
#include "biodyn/analysis/study.hpp"
#include "biodyn/analysis/studies/extremal_angles.hpp"

namespace biodyn::studies {
namespace {

constexpr double kTwoPi = 2 * 3.14159265358979323846;
constexpr double kCrankTolerance = 1e-12;  // rad, on the crank angle of an extremum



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

// Refines the extremum of angle `k` sampled at step `i` (crank angle i *
// step): the zero of its rate between the neighbouring samples.
AngleExtremum refine(LeftLeg& leg, int k, int i, const std::vector<LegAngles>& samples, const char* kind) {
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
  AngleExtremum e;
  e.value = value;
  e.crank = crank - kTwoPi * std::floor(crank / kTwoPi);
  return e;
}

// The sweep: the table, and the branch and continuity checks.
void sweep(const Model& model, LeftLeg& leg, std::vector<LegAngles>& samples, ExtremalAnglesResult& r) {
  const ModelInfo& info = model.info();
  r.branch.assign(info.num_branch_conditions, {});
  for (int c = 0; c < info.num_branch_conditions; ++c)
    r.branch[c].condition = info.branch_conditions[c].doc, r.branch[c].min_value = INFINITY;
  r.knee_lo = INFINITY, r.knee_hi = -INFINITY;
  Eigen::VectorXd q_start;
  leg.sweep([&](int step, double theta4, const LegAngles& angles, const Data& data) {
    samples[step] = angles;
    r.theta4.push_back(theta4);
    r.angles.push_back({angles.value[0], angles.value[1], angles.value[2]});
    Eigen::VectorXd branch(info.num_branch_conditions);
    info.branch_values(model.args(data.q.data()), branch.data());
    for (int c = 0; c < branch.size(); ++c)
      if (branch[c] < r.branch[c].min_value) r.branch[c].min_value = branch[c], r.branch[c].at_crank = theta4;
    r.knee_lo = std::min(r.knee_lo, angles.value[2]), r.knee_hi = std::max(r.knee_hi, angles.value[2]);
    if (step > 0)
      for (int k = 0; k < 2; ++k)
        r.largest_step_change = std::max(r.largest_step_change, std::abs(angles.value[k] - samples[step - 1].value[k]));
    if (step == 0) q_start = data.q;
    // After one turn the legs must be back where they started: the same
    // branch, and no dependent angle wrapped by 2 pi.
    if (step == r.steps)
      for (int i = 0; i < info.num_dependent; ++i)
        r.closure = std::max(r.closure, std::abs(data.q[info.dependent_index[i]] - q_start[info.dependent_index[i]]));
  });
}

nlohmann::ordered_json extrema_json(const ExtremalAnglesResult& r, nlohmann::ordered_json& units) {
  nlohmann::ordered_json extrema;
  for (int k = 0; k < 3; ++k)
    for (int m = 0; m < 2; ++m) {
      const AngleExtremum& e = r.extrema[k][m];
      const std::string key = std::string(kAngleNames[k]) + (m == 0 ? "_min" : "_max");
      nlohmann::ordered_json entry;
      entry["value"] = e.value;
      entry["crank"] = e.crank;
      entry["seed_value"] = e.seed_value;
      entry["seed_crank"] = e.seed_crank;
      entry["value_minus_seed"] = e.value - e.seed_value;
      entry["crank_minus_seed"] = rad(signed_degrees(deg(e.crank - e.seed_crank)));
      // Near a flat extremum the crank angle is ill-conditioned: the angle at
      // the seed's crank angle shows how far the seed's point is from our curve.
      entry["value_at_seed_crank"] = e.value_at_seed_crank;
      if (k == 0) entry["theta2_minus_theta4"] = e.theta2_minus_theta4;
      for (const auto& [name, value] : entry.items()) units["extrema." + key + "." + name] = "rad";
      extrema[key] = entry;
    }
  return extrema;
}

void plot(const ExtremalAnglesResult& r, const std::string& csv, StudyOutput& out) {
  std::ostringstream ours, seed;
  for (int k = 0; k < 3; ++k)
    for (int m = 0; m < 2; ++m) {
      const AngleExtremum& e = r.extrema[k][m];
      ours << deg(e.crank) << "," << deg(e.value) << "\n";
      seed << deg(e.seed_crank) << "," << deg(e.seed_value) << "\n";
    }
  std::ostringstream script;
  script << "set title 'bicycle_1dof, left leg over one revolution" << (r.parameters.empty() ? "" : " (" + r.parameters + ")")
         << "'\nset xlabel 'crank angle theta4 [deg]'\nset ylabel 'angle [deg]'\nset grid\n"
         << "set xrange [0:360]\nset xtics 45\nset key outside right\nset datafile separator ','\n"
         << "$ours << EOD\n"
         << ours.str() << "EOD\n$seed << EOD\n"
         << seed.str() << "EOD\n"
         << "d(x) = x * 180 / pi\n"
         << "plot " << gnuplot_string(csv) << " skip 1 using (d($1)):(d($2)) with lines lw 2 title 'theta1 (hip)', \\\n"
         << "     '' skip 1 using (d($1)):(d($3)) with lines lw 2 title 'theta2 (calf)', \\\n"
         << "     '' skip 1 using (d($1)):(d($4)) with lines lw 2 title 'knee = theta1 + 180 - theta2', \\\n"
         << "     $ours using 1:2 with points pt 7 ps 1.5 lc rgb 'black' title 'extrema (this study)', \\\n"
         << "     $seed using 1:2 with points pt 6 ps 2.5 lw 2 lc rgb 'red' title 'seed Table 2.1'\n";
  render_plot(out.path("angles.png"), script.str(), 1100, 650);
}

void run(const StudyArgs& args, StudyOutput& out) {
  allow_options(args, "extremal_angles", {"steps"});
  const double steps_option = option(args, "steps", 3600);
  if (!(steps_option >= 36 && steps_option <= 1e6) || steps_option != std::floor(steps_option))
    throw Error("extremal_angles: steps must be a whole number from 36 to 1000000 (got " + number(steps_option) + ")");
  const ExtremalAnglesOptions options{static_cast<int>(steps_option)};
  report_extremal_angles(compute_extremal_angles(configured_model("bicycle_1dof", args), options), out);
}

}  // namespace

ExtremalAnglesResult compute_extremal_angles(const Model& model, const ExtremalAnglesOptions& options) {
  if (!(options.steps >= 36 && options.steps <= 1000000))
    throw Error("extremal_angles: steps must be a whole number from 36 to 1000000 (got " + std::to_string(options.steps) +
                ")");
  ExtremalAnglesResult r;
  r.steps = options.steps;
  r.model = model.info().name;
  r.parameters = model.changed_parameters();
  r.xi = model.parameters()[model.parameter_index("xi")];
  LeftLeg leg(model, r.steps);
  std::vector<LegAngles> samples(r.steps + 1);
  sweep(model, leg, samples, r);
  // Extrema: sampled, then refined.
  for (int k = 0; k < 3; ++k) {
    int lo = 0, hi = 0;
    for (int i = 1; i < r.steps; ++i) {
      if (samples[i].value[k] < samples[lo].value[k]) lo = i;
      if (samples[i].value[k] > samples[hi].value[k]) hi = i;
    }
    for (int m = 0; m < 2; ++m) {
      AngleExtremum& e = r.extrema[k][m];
      e = refine(leg, k, m == 0 ? lo : hi, samples, m == 0 ? "min" : "max");
      e.seed_value = rad(kSeedTable[k][2 * m]), e.seed_crank = rad(kSeedTable[k][2 * m + 1]);
      e.value_at_seed_crank = leg.at(e.seed_crank).value[k];
      // Appendix C of the seed: the hip angle is extremal where the calf and
      // the crank are in line (theta2 = theta4 or theta4 - pi).
      if (k == 0) e.theta2_minus_theta4 = rad(wrap_degrees(deg(leg.at(e.crank).value[1] - e.crank)));
    }
  }
  // Knee in front of the line ankle -> hip over the whole revolution.
  r.knee_in_front = r.knee_lo > 0 && r.knee_hi < M_PI && r.closure < 1e-9;
  for (const BranchMinimum& b : r.branch) r.knee_in_front = r.knee_in_front && b.min_value > 0;
  return r;
}

void report_extremal_angles(const ExtremalAnglesResult& r, StudyOutput& out) {
  CsvWriter csv(out.path("angles.csv"), {"theta4 [rad]", "theta1_l [rad]", "theta2_l [rad]", "knee_l [rad]"});
  for (size_t i = 0; i < r.theta4.size(); ++i) csv.row({r.theta4[i], r.angles[i][0], r.angles[i][1], r.angles[i][2]});
  csv.close();
  nlohmann::ordered_json branch_json = nlohmann::ordered_json::array();
  for (const BranchMinimum& b : r.branch)
    branch_json.push_back({{"condition", b.condition}, {"min_value", b.min_value}, {"at_crank", b.at_crank}});
  nlohmann::ordered_json units = {{"options.steps", "1"}, {"xi", "rad"}, {"crank_tolerance", "rad"}};
  out.summary["model"] = r.model;
  out.summary["options"] = {{"steps", r.steps}};
  out.summary["changed_parameters"] = r.parameters.empty() ? "defaults (upright, Table A.1)" : r.parameters;
  out.summary["seed_conditions"] = r.parameters.empty();
  out.summary["xi"] = r.xi;
  out.summary["steps"] = r.steps;
  out.summary["crank_tolerance"] = kCrankTolerance;
  out.summary["extrema"] = extrema_json(r, units);
  out.summary["knee_in_front"] = {{"holds", r.knee_in_front},
                                  {"knee_l_range", {r.knee_lo, r.knee_hi}},
                                  {"largest_step_change", r.largest_step_change},
                                  {"closure_after_one_turn", r.closure},
                                  {"branch_conditions", branch_json}};
  for (const char* key : {"knee_l_range", "largest_step_change", "closure_after_one_turn", "branch_conditions.at_crank"})
    units[std::string("knee_in_front.") + key] = "rad";
  units["knee_in_front.branch_conditions.min_value"] = "1";
  out.summary["units"] = units;
  plot(r, csv.path(), out);
  char line[160];
  std::snprintf(line, sizeof line, "knee_l from %.2f deg (crank %.2f deg) to %.2f deg (crank %.2f deg)",
                deg(r.extrema[2][0].value), deg(r.extrema[2][0].crank), deg(r.extrema[2][1].value),
                deg(r.extrema[2][1].crank));
  out.say(line);
  std::snprintf(line, sizeof line, "theta1_l from %.2f to %.2f deg, theta2_l from %.2f to %.2f deg; knee in front: %s",
                deg(r.extrema[0][0].value), deg(r.extrema[0][1].value), deg(r.extrema[1][0].value),
                deg(r.extrema[1][1].value), r.knee_in_front ? "yes" : "no");
  out.say(line);
  // The position solve checks the branch conditions at every step, so this
  // catches only a knee angle leaving (0, pi) or a leg not returning.
  if (!r.knee_in_front)
    throw Error("extremal_angles: the knee does not stay in front over the revolution (see " + out.finish() + ")");
}


BIODYN_REGISTER_STUDY(kExtremalAngles, "extremal_angles",
                      "seed 001 Table 2.1: extremal hip, calf and knee angles of the left leg over one revolution",
                      "bicycle_1dof", "steps=3600: crank steps of the sweep (refined by Brent on the velocity map)",
                      run);

}  // namespace biodyn::studies
