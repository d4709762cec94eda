// Independent checks of the ankle_g_contours study (seed 001, sections 3.4
// and 4.3): its g-function values against the SymPy reference derivation of
// tests/independent/spec_models.py, a zero-contour point against a root of
// the reference, zero points as genuine sign changes of the runtime's
// g-matrix, its summary against the seed's statements, and its errors on
// bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/analysis/study.hpp"
#include "biodyn/analysis/studies/ankle_g_contours.hpp"
#include "study_test_helpers.hpp"

namespace {

namespace studies = biodyn::studies;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

// g_3al = G(theta3_l, u_al) and g_3'ar = G(theta3_r, u_ar) of the SymPy
// reference, produced with /usr/bin/python3 from tests/independent:
//
//   from spec_models import get_model
//   m = get_model('bicycle_3dof'); D = math.pi / 180
//   r = m.evaluate({'theta3_l': t3 * D, 'theta3_r': (t3 + delta) * D,
//                   'theta4': t4 * D}, {}, preset=None or 'recumbent')
//   r['G'][0, 0], r['G'][1, 1]                       # printed with %.17g
//
// at grid points of the study's grid for step = 20 deg, delta_step = 50 deg.
struct Reference {
  int seat;  // 0 upright, 1 recumbent
  double delta_deg, theta3_deg, theta4_deg, g_3al, g_3ar;
};
const Reference kReference[] = {
    {0, 0, 40, 100, 5.6853216983019967, 4.8984173650094469},      // phi_l 54.63, phi_r 79.82 deg
    {0, 0, -20, 260, -0.91459410818796016, 7.6297983200794874},   // inside the negative sliver
    {0, 50, 0, 280, 1.6402736529115496, 5.3703158149600529},      // phi_l 55.51, phi_r 67.33 deg
    {0, -50, 100, 200, 21.169584584066047, 6.9539087838133655},   // phi_l 170.43, phi_r 54.58 deg
    {1, 0, -20, 300, 7.1056884152445194, 9.5463052976993268},     // phi_l 54.75, phi_r 92.46 deg
    {1, 50, -80, 200, -0.42983482615463459, 7.082836352293663},   // inside the negative sliver
    {1, -50, 60, 40, 15.752332829998961, 9.0733820045028821},     // phi_l 195.75, phi_r 115.32 deg
};
// A root of the reference's g_3al along theta3 (= theta3_l = theta3_r) at
// theta4 = 280 deg, upright, by scipy.optimize.brentq on [-15, -5] deg with
// xtol 1e-13: g_3al there is 9e-16.
constexpr double kReferenceRootDeg = -10.347494649809576;

std::filesystem::path results_dir(const std::string& test) {
  return std::filesystem::temp_directory_path() / ("biodyn_study_ankle_g_contours_test_" + test + "_" + std::to_string(::getpid()));
}

nlohmann::json run_study(const std::string& test, studies::StudyArgs args) {
  const auto dir = results_dir(test);
  std::filesystem::remove_all(dir);
  args.results_dir = dir.string();
  args.quiet = true;
  std::ifstream in(studies::run_study(studies::find_study("ankle_g_contours"), args));
  return nlohmann::json::parse(in);
}

// One coarse run shared by the tests: a 20 deg grid and deltas -50, 0, 50.
const nlohmann::json& coarse_summary() {
  static const nlohmann::json summary = [] {
    studies::StudyArgs args;
    args.options = {{"step", 20}, {"delta_step", 50}};
    return run_study("coarse", args);
  }();
  return summary;
}

// The study's g-values on its grid agree with the SymPy reference to 1e-9
// relative (both close the loops to about 1e-14; the reference solves the
// augmented system in NumPy, the study uses the generated reduced kernels).
TEST(AnkleGContours, GridValuesMatchSympyReference) {
  coarse_summary();
  const auto rows = study_test::read_csv(results_dir("coarse") / "ankle_g_contours_grid.csv").rows;
  for (const Reference& r : kReference) {
    bool found = false;
    for (const auto& row : rows) {
      if (static_cast<int>(row[0]) != r.seat || std::abs(row[1] / kDeg - r.delta_deg) > 1e-9 ||
          std::abs(std::remainder(row[2] / kDeg - r.theta3_deg, 360.0)) > 1e-9 || std::abs(row[4] / kDeg - r.theta4_deg) > 1e-9)
        continue;
      found = true;
      EXPECT_NEAR(row[5], r.g_3al, 1e-9 * std::abs(r.g_3al)) << "seat " << r.seat << " theta3 " << r.theta3_deg;
      EXPECT_NEAR(row[6], r.g_3ar, 1e-9 * std::abs(r.g_3ar)) << "seat " << r.seat << " theta3 " << r.theta3_deg;
    }
    EXPECT_TRUE(found) << "seat " << r.seat << " delta " << r.delta_deg << " theta3 " << r.theta3_deg << " theta4 "
                       << r.theta4_deg;
  }
}

// The zero the study refined on the theta3 edge at theta4 = 280 deg (from
// the closed grid point at theta3 = 0 toward the fold, since the left leg
// cannot reach at theta3 = -20 deg) is the reference's root within 1e-6 deg.
TEST(AnkleGContours, ZeroPointMatchesSympyRoot) {
  coarse_summary();
  const auto zeros = study_test::read_csv(results_dir("coarse") / "ankle_g_contours_zeros.csv").rows;
  double best = 1e9;
  for (const auto& z : zeros)
    if (z[0] == 0 && z[1] == 0 && z[2] == 0 && z[7] == 0 && std::abs(z[5] / kDeg - 280) < 1e-9)
      best = std::min(best, std::abs(z[3] / kDeg - kReferenceRootDeg));
  EXPECT_LT(best, 1e-6);
}

// Every zero point has |g| below 1e-8 (rad/s^2 per N m; g is of order 1 to
// 30) in the runtime's g-matrix at that configuration, and g has opposite
// signs 1e-6 rad to either side along the edge it was found on.
TEST(AnkleGContours, ZeroPointsAreSignChanges) {
  coarse_summary();
  const auto zeros = study_test::read_csv(results_dir("coarse") / "ankle_g_contours_zeros.csv").rows;
  ASSERT_GT(zeros.size(), 20u);
  const biodyn::Model upright = biodyn::Model(biodyn::find_model("bicycle_3dof")).with_preset("upright");
  const biodyn::Model recumbent = upright.with_preset("recumbent");
  int checked = 0;
  for (size_t k = 0; k < zeros.size(); k += 7) {  // a spread of the points
    const auto& z = zeros[k];
    const biodyn::Model& model = z[0] == 0 ? upright : recumbent;
    biodyn::Data data(model);
    const int which = static_cast<int>(z[1]), direction = static_cast<int>(z[7]);
    const int row = model.independent_position(which == 0 ? "theta3_l" : "theta3_r");
    const int column = model.input_index(which == 0 ? "u_al" : "u_ar");
    auto g_at = [&](double offset) {
      std::array<double, 3> q{};
      q[model.independent_position("theta3_l")] = z[3] + (direction == 0 ? offset : 0);
      q[model.independent_position("theta3_r")] = z[4] + (direction == 0 ? offset : 0);
      q[model.independent_position("theta4")] = z[5] + (direction == 1 ? offset : 0);
      // The assembly path from the reference configuration may not reach
      // every configuration; the same one a turn of the feet away may.
      for (double turn : {0.0, -2 * kPi, 2 * kPi}) {
        std::array<double, 3> shifted = q;
        shifted[model.independent_position("theta3_l")] += turn;
        shifted[model.independent_position("theta3_r")] += turn;
        try {
          biodyn::assemble(model, data, shifted.data());
          biodyn::forward_dynamics(model, data);
          biodyn::compute_g_matrix(model, data);
          return data.g_matrix(row, column);
        } catch (const biodyn::Error&) {
        }
      }
      ADD_FAILURE() << "cannot assemble at zero point " << k;
      return 0.0;
    };
    EXPECT_LT(std::abs(g_at(0)), 1e-8) << "zero point " << k;
    EXPECT_LT(g_at(-1e-6) * g_at(1e-6), 0) << "zero point " << k;
    ++checked;
  }
  EXPECT_GT(checked, 3);
}

// The seed's statements beside ours. The seed finds zeros of the upright
// ankle g-functions over theta3 in about [5, 180] deg and none for the
// recumbent seat; here, both seats have g > 0 over the whole physiological
// range, and the zeros lie in a thin sliver next to the stretched leg, which
// the seed-compatible range reaches: theta3 in about [-37, -10] deg upright
// and [-102, -75] deg recumbent (2 deg grid). See docs/studies.
TEST(AnkleGContours, SummaryAgainstSeedStatements) {
  const nlohmann::json& s = coarse_summary();
  EXPECT_EQ(s["poles_discarded"].get<int>(), 0);
  EXPECT_EQ(s["configurations_unsolved"].get<int>(), 0);
  EXPECT_LT(s["max_abs_g_at_zero_points"].get<double>(), 1e-8);
  ASSERT_EQ(s["seats"].size(), 2u);
  for (const auto& seat : s["seats"])
    for (const char* g : {"g_3al", "g_3ar"}) {
      const auto& phys = seat["physiological"][g];
      EXPECT_EQ(phys["zero_points_inside"].get<int>(), 0) << seat["seat"] << " " << g;
      EXPECT_GT(phys["g_range_inside"][0].get<double>(), 3.0) << seat["seat"] << " " << g;
      const auto& seed = seat["seed_compatible"][g];
      ASSERT_GT(seed["zero_points_inside"].get<int>(), 0) << seat["seat"] << " " << g;
      const double lo = seed["avoid_theta3_hull"][0].get<double>() / kDeg;
      const double hi = seed["avoid_theta3_hull"][1].get<double>() / kDeg;
      if (seat["seat"] == "upright") {
        EXPECT_GT(lo, -40) << g;
        EXPECT_LT(hi, -5) << g;
      } else {
        EXPECT_GT(lo, -105) << g;
        EXPECT_LT(hi, -70) << g;
      }
    }
}

// --set theta3=DEG: both feet fixed over a revolution; inside the physical
// range (upright, physiological: theta3 in [67.5, 79.0] deg at every crank
// angle) the g-functions stay positive.
TEST(AnkleGContours, FixedFootProfile) {
  studies::StudyArgs args;
  args.options = {{"step", 30}, {"delta_step", 50}, {"theta3", 72}};
  const nlohmann::json s = run_study("profile", args);
  ASSERT_TRUE(s.contains("fixed_foot_profile"));
  EXPECT_GT(s["fixed_foot_profile"]["g_3al_range"][0].get<double>(), 0);
  EXPECT_GT(s["fixed_foot_profile"]["g_3ar_range"][0].get<double>(), 0);
  const auto rows = study_test::read_csv(results_dir("profile") / "ankle_g_contours_profile.csv").rows;
  EXPECT_EQ(rows.size(), 12u);
}

// compute_ankle_g_contours without files on the coarse grid (20 deg, deltas
// -50, 0, 50), upright and recumbent: the reference's g-values at its grid
// points to 1e-9 relative, every zero point |g| < 1e-8, and the zero the
// study refines at theta4 = 280 deg (delta 0, upright) the reference's root
// within 1e-6 deg; none inside the physiological range, as
// docs/studies/ankle_g_contours.md says.
TEST(AnkleGContours, ComputeMatchesSympyReference) {
  studies::AnkleGContoursOptions options;
  options.step_deg = 20;
  options.delta_step_deg = 50;
  const studies::AnkleGContoursResult r =
      studies::compute_ankle_g_contours(biodyn::Model(biodyn::find_model("bicycle_3dof")), {}, options);
  ASSERT_EQ(r.seats.size(), 2u);
  ASSERT_EQ(r.deltas.size(), 3u);
  for (const Reference& ref : kReference) {
    bool found = false;
    for (const studies::AnkleGGridPoint& p : r.grid) {
      if (p.seat != ref.seat || std::abs(p.delta / kDeg - ref.delta_deg) > 1e-9 ||
          std::abs(std::remainder(p.theta3_l / kDeg - ref.theta3_deg, 360.0)) > 1e-9 ||
          std::abs(p.theta4 / kDeg - ref.theta4_deg) > 1e-9)
        continue;
      found = true;
      EXPECT_NEAR(p.g[0], ref.g_3al, 1e-9 * std::abs(ref.g_3al));
      EXPECT_NEAR(p.g[1], ref.g_3ar, 1e-9 * std::abs(ref.g_3ar));
    }
    EXPECT_TRUE(found) << "seat " << ref.seat << " theta3 " << ref.theta3_deg << " theta4 " << ref.theta4_deg;
  }
  double best = 1e9;
  for (const studies::AnkleGZero& z : r.zeros) {
    EXPECT_LT(std::abs(z.g), 1e-8);
    EXPECT_FALSE(z.physical[0]);
    if (z.seat == 0 && z.which == 0 && z.delta == 0 && z.direction == 0 && std::abs(z.theta4 / kDeg - 280) < 1e-9)
      best = std::min(best, std::abs(z.theta3_l / kDeg - kReferenceRootDeg));
  }
  EXPECT_LT(best, 1e-6);
  EXPECT_EQ(r.poles, 0);
  EXPECT_EQ(r.unsolved, 0);
  EXPECT_FALSE(r.profile.has_value());
}

// A fixed foot angle outside the physical range, gamma1 >= gamma2, unknown
// and bad options: one-line errors naming what is wrong.
TEST(AnkleGContours, BadInputGivesOneLineErrors) {
  auto message = [](const studies::StudyArgs& args) -> std::string {
    try {
      run_study("bad", args);
    } catch (const biodyn::Error& e) {
      return e.what();
    }
    return "";
  };
  studies::StudyArgs fixed;
  fixed.options = {{"theta3", 10}};  // the seed's optimal angle: outside [70, 140] deg of phi upright
  const std::string outside = message(fixed);
  EXPECT_NE(outside.find("theta3 = 10 deg"), std::string::npos) << outside;
  EXPECT_NE(outside.find("crank angle theta4 = 0 deg"), std::string::npos) << outside;
  EXPECT_NE(outside.find("[59."), std::string::npos) << outside;  // the range there, theta3 in [59.56, 111.37] deg
  EXPECT_NE(outside.find("[70, 140] deg"), std::string::npos) << outside;
  EXPECT_EQ(outside.find('\n'), std::string::npos) << outside;

  studies::StudyArgs gamma;
  gamma.parameters = {{"gamma1", 150 * kDeg}};
  const std::string range = message(gamma);
  EXPECT_NE(range.find("gamma1 < gamma2"), std::string::npos) << range;
  EXPECT_EQ(range.find('\n'), std::string::npos) << range;

  studies::StudyArgs unknown;
  unknown.options = {{"stpe", 5}};
  EXPECT_NE(message(unknown).find("unknown option 'stpe'"), std::string::npos);

  studies::StudyArgs delta;
  delta.options = {{"delta_step", 7}};
  EXPECT_NE(message(delta).find("delta_step must divide 50"), std::string::npos);
}

}  // namespace
