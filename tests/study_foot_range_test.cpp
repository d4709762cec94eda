// Independent checks of the foot_range study (seed 001, Figures 3.2, 3.9,
// 4.1): its bisected range boundaries against a closed-form geometry of the
// leg written here from shared/spec/models.md section 3 (ankle A = B + l3
// e(theta3), hip H = d e(xi), knee from the two-circle intersection; no
// kernel, no Newton), its summary against the seed's statements, and its
// errors on bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "biodyn/error.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/analysis/study.hpp"
#include "biodyn/analysis/studies/foot_range.hpp"
#include "study_test_helpers.hpp"

namespace {

namespace studies = biodyn::studies;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

// Table A.1 of the seed as the spec gives it (the seat and the ankle range
// come from each case of the study's summary).
constexpr double kL1 = 0.40, kL2 = 0.45, kL3 = 0.21, kL5 = 0.17;

struct Geometry {
  double d, xi, gamma1, gamma2;  // m, rad
};

struct Closure {
  bool closes;
  double phi;  // knee-ankle-toe angle in [0, 2 pi), when the loop closes
};

// The left leg at crank angle theta4 and foot angle theta3: pedal B = l5
// e(theta4), ankle A = B + l3 e(theta3), knee K on the circles |K - A| = l2,
// |H - K| = l1 to the left of the directed line A -> H (the spec's branch
// rule), theta2 the direction A -> K, phi = pi - theta2 + theta3.
Closure closed_form(const Geometry& g, double theta4, double theta3) {
  const double ax = kL5 * std::cos(theta4) + kL3 * std::cos(theta3);
  const double ay = kL5 * std::sin(theta4) + kL3 * std::sin(theta3);
  const double dx = g.d * std::cos(g.xi) - ax, dy = g.d * std::sin(g.xi) - ay, dist = std::hypot(dx, dy);
  if (!(dist > std::abs(kL1 - kL2) && dist < kL1 + kL2)) return {false, 0};
  const double ux = dx / dist, uy = dy / dist;
  const double along = (kL2 * kL2 - kL1 * kL1 + dist * dist) / (2 * dist);
  const double across = std::sqrt(std::max(0.0, kL2 * kL2 - along * along));
  const double kx = ax + along * ux - across * uy, ky = ay + along * uy + across * ux;
  const double theta2 = std::atan2(ky - ay, kx - ax);
  double phi = std::fmod(kPi - theta2 + theta3, 2 * kPi);
  if (phi < 0) phi += 2 * kPi;
  return {true, phi};
}

bool feasible(const Geometry& g, double theta4, double theta3) {
  const Closure c = closed_form(g, theta4, theta3);
  return c.closes && c.phi >= g.gamma1 && c.phi <= g.gamma2;
}

// The foot angles where |A - H| = length: P e(theta3) with P = B - H gives
// |P|^2 + l3^2 + 2 l3 |P| cos(theta3 - angle(P)) = length^2.
std::vector<double> folds(const Geometry& g, double theta4) {
  const double px = kL5 * std::cos(theta4) - g.d * std::cos(g.xi);
  const double py = kL5 * std::sin(theta4) - g.d * std::sin(g.xi);
  const double p = std::hypot(px, py);
  std::vector<double> out;
  for (double length : {kL1 + kL2, std::abs(kL1 - kL2)}) {
    const double c = (length * length - p * p - kL3 * kL3) / (2 * kL3 * p);
    if (std::abs(c) > 1) continue;
    out.push_back(std::atan2(py, px) + std::acos(c));
    out.push_back(std::atan2(py, px) - std::acos(c));
  }
  return out;
}

struct Boundary {
  double theta3;  // rad
  int kind;       // as the study's CSV: 1 phi = gamma1, 2 phi = gamma2, 3 stretched, 4 folded
};

double wrap_pi(double a) { return std::remainder(a, 2 * kPi); }

// Every boundary of the physical range at theta4: the circle of theta3
// scanned every 0.05 deg and, since phi changes like a square root next to a
// fold, at distances 10^-e (e = 0 to 11 in steps of 1/4) deg on both sides
// of every fold; then each change of feasibility between neighbouring
// samples is the fold (closed form) or bisected to 1e-14 rad on phi.
std::vector<Boundary> closed_form_boundaries(const Geometry& g, double theta4) {
  std::vector<double> samples;
  for (int i = 0; i < 7200; ++i) samples.push_back(-kPi + i * 0.05 * kDeg);
  const std::vector<double> fold = folds(g, theta4);
  for (double f : fold)
    for (double e = 0; e <= 11; e += 0.25)
      for (double side : {-1.0, 1.0}) samples.push_back(wrap_pi(f + side * std::pow(10.0, -e) * kDeg));
  std::sort(samples.begin(), samples.end());
  std::vector<Boundary> out;
  const size_t n = samples.size();
  for (size_t i = 0; i < n; ++i) {
    double a = samples[i], b = samples[(i + 1) % n];
    if (b <= a) b += 2 * kPi;
    const bool fa = feasible(g, theta4, a), fb = feasible(g, theta4, b);
    if (fa == fb) continue;
    const Closure ca = closed_form(g, theta4, a), cb = closed_form(g, theta4, b);
    if (ca.closes != cb.closes) {
      // The fold between the two samples.
      for (double f : fold) {
        const double x = a + std::fmod(std::fmod(f - a, 2 * kPi) + 2 * kPi, 2 * kPi);
        if (x <= b) {
          const double dist = std::hypot(kL5 * std::cos(theta4) + kL3 * std::cos(x) - g.d * std::cos(g.xi),
                                         kL5 * std::sin(theta4) + kL3 * std::sin(x) - g.d * std::sin(g.xi));
          out.push_back({wrap_pi(x), std::abs(dist - (kL1 + kL2)) < std::abs(dist - std::abs(kL1 - kL2)) ? 3 : 4});
          break;
        }
      }
      continue;
    }
    for (int iter = 0; iter < 200 && b - a > 1e-14; ++iter) {
      const double mid = 0.5 * (a + b);
      (feasible(g, theta4, mid) == fa ? a : b) = mid;
    }
    const double phi = closed_form(g, theta4, fa ? a : b).phi;
    out.push_back({wrap_pi(0.5 * (a + b)), std::abs(phi - g.gamma1) < std::abs(phi - g.gamma2) ? 1 : 2});
  }
  return out;
}

std::filesystem::path results_dir(const std::string& test) {
  return std::filesystem::temp_directory_path() / ("biodyn_study_foot_range_test_" + test + "_" + std::to_string(::getpid()));
}

nlohmann::json run_study(const std::string& test, studies::StudyArgs args) {
  const auto dir = results_dir(test);
  std::filesystem::remove_all(dir);
  args.results_dir = dir.string();
  args.quiet = true;
  std::ifstream in(studies::run_study(studies::find_study("foot_range"), args));
  return nlohmann::json::parse(in);
}

// One run at a 15 deg crank step shared by the tests (the default 2 deg is
// the same computation, 7.5 times as often).
const nlohmann::json& coarse_summary() {
  static const nlohmann::json summary = [] {
    studies::StudyArgs args;
    args.options = {{"step", 15}};
    return run_study("coarse", args);
  }();
  return summary;
}

// At every crank angle of the run and in all six cases, each end of each
// arc of the study lies within 1e-6 deg of a boundary of the closed form,
// of the same kind, and there are as many ends as closed-form boundaries.
// The study bisects to 1e-12 rad on the model's kernels; the closed form
// shares no code with them.
TEST(FootRange, BoundariesMatchClosedForm) {
  const nlohmann::json& summary = coarse_summary();
  const auto rows = study_test::read_csv(results_dir("coarse") / "foot_range_boundaries.csv").rows;
  ASSERT_EQ(summary["cases"].size(), 6u);
  int compared = 0;
  for (const auto& c : summary["cases"]) {
    const Geometry g{c["d"].get<double>(), c["xi"].get<double>(), c["gamma1"].get<double>(),
                     c["gamma2"].get<double>()};
    const int index = c["index"].get<int>();
    for (int k = 0; k < 24; ++k) {
      const double theta4_deg = 15.0 * k;
      const std::vector<Boundary> reference = closed_form_boundaries(g, theta4_deg * kDeg);
      size_t ends = 0;
      for (const auto& row : rows) {
        if (static_cast<int>(row[0]) != index || std::abs(row[1] / kDeg - theta4_deg) > 1e-9) continue;
        for (int end = 0; end < 2; ++end) {
          ++ends;
          const double theta3_deg = row[3 + end] / kDeg;
          const int kind = static_cast<int>(row[5 + end]);
          double best = 1e9;
          int best_kind = -1;
          for (const Boundary& b : reference) {
            const double diff = std::abs(std::remainder(theta3_deg - b.theta3 / kDeg, 360.0));
            if (diff < best) best = diff, best_kind = b.kind;
          }
          EXPECT_LT(best, 1e-6) << c["case"] << " theta4 " << theta4_deg << " theta3 " << theta3_deg;
          EXPECT_EQ(kind, best_kind) << c["case"] << " theta4 " << theta4_deg << " theta3 " << theta3_deg;
          ++compared;
        }
      }
      EXPECT_EQ(ends, reference.size()) << c["case"] << " theta4 " << theta4_deg;
    }
  }
  EXPECT_GT(compared, 280);
}

// The numbers the seed and models.md state, from the same run.
TEST(FootRange, SummaryAgainstSeedStatements) {
  const nlohmann::json& s = coarse_summary();
  const auto& cases = s["cases"];
  ASSERT_EQ(cases[0]["case"], "upright_physiological");
  ASSERT_EQ(cases[1]["case"], "upright_seed_compatible");
  ASSERT_EQ(cases[5]["case"], "recumbent_seed_compatible");
  // models.md: upright physiological, the foot pitches down by about 20 to 65
  // deg depending on the crank angle (the smallest physical theta3; 19.73 deg
  // at 232 deg and 67.47 deg at 42 deg on a 2 deg crank grid).
  EXPECT_NEAR((cases[0]["lower_bound"]["min"].get<double>() / kDeg), 20, 1.0);
  EXPECT_NEAR((cases[0]["lower_bound"]["max"].get<double>() / kDeg), 66, 2.0);
  // Seed 3.4: the upright physical range is about [-90, 180] deg (ours at the
  // seed-compatible range: [-85.6, 184.4] on a 2 deg crank grid; the lowest
  // point is a cusp at 186 deg, so a 15 deg grid sees less of it).
  EXPECT_GT((cases[1]["theta3_span"][0].get<double>() / kDeg), -90);
  EXPECT_LT((cases[1]["theta3_span"][0].get<double>() / kDeg), -60);
  EXPECT_NEAR((cases[1]["theta3_span"][1].get<double>() / kDeg), 183, 3.0);
  // Seed 3.2: a fixed upright foot cannot stay above the horizontal; 10 deg
  // (its optimal fixed angle) is feasible at the seed-compatible range and
  // not at the physiological one.
  EXPECT_FALSE(cases[1]["fixed_above_horizontal_feasible"].get<bool>());
  EXPECT_TRUE(cases[1]["fixed_theta3_check"]["feasible_whole_revolution"].get<bool>());
  EXPECT_FALSE(cases[0]["fixed_theta3_check"]["feasible_whole_revolution"].get<bool>());
  // Seed 4.2: recumbent, the foot is mostly above the horizontal.
  EXPECT_TRUE(cases[5]["fixed_above_horizontal_feasible"].get<bool>());
  // Seed 3.2: upright, the range is narrowest near TDC (90 deg), widest near
  // BDC (270 deg); seed 4.2: recumbent, narrowest near 0, widest near 180.
  EXPECT_NEAR((cases[0]["width"]["min_at_theta4"].get<double>() / kDeg), 90, 20);
  EXPECT_NEAR((cases[0]["width"]["max_at_theta4"].get<double>() / kDeg), 270, 20);
  EXPECT_NEAR((cases[4]["width"]["min_at_theta4"].get<double>() / kDeg), 20, 25);
  EXPECT_NEAR((cases[4]["width"]["max_at_theta4"].get<double>() / kDeg), 200, 25);
  // The right foot's range is the left foot's 180 deg of crank later.
  EXPECT_LT(s["right_leg_symmetry_max_diff"].get<double>() / kDeg, 1e-9);
  // The walk toward a fold got within 1e-9 rad of it.
  EXPECT_LT(s["fold_unresolved"].get<double>(), 1e-9);
}

// compute_foot_range without files, on a 90 deg crank grid: six cases in the
// order of docs/studies/foot_range.md, and every arc end of every case at
// every crank angle a boundary of the closed form within 1e-6 deg, of the
// same kind (the arcs as compute returns them, before any window or file).
TEST(FootRange, ComputeArcsMatchClosedForm) {
  studies::FootRangeOptions options;
  options.step_deg = 90;
  const studies::FootRangeResult r =
      studies::compute_foot_range(biodyn::Model(biodyn::find_model("bicycle_3dof")), {}, options);
  ASSERT_EQ(r.crank_steps, 4);
  ASSERT_EQ(r.cases.size(), 6u);
  EXPECT_EQ(r.cases[0].name, "upright_physiological");
  EXPECT_EQ(r.cases[5].name, "recumbent_seed_compatible");
  int compared = 0;
  for (const studies::FootRangeCase& c : r.cases) {
    const auto& p = c.model;
    const Geometry g{p.parameters()[p.parameter_index("d")], p.parameters()[p.parameter_index("xi")],
                     p.parameters()[p.parameter_index("gamma1")], p.parameters()[p.parameter_index("gamma2")]};
    ASSERT_EQ(c.arcs.size(), 4u);
    for (int k = 0; k < 4; ++k) {
      const std::vector<Boundary> reference = closed_form_boundaries(g, k * 90 * kDeg);
      size_t ends = 0;
      for (const studies::FootArc& arc : c.arcs[k])
        for (const auto& [theta3, kind] : {std::pair{arc.min, arc.min_kind}, std::pair{arc.max, arc.max_kind}}) {
          if (kind == studies::FootBound::kNone) continue;
          ++ends;
          double best = 1e9;
          int best_kind = -1;
          for (const Boundary& b : reference) {
            const double diff = std::abs(std::remainder(theta3 - b.theta3, 2 * kPi)) / kDeg;
            if (diff < best) best = diff, best_kind = b.kind;
          }
          EXPECT_LT(best, 1e-6) << c.name << " theta4 " << k * 90;
          EXPECT_EQ(static_cast<int>(kind), best_kind) << c.name << " theta4 " << k * 90;
          ++compared;
        }
      EXPECT_EQ(ends, reference.size()) << c.name << " theta4 " << k * 90;
    }
  }
  EXPECT_GT(compared, 20);
  EXPECT_LT(r.symmetry / kDeg, 1e-9);
  EXPECT_LT(r.unresolved, 1e-9);
}

// The user's parameters reach all six cases and win over the case presets;
// the user's presets are overridden by the cases' own (the raised seat is
// the upright one with d = 0.8 m).
TEST(FootRange, UserParametersApplyToEveryCase) {
  studies::StudyArgs args;
  args.options = {{"step", 90}};
  args.preset = "recumbent";
  args.parameters = {{"l3", 0.19}};
  const nlohmann::json s = run_study("parameters", args);
  for (const auto& c : s["cases"]) {
    EXPECT_NE(c["changed_parameters"].get<std::string>().find("l3 = 0.19"), std::string::npos) << c["case"];
    EXPECT_NEAR(c["xi"].get<double>() / kDeg, c["seat"] == "recumbent" ? 20 : 85, 1e-9) << c["case"];
  }
}

// gamma1 >= gamma2 is refused by the model's parameter check in one line
// naming it; unknown and out-of-range options are refused in one line.
TEST(FootRange, BadInputGivesOneLineErrors) {
  auto message = [](const studies::StudyArgs& args) -> std::string {
    try {
      run_study("bad", args);
    } catch (const biodyn::Error& e) {
      return e.what();
    }
    return "";
  };
  studies::StudyArgs gamma;
  gamma.parameters = {{"gamma1", 150 * kDeg}};  // gamma2 stays 140 deg
  const std::string range = message(gamma);
  EXPECT_NE(range.find("gamma1 < gamma2"), std::string::npos) << range;
  EXPECT_NE(range.find("gamma1 = 150 deg"), std::string::npos) << range;
  EXPECT_EQ(range.find('\n'), std::string::npos) << range;

  studies::StudyArgs unknown;
  unknown.options = {{"theta3", 10}};
  const std::string option = message(unknown);
  EXPECT_NE(option.find("unknown option 'theta3'"), std::string::npos) << option;
  EXPECT_NE(option.find("fixed_theta3"), std::string::npos) << option;

  studies::StudyArgs step;
  step.options = {{"step", 0}};
  const std::string bad_step = message(step);
  EXPECT_NE(bad_step.find("step must be"), std::string::npos) << bad_step;
  EXPECT_EQ(bad_step.find('\n'), std::string::npos) << bad_step;
}

}  // namespace
