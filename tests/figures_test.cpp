// Published figures held at the strength the text states: each test runs the
// command written beside the figure (a study's default run, or the
// configuration named here where the default is slow) and checks the
// figures to the digits printed in README.md, docs/results.md and
// docs/studies/*.md. The table at the end of docs/results.md maps every
// figure to the test that holds it; the studies' own tests
// (study_<name>_test.cpp) check them against independent computations.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "study_test_helpers.hpp"

namespace {

using study_test::Options;

double num(const nlohmann::json& j) { return j.get<double>(); }

// `biodyn study feedback_linearization` (default: sweep of the fixed ankle
// angle, 1 deg grid refined, 800 Simpson steps): docs/results.md "Sections
// 3.7, 3.8, 4.4" and docs/studies/feedback_linearization.md (b).
TEST(Figures, FeedbackLinearizationOptimalFixedAnkles) {
  const nlohmann::json j = study_test::run("feedback_linearization", "default", {});
  const struct {
    const char* seat;
    double angle, effort;
  } optima[] = {{"upright", 118.72, 103.99}, {"raised", 105.56, 75.04}, {"recumbent", 85.02, 110.59}};
  for (const auto& o : optima) {
    const auto& optimum = j["effort"][o.seat]["optimum"];
    EXPECT_NEAR(num(optimum["theta3"]) * 180 / M_PI, o.angle, 0.005) << o.seat;
    EXPECT_NEAR(num(optimum["effort"]), o.effort, 0.005) << o.seat;
  }
  // The profile effort at 30 deg against SciPy's quad of the SymPy reference
  // (study_feedback_linearization_test.cpp has the script): relative
  // agreement 1.6e-10 upright and 3.4e-8 recumbent at the default 800 steps.
  EXPECT_LT(std::abs(num(j["profile"]["upright"]["effort"]) / 187.06746353395 - 1), 2e-10);
  EXPECT_LT(std::abs(num(j["profile"]["recumbent"]["effort"]) / 206.401113065157 - 1), 4e-8);
}

// `biodyn study rowing_steady_state` and the other guesses of its page's
// table (periods=1: the returns re-simulated after convergence, which do not
// change the search, are cut from 5 periods to 1). 3 of the 8 converge, all
// to the same orbit; the others end in a one-line error.
TEST(Figures, RowingSteadyStateNewtonAndGuesses) {
  const struct {
    Options guess;
    bool converges;
    int first_iterations, adjustment_iterations;
  } cases[] = {
      {{}, true, 5, 23},
      {{{"a0", -15}, {"a1", -3}, {"q1", 45}}, true, 11, 26},
      {{{"a0", -10}, {"a1", -10}}, true, 6, 24},
      {{{"a0", -10}, {"a1", -22}, {"q1", 48}, {"q1_rate", -0.8}}, false, 0, 0},
      {{{"a0", -14}, {"q1", 45}}, false, 0, 0},
      {{{"a0", -10}, {"a1", -20}}, false, 0, 0},
      {{{"q1", 40}}, false, 0, 0},
      {{{"q1", 60}}, false, 0, 0},
  };
  int converged = 0;
  for (const auto& c : cases) {
    Options options = c.guess;
    options["periods"] = 1;
    std::string label;
    for (const auto& [key, value] : c.guess) label += key + "=" + std::to_string(value) + " ";
    if (!c.converges) {
      try {
        study_test::run("rowing_steady_state", "guesses", options);
        ADD_FAILURE() << label << "converged";
      } catch (const biodyn::Error& e) {
        EXPECT_NE(std::string(e.what()).find("no fixed point of the stroke map"), std::string::npos) << e.what();
      }
      continue;
    }
    const nlohmann::json j = study_test::run("rowing_steady_state", "guesses", options);
    ASSERT_TRUE(j["converged"].get<bool>()) << label;
    ++converged;
    EXPECT_EQ(j["first_fixed_point"]["newton"]["iterations"].get<int>(), c.first_iterations) << label;
    EXPECT_EQ(j["adjustment"]["newton_iterations"].get<int>(), c.adjustment_iterations) << label;
    EXPECT_EQ(j["adjustment"]["continuation_steps"].get<int>(), 3) << label;
    // All to the same orbit: T = -9.771722 - 22.101000 sin(2 pi t / 3) N m.
    EXPECT_NEAR(num(j["torque"]["a0"]), -9.771722, 5e-7) << label;
    EXPECT_NEAR(num(j["torque"]["a1"]), -22.101000, 5e-7) << label;
    EXPECT_NEAR(num(j["fixed_point"]["q1"]) * 180 / M_PI, 48.498362, 5e-7) << label;
    if (c.guess.empty()) {
      EXPECT_LT(num(j["adjustment"]["last_step"]["residual_norms"].back()), 1e-10);
      EXPECT_NEAR(num(j["fixed_point"]["q1_rate"]), -0.79147, 5e-6);
      EXPECT_NEAR(num(j["monodromy"]["multipliers_abs"][0]), 0.02357, 5e-6);
      EXPECT_NEAR(num(j["monodromy"]["multipliers_abs"][1]), 42.456, 5e-4);
    }
  }
  EXPECT_EQ(converged, 3);
}

// `biodyn study g_rank` (default): docs/results.md "Sections 3.7.1 and
// 4.4.1" and docs/studies/g_rank.md.
TEST(Figures, GRankDefaultCounts) {
  const nlohmann::json j = study_test::run("g_rank", "default", {});
  const auto& up = j["seats"]["upright"];
  const auto& rec = j["seats"]["recumbent"];
  EXPECT_EQ(up["local_searches"].get<int>(), 528);
  EXPECT_EQ(rec["local_searches"].get<int>(), 528);
  EXPECT_EQ(up["rank_deficient_points"].get<int>(), 528);
  EXPECT_EQ(rec["rank_deficient_points"].get<int>(), 527);
  EXPECT_EQ(up["searches_ending_at_an_interior_local_minimum"].get<int>(), 0);
  EXPECT_EQ(rec["searches_ending_at_an_interior_local_minimum"].get<int>(), 0);
  EXPECT_EQ(up["rank_deficient_inside_range"]["physiological"].get<int>(), 0);
  EXPECT_EQ(rec["rank_deficient_inside_range"]["physiological"].get<int>(), 0);
  EXPECT_EQ(up["rank_deficient_inside_range"]["seed_compatible"].get<int>(), 150);
  EXPECT_EQ(rec["rank_deficient_inside_range"]["seed_compatible"].get<int>(), 154);
}

// `biodyn study crew_timing` (curve=0, the single stroke) and `--set
// curve=1` (the steady stroke): docs/studies/crew_timing.md's table and
// docs/results.md's "cancel the steady stroke's to 1.8-3.7 % (the single
// stroke's to 13-19 %)" for evenly spread crews of 6 to 8.
TEST(Figures, CrewTimingTable) {
  const double table[7][8] = {
      // k, single: sync peak, sync RMS, best offset, best RMS; steady: sync RMS, best offset, best RMS
      {2, 161.2, 42.4, 0.97, 24.9, 19.5, 0.71, 5.82}, {3, 241.8, 63.6, 1.00, 22.7, 29.3, 0.50, 4.48},
      {4, 322.4, 84.8, 0.75, 20.4, 39.1, 0.38, 4.79}, {5, 402.9, 106.0, 0.60, 23.2, 48.8, 0.60, 4.15},
      {6, 483.5, 127.2, 0.50, 23.9, 58.6, 0.50, 2.15}, {7, 564.1, 148.4, 0.42, 24.1, 68.4, 0.42, 1.87},
      {8, 644.7, 169.6, 0.37, 22.7, 78.1, 0.37, 1.44}};
  const nlohmann::json single = study_test::run("crew_timing", "single", {});
  const nlohmann::json steady = study_test::run("crew_timing", "steady", {{"curve", 1}});
  for (int r = 0; r < 7; ++r) {
    const auto& row = table[r];
    const auto& s = single["crews"][r];
    const auto& p = steady["crews"][r];
    ASSERT_EQ(s["rowers"].get<int>(), row[0]);
    EXPECT_NEAR(num(s["synchronised"]["peak"]), row[1], 0.05) << row[0];
    EXPECT_NEAR(num(s["synchronised"]["rms"]), row[2], 0.05) << row[0];
    EXPECT_NEAR(num(s["smallest_rms"]["offset"]), row[3], 0.005) << row[0];
    EXPECT_NEAR(num(s["smallest_rms"]["rms"]), row[4], 0.05) << row[0];
    EXPECT_NEAR(num(p["synchronised"]["rms"]), row[5], 0.05) << row[0];
    EXPECT_NEAR(num(p["smallest_rms"]["offset"]), row[6], 0.005) << row[0];
    EXPECT_NEAR(num(p["smallest_rms"]["rms"]), row[7], 0.005) << row[0];
    if (row[0] >= 6) {
      const double single_ratio = num(s["smallest_rms"]["rms"]) / num(s["synchronised"]["rms"]);
      const double steady_ratio = num(p["smallest_rms"]["rms"]) / num(p["synchronised"]["rms"]);
      EXPECT_GE(single_ratio, 0.13) << row[0];
      EXPECT_LE(single_ratio, 0.19) << row[0];
      EXPECT_GE(steady_ratio, 0.018) << row[0];
      EXPECT_LE(steady_ratio, 0.037) << row[0];
    }
  }
  EXPECT_NEAR(num(single["one_rower"]["power_mean"]), 10.99, 0.005);
  EXPECT_NEAR(num(single["one_rower"]["power_peak"]), 80.6, 0.05);
  EXPECT_NEAR(num(single["one_rower"]["power_rms"]), 21.2, 0.05);
  EXPECT_NEAR(num(steady["one_rower"]["power_rms"]), 9.77, 0.005);
}

// `biodyn study ankle_g_contours --param d=0.8` (the raised seat, 10 deg
// grid): docs/results.md "Sections 3.4 and 4.3" and
// docs/studies/ankle_g_contours.md: zeros inside the physiological range at
// theta3 in [31.1, 41.6] deg, g down to -0.35; seed-compatible [30.0, 41.6].
TEST(Figures, AnkleGContoursRaisedSeatZeros) {
  const auto dir = study_test::results_dir("ankle_g_contours", "raised");
  std::filesystem::remove_all(dir);
  biodyn::studies::StudyArgs args;
  args.results_dir = dir.string();
  args.quiet = true;
  args.parameters = {{"d", 0.8}};
  std::ifstream in(biodyn::studies::run_study(biodyn::studies::find_study("ankle_g_contours"), args));
  const nlohmann::json j = nlohmann::json::parse(in);
  const auto& upright = j["seats"][0];
  ASSERT_EQ(upright["seat"], "upright");
  for (const char* f : {"g_3al", "g_3ar"}) {
    const auto& inside = upright["physiological"][f];
    EXPECT_GT(inside["zero_points_inside"].get<int>(), 0) << f;
    EXPECT_NEAR(num(inside["avoid_theta3_hull"][0]) * 180 / M_PI, 31.1, 0.05) << f;
    EXPECT_NEAR(num(inside["avoid_theta3_hull"][1]) * 180 / M_PI, 41.6, 0.05) << f;
    EXPECT_NEAR(num(inside["g_range_inside"][0]), -0.35, 0.005) << f;
    const auto& wide = upright["seed_compatible"][f];
    EXPECT_NEAR(num(wide["avoid_theta3_hull"][0]) * 180 / M_PI, 30.0, 0.05) << f;
    EXPECT_NEAR(num(wide["avoid_theta3_hull"][1]) * 180 / M_PI, 41.6, 0.05) << f;
  }
}

// `biodyn study extremal_angles`: Table 2.1 in docs/results.md (values and
// crank angles to the two decimals printed).
TEST(Figures, ExtremalAnglesTable) {
  const nlohmann::json j = study_test::run("extremal_angles", "default", {});
  const struct {
    const char* key;
    double value, crank;
  } table[] = {{"theta1_l_min", 11.41, 123.23}, {"theta1_l_max", 61.93, 299.05}, {"theta2_l_min", 104.32, 224.67},
               {"theta2_l_max", 148.90, 39.85},  {"knee_l_min", 60.44, 85.00},    {"knee_l_max", 129.79, 265.00}};
  for (const auto& row : table) {
    EXPECT_NEAR(num(j["extrema"][row.key]["value"]) * 180 / M_PI, row.value, 0.005) << row.key;
    EXPECT_NEAR(num(j["extrema"][row.key]["crank"]) * 180 / M_PI, row.crank, 0.005) << row.key;
  }
}

// `biodyn study equilibria`: docs/results.md "Figure 2.2".
TEST(Figures, EquilibriaUprightAndRecumbent) {
  const nlohmann::json j = study_test::run("equilibria", "default", {});
  const struct {
    const char* seat;
    double stable[2], unstable[2];
  } seats[] = {{"upright", {39.17, 219.17}, {124.51, 304.51}}, {"recumbent", {162.00, 342.00}, {73.64, 253.64}}};
  for (const auto& s : seats)
    for (int k = 0; k < 2; ++k) {
      EXPECT_NEAR(num(j[s.seat]["stable_theta4"][k]) * 180 / M_PI, s.stable[k], 0.005) << s.seat;
      EXPECT_NEAR(num(j[s.seat]["unstable_theta4"][k]) * 180 / M_PI, s.unstable[k], 0.005) << s.seat;
    }
  EXPECT_EQ(j["equilibria_per_seat"]["fewest"].get<int>(), 4);
  EXPECT_EQ(j["equilibria_per_seat"]["most"].get<int>(), 4);
}

// `biodyn study foot_range`: docs/results.md "Figures 3.2 and 4.1".
TEST(Figures, FootRangeUpright) {
  const nlohmann::json j = study_test::run("foot_range", "default", {});
  const auto& physiological = j["cases"][0];
  const auto& seed = j["cases"][1];
  ASSERT_EQ(physiological["case"], "upright_physiological");
  ASSERT_EQ(seed["case"], "upright_seed_compatible");
  EXPECT_NEAR(num(seed["theta3_span"][0]) * 180 / M_PI, -85.6, 0.05);
  EXPECT_NEAR(num(seed["theta3_span"][1]) * 180 / M_PI, 184.4, 0.05);
  EXPECT_NEAR(num(physiological["theta3_span"][0]) * 180 / M_PI, 19.7, 0.05);
  EXPECT_NEAR(num(physiological["theta3_span"][1]) * 180 / M_PI, 112.8, 0.05);
  EXPECT_NEAR(num(physiological["lower_bound"]["max"]) * 180 / M_PI, 67.5, 0.05);
  EXPECT_FALSE(physiological["fixed_theta3_check"]["feasible_whole_revolution"].get<bool>());
  EXPECT_TRUE(seed["fixed_theta3_check"]["feasible_whole_revolution"].get<bool>());
  EXPECT_DOUBLE_EQ(num(j["fixed_theta3"]), 10.0 * M_PI / 180);
}

// `biodyn study ankle_g_contours` (10 deg grid) and `--set step=2`: the
// counts of docs/studies/ankle_g_contours.md and its table "Beside the seed"
// (from the 2 deg grid).
TEST(Figures, AnkleGContoursGrids) {
  const nlohmann::json coarse = study_test::run("ankle_g_contours", "default", {});
  EXPECT_EQ(coarse["configurations"].get<int>(), 19998);
  EXPECT_EQ(coarse["zero_points"].get<int>(), 1012);
  EXPECT_LT(num(coarse["max_abs_g_at_zero_points"]), 2.7e-10);
  const nlohmann::json j = study_test::run("ankle_g_contours", "fine", {{"step", 2}});
  EXPECT_EQ(j["configurations"].get<int>(), 499554);
  EXPECT_EQ(j["zero_points"].get<int>(), 5012);
  const auto& upright = j["seats"][0];
  const auto& recumbent = j["seats"][1];
  ASSERT_EQ(recumbent["seat"], "recumbent");
  for (const char* f : {"g_3al", "g_3ar"}) {
    EXPECT_EQ(upright["physiological"][f]["zero_points_inside"].get<int>(), 0) << f;
    EXPECT_EQ(recumbent["physiological"][f]["zero_points_inside"].get<int>(), 0) << f;
    EXPECT_NEAR(num(recumbent["physiological"][f]["g_range_inside"][0]), 3.97, 0.005) << f;
    const auto& sliver = upright["seed_compatible"][f];
    EXPECT_NEAR(num(sliver["avoid_theta3_hull"][0]) * 180 / M_PI, -36.6, 0.05) << f;
    EXPECT_NEAR(num(sliver["avoid_theta3_hull"][1]) * 180 / M_PI, -10.1, 0.05) << f;
    // the left foot's sliver at theta4 in [227, 310] deg, the right foot's half a turn away
    const double shift = std::string(f) == "g_3al" ? 0 : -180;
    EXPECT_NEAR(num(sliver["at_theta4_intervals"][0][0]) * 180 / M_PI, 227 + shift, 0.5) << f;
    EXPECT_NEAR(num(sliver["at_theta4_intervals"][0][1]) * 180 / M_PI, 310 + shift, 0.5) << f;
    const auto& wide = recumbent["seed_compatible"][f];
    EXPECT_NEAR(num(wide["avoid_theta3_hull"][0]) * 180 / M_PI, -102.2, 0.05) << f;
    EXPECT_NEAR(num(wide["avoid_theta3_hull"][1]) * 180 / M_PI, -75.1, 0.05) << f;
    EXPECT_NEAR(num(wide["g_range_inside"][0]), -1.04, 0.005) << f;
  }
}

}  // namespace
