// Independent checks of the extremal_angles study (seed 001, Table 2.1): its
// extrema against a closed-form two-circle solution of the leg written here
// from shared/spec/models.md section 2 (no kernel, no Newton), the
// knee-in-front branch over whole revolutions, and its errors on bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/analysis/cycling.hpp"
#include "biodyn/analysis/study.hpp"
#include "biodyn/analysis/studies/extremal_angles.hpp"

namespace {

namespace studies = biodyn::studies;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

// Table A.1 of the seed as the spec gives it, and the upright seat.
constexpr double kL1 = 0.40, kL2 = 0.45, kL5 = 0.17, kD = 0.60;

struct LegAngles {
  double theta1, theta2;  // rad, in (-pi, pi]
};

// Hip H = d e(xi), pedal P = l5 e(theta4); the knee K is the intersection
// of the circles |K - P| = l2 and |H - K| = l1 to the left of the directed
// line P -> H (the spec's branch rule). theta2 is the direction P -> K,
// theta1 the direction K -> H.
LegAngles closed_form_leg(double theta4, double xi) {
  const double hx = kD * std::cos(xi), hy = kD * std::sin(xi);
  const double px = kL5 * std::cos(theta4), py = kL5 * std::sin(theta4);
  const double dx = hx - px, dy = hy - py, dist = std::hypot(dx, dy);
  const double ux = dx / dist, uy = dy / dist;
  const double along = (kL2 * kL2 - kL1 * kL1 + dist * dist) / (2 * dist);
  const double across = std::sqrt(kL2 * kL2 - along * along);
  const double kx = px + along * ux - across * uy, ky = py + along * uy + across * ux;  // left normal (-uy, ux)
  return {std::atan2(hy - ky, hx - kx), std::atan2(ky - py, kx - px)};
}

struct Extremum {
  double value_deg, crank_deg;
};

// Closed-form extrema of theta1, theta2 and the knee over one revolution on a
// grid of `n` crank angles; angles unwrapped along the grid.
std::vector<Extremum> closed_form_extrema(double xi, int n) {
  std::vector<std::vector<double>> series(3);
  double t1 = 0, t2 = 0;  // unwrapped: each within pi of its previous value
  for (int i = 0; i < n; ++i) {
    const LegAngles a = closed_form_leg(2 * kPi * i / n, xi);
    t1 = i == 0 ? a.theta1 : a.theta1 + 2 * kPi * std::round((t1 - a.theta1) / (2 * kPi));
    t2 = i == 0 ? a.theta2 : a.theta2 + 2 * kPi * std::round((t2 - a.theta2) / (2 * kPi));
    series[0].push_back(t1);
    series[1].push_back(t2);
    series[2].push_back(t1 + kPi - t2);
  }
  std::vector<Extremum> out;
  for (const auto& s : series) {
    int lo = 0, hi = 0;
    for (int i = 1; i < n; ++i) {
      if (s[i] < s[lo]) lo = i;
      if (s[i] > s[hi]) hi = i;
    }
    out.push_back({s[lo] / kDeg, 360.0 * lo / n});
    out.push_back({s[hi] / kDeg, 360.0 * hi / n});
  }
  return out;
}

double circular_difference_deg(double a, double b) { return std::remainder(a - b, 360.0); }

nlohmann::json run_study(const std::string& test, studies::StudyArgs args) {
  const auto dir = std::filesystem::temp_directory_path() / ("biodyn_study_extremal_angles_test_" + test + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  args.results_dir = dir.string();
  args.quiet = true;
  std::ifstream in(studies::run_study(studies::find_study("extremal_angles"), args));
  return nlohmann::json::parse(in);
}

const char* const kKeys[6] = {"theta1_l_min", "theta1_l_max", "theta2_l_min",
                              "theta2_l_max", "knee_l_min",   "knee_l_max"};

// The study's refined extrema agree with the closed form on a 0.01 deg grid
// within 0.1 deg (the grid's own error is below 0.005 deg in the crank angle
// and far below that in the value, since the value is flat there), upright
// and recumbent.
TEST(ExtremalAngles, MatchClosedFormTwoCircleSolution) {
  for (const char* preset : {"", "recumbent"}) {
    studies::StudyArgs args;
    args.preset = preset;
    const nlohmann::json summary = run_study(std::string("closed_form_") + preset, args);
    const double xi = (std::string(preset) == "recumbent" ? 20 : 85) * kDeg;
    const std::vector<Extremum> reference = closed_form_extrema(xi, 36000);
    for (int k = 0; k < 6; ++k) {
      const auto& e = summary["extrema"][kKeys[k]];
      EXPECT_NEAR((e["value"].get<double>() / kDeg), reference[k].value_deg, 0.1) << preset << " " << kKeys[k];
      EXPECT_NEAR(circular_difference_deg((e["crank"].get<double>() / kDeg), reference[k].crank_deg), 0.0, 0.1)
          << preset << " " << kKeys[k];
    }
    // The knee angle depends only on the hip-pedal distance, extremal when
    // the pedal is on the line through the hip and the crank centre (theta4 =
    // xi, xi + pi): the law of cosines gives the exact values.
    const double knee_min = std::acos((kL1 * kL1 + kL2 * kL2 - (kD - kL5) * (kD - kL5)) / (2 * kL1 * kL2));
    const double knee_max = std::acos((kL1 * kL1 + kL2 * kL2 - (kD + kL5) * (kD + kL5)) / (2 * kL1 * kL2));
    EXPECT_NEAR((summary["extrema"]["knee_l_min"]["value"].get<double>() / kDeg), knee_min / kDeg, 1e-8);
    EXPECT_NEAR((summary["extrema"]["knee_l_max"]["value"].get<double>() / kDeg), knee_max / kDeg, 1e-8);
    EXPECT_NEAR(circular_difference_deg((summary["extrema"]["knee_l_min"]["crank"].get<double>() / kDeg), xi / kDeg), 0,
                1e-6);
    EXPECT_NEAR(circular_difference_deg((summary["extrema"]["knee_l_max"]["crank"].get<double>() / kDeg), xi / kDeg + 180),
                0, 1e-6);
    EXPECT_TRUE(summary["knee_in_front"]["holds"].get<bool>());
  }
}

// Upright, the seed's Table 2.1 is reproduced within the spec's "about 3
// deg" in value, except the maximum knee angle, which is exact here (law of
// cosines, 129.79 deg) and 126 deg in the seed: the seed's number is what
// differs, so the bound is 4 deg.
TEST(ExtremalAngles, ComparedWithSeedTable) {
  const nlohmann::json summary = run_study("seed", {});
  EXPECT_TRUE(summary["seed_conditions"].get<bool>());
  for (const char* key : kKeys) {
    const auto& e = summary["extrema"][key];
    EXPECT_LT(std::abs((e["value_minus_seed"].get<double>() / kDeg)), 4.0) << key;
    // Near a flat extremum the crank angle is ill-conditioned; at the seed's
    // crank angle our curve is within 2 deg of the seed's value.
    EXPECT_NEAR((e["value_at_seed_crank"].get<double>() / kDeg), (e["seed_value"].get<double>() / kDeg), 4.0) << key;
  }
}

// The knee stays to the left of the line ankle -> hip over a whole
// revolution: the model's branch values are positive at every step, the knee
// lies left of P -> H by a cross product of the solved geometry, theta1 and
// theta2 move continuously and come back after the turn, and every step is
// the closed form's solution.
TEST(ExtremalAngles, KneeInFrontOverWholeRevolution) {
  for (double xi_deg : {85.0, 20.0, 0.0, 150.0}) {
    const biodyn::Model model = biodyn::Model(biodyn::find_model("bicycle_1dof")).with_parameter("xi", xi_deg * kDeg);
    biodyn::Data data(model);
    const auto& info = model.info();
    const int t1 = model.coordinate_index("theta1_l"), t2 = model.coordinate_index("theta2_l");
    Eigen::VectorXd start = Eigen::VectorXd::Zero(1), branch(info.num_branch_conditions), first;
    double previous1 = 0, previous2 = 0;
    const int steps = 720;
    studies::sweep_crank(model, data, start, steps, 2 * kPi, [&](int step, double theta4) {
      info.branch_values(model.args(data.q.data()), branch.data());
      for (int c = 0; c < branch.size(); ++c) ASSERT_GT(branch[c], 0) << "xi " << xi_deg << " step " << step;
      const double hx = kD * std::cos(xi_deg * kDeg), hy = kD * std::sin(xi_deg * kDeg);
      const double px = kL5 * std::cos(theta4), py = kL5 * std::sin(theta4);
      const double kx = px + kL2 * std::cos(data.q[t2]), ky = py + kL2 * std::sin(data.q[t2]);
      ASSERT_GT((hx - px) * (ky - py) - (hy - py) * (kx - px), 0) << "xi " << xi_deg << " step " << step;
      const double knee = data.q[t1] + kPi - data.q[t2];
      ASSERT_GT(knee, 0);
      ASSERT_LT(knee, kPi);
      const LegAngles reference = closed_form_leg(theta4, xi_deg * kDeg);
      EXPECT_NEAR(std::remainder(data.q[t1] - reference.theta1, 2 * kPi), 0, 1e-9);
      EXPECT_NEAR(std::remainder(data.q[t2] - reference.theta2, 2 * kPi), 0, 1e-9);
      if (step == 0) first = data.q;
      if (step > 0) {
        // 0.5 deg of crank moves a leg angle by well under 2 deg (rates < 2).
        EXPECT_LT(std::abs(data.q[t1] - previous1), 2 * kDeg);
        EXPECT_LT(std::abs(data.q[t2] - previous2), 2 * kDeg);
      }
      previous1 = data.q[t1], previous2 = data.q[t2];
      if (step == steps) {
        for (int r = 0; r < info.num_dependent; ++r)
          EXPECT_NEAR(data.q[info.dependent_index[r]], first[info.dependent_index[r]], 1e-9);
      }
    });
  }
}

// compute_extremal_angles without files, upright: docs/results.md Table 2.1
// (values and crank angles to the two decimals printed), the knee's range
// by the law of cosines, and the knee in front.
TEST(ExtremalAngles, ComputeGivesTheDocumentedTable) {
  const studies::ExtremalAnglesResult r =
      studies::compute_extremal_angles(biodyn::Model(biodyn::find_model("bicycle_1dof")), {});
  const double table[3][2][2] = {{{11.41, 123.23}, {61.93, 299.05}},
                                 {{104.32, 224.67}, {148.90, 39.85}},
                                 {{60.44, 85.00}, {129.79, 265.00}}};
  for (int k = 0; k < 3; ++k)
    for (int m = 0; m < 2; ++m) {
      EXPECT_NEAR(r.extrema[k][m].value / kDeg, table[k][m][0], 0.005) << k << " " << m;
      EXPECT_NEAR(r.extrema[k][m].crank / kDeg, table[k][m][1], 0.005) << k << " " << m;
    }
  EXPECT_NEAR(r.knee_lo, std::acos((kL1 * kL1 + kL2 * kL2 - (kD - kL5) * (kD - kL5)) / (2 * kL1 * kL2)), 1e-6);
  EXPECT_TRUE(r.knee_in_front);
  EXPECT_EQ(r.theta4.size(), 3601u);
  EXPECT_EQ(r.angles.size(), 3601u);
}

// A seat the legs cannot reach is refused by the model's parameter checks in
// one line naming d; options are checked; a loop that fails during a sweep
// (parameters forced past the checks) is reported at its crank angle.
TEST(ExtremalAngles, BadInputGivesOneLineErrors) {
  auto message = [](const studies::StudyArgs& args) -> std::string {
    try {
      run_study("bad", args);
    } catch (const biodyn::Error& e) {
      return e.what();
    }
    return "";
  };
  studies::StudyArgs raised;
  raised.parameters = {{"d", 0.8}};
  const std::string reach = message(raised);
  EXPECT_NE(reach.find("d = 0.8"), std::string::npos) << reach;
  EXPECT_NE(reach.find("cannot reach"), std::string::npos) << reach;
  EXPECT_EQ(reach.find('\n'), std::string::npos) << reach;

  studies::StudyArgs unknown;
  unknown.options = {{"stepz", 10}};
  EXPECT_NE(message(unknown).find("unknown option 'stepz'"), std::string::npos) << message(unknown);
  studies::StudyArgs coarse;
  coarse.options = {{"steps", 10}};
  EXPECT_NE(message(coarse).find("steps"), std::string::npos) << message(coarse);

  const biodyn::Model defaults(biodyn::find_model("bicycle_1dof"));
  Eigen::VectorXd p = defaults.parameters();
  p[defaults.parameter_index("d")] = 0.8;
  const biodyn::Model unchecked = defaults.with_parameter_values(p);
  biodyn::Data data(unchecked);
  try {
    studies::sweep_crank(unchecked, data, Eigen::VectorXd::Zero(1), 360, 2 * kPi, [](int, double) {});
    ADD_FAILURE() << "the sweep closed a loop that cannot close";
  } catch (const biodyn::Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("at crank angle theta4 = "), std::string::npos) << what;
    EXPECT_NE(what.find("d = 0.8"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

}  // namespace
