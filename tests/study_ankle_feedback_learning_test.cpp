// Checks of the ankle_feedback_learning study (seed 001, section 3.6,
// Table 3.1): the revolution time of a fixed schedule against a separate
// integration made here (one CVODE run through the switches with the
// torques from a callback, no restarts, no ScheduledInputs or Feedback), the
// energy balance, that the PD feedback holds the ankles (and that without it
// they drift), that a searched optimum is a local minimum under +-1 deg
// moves of each switch angle, and the errors on bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "biodyn/error.hpp"
#include "biodyn/simulate.hpp"
#include "biodyn/analysis/study.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/analysis/studies/ankle_feedback_learning.hpp"

namespace {

namespace fs = std::filesystem;
namespace studies = biodyn::studies;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;
// The starts' optima (deg): the revolution time is flat near its minimum (a
// switch moved by 1 deg costs 1e-6 to 4e-6 s), so the searched angles agree
// to a few degrees across starts, and to about 0.01 deg between mirrored
// starts, whose times agree to the search's tolerance.
constexpr double kStartAngleTolerance = 5;
constexpr double kMirrorAngleTolerance = 0.05;
constexpr double kMirrorTimeTolerance = 1e-6;

using Options = std::map<std::string, double>;

nlohmann::json run_study(const Options& options) {
  const fs::path dir = fs::temp_directory_path() / ("biodyn_study_ankle_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  studies::StudyArgs args;
  args.results_dir = dir.string();
  args.quiet = true;
  args.options = options;
  std::ifstream in(studies::run_study(studies::find_study("ankle_feedback_learning"), args));
  return nlohmann::json::parse(in);
}

// Row 4's ankle control, the windows near the searched optimum.
const Options kSchedule = {{"start", 0},    {"hip_on", 121},  {"hip_off", 301}, {"knee_on", 84},
                           {"knee_off", 264}, {"kp", 100}, {"kv", 100}, {"target", 50}};

double window(double x, double on, double off) {
  return std::fmod(std::fmod(x - on, 2 * kPi) + 2 * kPi, 2 * kPi) < off - on ? 1.0 : -1.0;
}

struct Independent {
  double time = NAN, ankle_deviation = 0;
};

// One CVODE run from rest to theta4 = start + 360 deg, the bang-bang
// torques and the PD law written out here; the integrator meets each switch
// as a discontinuity inside a step and is held to small steps to pass it.
Independent independent_revolution(const Options& o) {
  const biodyn::Model model = studies::configured_model("bicycle_3dof", studies::StudyArgs{});
  const double U = 10, kp = o.at("kp"), kv = o.at("kv"), target = o.at("target") * kDeg;
  const double hip_on = o.at("hip_on") * kDeg, hip_off = o.at("hip_off") * kDeg;
  const double knee_on = o.at("knee_on") * kDeg, knee_off = o.at("knee_off") * kDeg;
  const int q3l = model.coordinate_index("theta3_l"), q3r = model.coordinate_index("theta3_r");
  const int q4 = model.coordinate_index("theta4");
  const int al = model.input_index("u_al"), ar = model.input_index("u_ar"), hl = model.input_index("u_hl"),
            hr = model.input_index("u_hr"), kl = model.input_index("u_kl"), kr = model.input_index("u_kr");
  const biodyn::CallbackInputs inputs([&](double, const biodyn::Model&, const biodyn::Data& d, double* u) {
    const double x = d.q[q4];
    u[hl] = U * window(x, hip_on, hip_off);
    u[hr] = -u[hl];
    u[kl] = U * window(x, knee_on, knee_off);
    u[kr] = -u[kl];
    u[al] = kp * (target - d.q[q3l]) - kv * d.qd[q3l];
    u[ar] = kp * (target - d.q[q3r]) - kv * d.qd[q3r];
  });
  biodyn::Simulator sim(model, inputs, {1e-11, 1e-13, 2e-4, 2000000});
  double q0[3], rest[3] = {0, 0, 0};
  q0[model.independent_position("theta3_l")] = target;
  q0[model.independent_position("theta3_r")] = target;
  q0[model.independent_position("theta4")] = o.at("start") * kDeg;
  sim.reset(0.0, q0, rest);
  sim.set_events({{"revolution", biodyn::Event::Source::kCoordinate, q4, o.at("start") * kDeg + 2 * kPi, +1, true}});
  Independent r;
  const double end = sim.run(3.0, 0.0, [&](double, biodyn::Data& d) {
    r.ankle_deviation = std::max({r.ankle_deviation, std::abs(d.q[q3l] - target), std::abs(d.q[q3r] - target)});
  });
  if (!sim.fired().empty()) r.time = end;
  return r;
}

TEST(AnkleFeedbackLearning, RevolutionTimeMatchesAnIndependentIntegration) {
  const nlohmann::json s = run_study(kSchedule);
  ASSERT_TRUE(s["completed"].get<bool>());
  const Independent ref = independent_revolution(kSchedule);
  ASSERT_FALSE(std::isnan(ref.time));
  // The callback run passes each switch inside a step: its error is about
  // max_step times the tolerance on the event, far below 1e-5 s.
  EXPECT_NEAR(s["time"].get<double>(), ref.time, 1e-5);
  EXPECT_GT(s["time"].get<double>(), 0.3);
  EXPECT_LT(s["time"].get<double>(), 1.5);
  // The ankles' largest excursion, from the study's samples and from here.
  EXPECT_NEAR(s["ankle_max_deviation"].get<double>(), ref.ankle_deviation, 0.05 * kDeg);
  // Energy: the work of all six torques (PD ankles included) is the change
  // of T + V.
  EXPECT_LT(std::abs(s["energy_residual"].get<double>()), 1e-8 * std::abs(s["work"].get<double>()) + 1e-9);
}

// u_a is conjugate to phi = pi - theta2 + theta3; its force on theta3 is
// u_a dphi/dtheta3, and dphi/dtheta3 > 0 all along, so the feedback holds the
// ankles; without it they swing far.
TEST(AnkleFeedbackLearning, FeedbackHoldsTheAnkles) {
  Options held = kSchedule, free = kSchedule;
  held["time_limit"] = free["time_limit"] = 0.1;
  free["kp"] = free["kv"] = 0;
  const nlohmann::json a = run_study(held), b = run_study(free);
  EXPECT_GT(a["ankle_gain_range"][0].get<double>(), 0.5);
  EXPECT_LT(a["ankle_max_deviation"].get<double>(), 5 * kDeg);
  EXPECT_GT(b["ankle_max_deviation"].get<double>(), 5 * a["ankle_max_deviation"].get<double>());
}

TEST(AnkleFeedbackLearning, SearchedOptimumIsALocalMinimum) {
  const nlohmann::json s = run_study({{"rows", 4}, {"starts", 1}});
  const nlohmann::json& best = s["rows"][0]["per_start"][0];
  ASSERT_TRUE(best["completed"].get<bool>());
  const double time = best["time"].get<double>();
  EXPECT_LT(best["ankle_max_deviation"].get<double>(), 5 * kDeg);
  Options o = {{"start", 0}, {"kp", 100}, {"kv", 100}, {"target", 50}};
  o["hip_on"] = best["hip"]["extension_from"].get<double>() / kDeg;
  o["hip_off"] = best["hip"]["extension_to"].get<double>() / kDeg;
  o["knee_on"] = best["knee"]["extension_from"].get<double>() / kDeg;
  o["knee_off"] = best["knee"]["extension_to"].get<double>() / kDeg;
  // The study reports angles in [0, 360): the window ends after its start.
  if (o["hip_off"] < o["hip_on"]) o["hip_off"] += 360;
  if (o["knee_off"] < o["knee_on"]) o["knee_off"] += 360;
  EXPECT_NEAR(run_study(o)["time"].get<double>(), time, 1e-9);
  for (auto* key : {"hip_on", "hip_off", "knee_on", "knee_off"})
    for (double shift : {-1.0, 1.0}) {
      Options moved = o;
      moved[key] += shift;
      const nlohmann::json m = run_study(moved);
      ASSERT_TRUE(m["completed"].get<bool>()) << key << shift;
      EXPECT_GT(m["time"].get<double>(), time - 1e-9) << key << " " << shift;
    }
}

// Issue 10: from 270 deg the search wrote NaN (no revolution found) and from
// 90 deg it settled on a 0.887 s schedule. Each start now also searches from
// the best of the other starts' optima (the switch angles are crank angles),
// so every start completes and all find one schedule: within a few degrees
// of the start at 0 deg's. The times differ between starts (from rest at
// 90 deg the crank starts near a dead centre), but the model's mirror
// symmetry (left and right legs swapped, right leg opposite) makes a start
// and the start half a turn later give the same time, with the switch
// angles mirrored (on' = off - 180 deg): an independent check of each
// search. The table says "completed" in its status column, never NaN.
TEST(AnkleFeedbackLearning, EveryStartFindsTheSameOptimum) {
  const nlohmann::json s = run_study({{"rows", 4}, {"starts", 4}});
  const nlohmann::json& starts = s["rows"][0]["per_start"];
  ASSERT_EQ(starts.size(), 4u);
  std::vector<std::array<double, 4>> x;  // hip on, off, knee on, off (deg)
  for (const auto& r : starts) {
    ASSERT_FALSE(r.contains("failure")) << r.dump();
    ASSERT_TRUE(r["completed"].get<bool>()) << r["theta4_0"];
    EXPECT_GT(r["perturbation_1deg_min_change"].get<double>(), 0) << r["theta4_0"];
    x.push_back({r["hip"]["extension_from"].get<double>() / kDeg, r["hip"]["extension_to"].get<double>() / kDeg,
                 r["knee"]["extension_from"].get<double>() / kDeg, r["knee"]["extension_to"].get<double>() / kDeg});
  }
  const auto angle = [](double a, double b) { return std::abs(std::remainder(a - b, 360.0)); };
  for (int k = 1; k < 4; ++k)
    for (int i = 0; i < 4; ++i) EXPECT_LT(angle(x[k][i], x[0][i]), kStartAngleTolerance) << "start " << k << " " << i;
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(starts[k]["time"].get<double>(), starts[k + 2]["time"].get<double>(), kMirrorTimeTolerance) << k;
    for (int j = 0; j < 2; ++j) {  // hip, knee: on' = off - 180, off' = on + 180
      EXPECT_LT(angle(x[k + 2][2 * j], x[k][2 * j + 1] - 180), kMirrorAngleTolerance) << k << " " << j;
      EXPECT_LT(angle(x[k + 2][2 * j + 1], x[k][2 * j] + 180), kMirrorAngleTolerance) << k << " " << j;
    }
  }
  std::ifstream in(fs::path(s["files"][0].get<std::string>()));
  const std::string table((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(table.find("NaN"), std::string::npos) << table;
  EXPECT_NE(table.find(",status\n"), std::string::npos) << table;
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 5) << table;
  size_t completed = 0;
  for (size_t at = table.find(",completed\n"); at != std::string::npos; at = table.find(",completed\n", at + 1)) ++completed;
  EXPECT_EQ(completed, 4u) << table;
}

TEST(AnkleFeedbackLearning, BadInputIsAnError) {
  EXPECT_THROW(run_study({{"rows", 5}}), biodyn::Error);
  EXPECT_THROW(run_study({{"threads", -2}}), biodyn::Error);
  Options negative = kSchedule;
  negative["kp"] = -1;
  EXPECT_THROW(run_study(negative), biodyn::Error);
  Options missing = kSchedule;
  missing.erase("target");
  EXPECT_THROW(run_study(missing), biodyn::Error);
}

}  // namespace

// ----- the compute half, called directly (no files) ---------------------------

namespace {

// Row 4 from theta4_0 = 0 against docs/studies/ankle_feedback_learning.md
// (0.640338 s; knee 84.48 / 264.01 deg, hip 120.92 / 300.68 deg; the search
// settles the flat valley's angles to a few hundredths of a degree).
TEST(AnkleFeedbackLearningCompute, RowFourFromZeroGivesTheDocumentedOptimum) {
  const biodyn::Model model(biodyn::find_model("bicycle_3dof"));
  studies::AnkleOptions options;
  options.rows = {3};
  const studies::AnkleLearningResult result = studies::compute_ankle_feedback_learning(model, options);
  ASSERT_EQ(result.results.size(), 1u);
  ASSERT_EQ(result.results[0].size(), 1u);
  const studies::AnkleResult& r = result.results[0][0];
  ASSERT_TRUE(r.failure.empty()) << r.failure;
  ASSERT_TRUE(r.final.revolution.completed);
  EXPECT_EQ(studies::fastest(result.results[0]), &r);
  EXPECT_NEAR(r.final.revolution.time, 0.640338, 2e-6);
  const double documented[] = {120.92, 300.68, 84.48, 264.01};  // hip on, off, knee on, off
  for (int k = 0; k < 4; ++k)
    EXPECT_LT(std::abs(std::remainder(r.x[k] / kDeg - documented[k], 360.0)), 0.1) << k;
  EXPECT_GT(r.perturbation, 0);
  EXPECT_FALSE(r.seed_schedule.completed);  // the seed's angles do not turn the crank here
}

}  // namespace

namespace {

// Every row and start runs on any number of threads with the same results,
// to the last bit: the first round (each start's own searches) and the
// second (from the other starts' optima, which reads the first round's
// results only) are functions of their inputs.
TEST(AnkleFeedbackLearningCompute, TheFiguresDoNotDependOnTheThreads) {
  const biodyn::Model model(biodyn::find_model("bicycle_3dof"));
  studies::AnkleOptions options;
  options.rows = {3};
  options.starts = 2;
  options.threads = 1;
  const studies::AnkleLearningResult one = studies::compute_ankle_feedback_learning(model, options);
  options.threads = 2;
  const studies::AnkleLearningResult two = studies::compute_ankle_feedback_learning(model, options);
  EXPECT_EQ(one.threads, 1);
  EXPECT_EQ(two.threads, 2);
  ASSERT_EQ(one.results.size(), 1u);
  ASSERT_EQ(two.results.size(), 1u);
  ASSERT_EQ(one.results[0].size(), 2u);
  ASSERT_EQ(two.results[0].size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    const studies::AnkleResult &a = one.results[0][k], &b = two.results[0][k];
    EXPECT_EQ(a.failure, b.failure) << k;
    EXPECT_EQ(a.x, b.x) << k;
    EXPECT_EQ(a.evaluations, b.evaluations) << k;
    EXPECT_EQ(a.final.revolution.time, b.final.revolution.time) << k;
    EXPECT_EQ(a.perturbation, b.perturbation) << k;
    EXPECT_TRUE(a.final.revolution.completed) << k;
  }
}

}  // namespace
