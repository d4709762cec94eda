// Checks of the crew_timing study (seed 000, "Analyzing the Effect of
// Timing"): synchronised crews are k times one rower, the mean power does
// not depend on the offsets, and the RMS fluctuation of a crew of two
// against an independent computation: one rower's stroke integrated here
// with the Simulator directly at rtol 1e-12, sampled ten times finer, the
// two shifted curves summed and the integrals of S and S^2 taken by
// Simpson's rule on each piece where S is smooth.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "biodyn/analysis/studies/crew_timing.hpp"
#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/simulate.hpp"
#include "study_test_helpers.hpp"

namespace {

namespace fs = std::filesystem;
using study_test::Options;
constexpr double kPi = 3.14159265358979323846;
constexpr double kPeriod = 3.0;

// Rows of a CSV (after the header).
std::vector<std::vector<double>> read_rows(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

// Simpson's rule over samples f[0..n] at step h (n even).
double simpson(const std::vector<double>& f, double h) {
  const size_t n = f.size() - 1;
  EXPECT_EQ(n % 2, 0u);
  double s = f.front() + f.back();
  for (size_t i = 1; i < n; ++i) s += (i % 2 ? 4 : 2) * f[i];
  return s * h / 3;
}

TEST(CrewTiming, SynchronisedIsKTimesOneAndTheMeanDoesNotMove) {
  const nlohmann::json j = study_test::run("crew_timing", "default", {});
  const auto& one = j["one_rower"];
  for (const auto& crew : j["crews"]) {
    const int k = crew["rowers"];
    EXPECT_NEAR(crew["synchronised"]["peak"].get<double>(), k * one["power_peak"].get<double>(), 1e-9);
    EXPECT_NEAR(crew["synchronised"]["rms"].get<double>(), k * one["power_rms"].get<double>(), 1e-9);
    // Spreading the crew lowers the fluctuation.
    EXPECT_LT(crew["smallest_rms"]["rms"].get<double>(), 0.7 * crew["synchronised"]["rms"].get<double>());
  }
  for (const auto& row : read_rows(study_test::results_dir("crew_timing", "default") / "crew_timing_fluctuation.csv"))
    EXPECT_NEAR(row[3], row[0] * one["power_mean"].get<double>(), 1e-9) << "k = " << row[0] << ", d = " << row[1];
  for (const auto& row : read_rows(study_test::results_dir("crew_timing", "default") / "crew_timing_one_rower.csv"))
    EXPECT_NEAR(row[2], 8 * row[1], 1e-9 * (1 + std::abs(row[2])));
}

TEST(CrewTiming, FluctuationMatchesAnIndependentIntegration) {
  const nlohmann::json j = study_test::run("crew_timing", "two", {{"max_rowers", 2}, {"offset_step", 0.5}});
  const double T0 = j["one_rower"]["T0"], zero = j["one_rower"]["t_zero"];
  // One stroke from rest at the catch, P(t) = m3 q3'' q3' every h.
  const biodyn::Model model(biodyn::find_model("rowing_legs"));
  const int input = model.input_index("T_knee"), q3 = model.coordinate_index("q3");
  const double m3 = model.parameters()[model.parameter_index("m3")];
  const biodyn::CallbackInputs inputs(
      [&](double t, const biodyn::Model&, const biodyn::Data&, double* u) { u[input] = T0 * (1 - t / zero); });
  biodyn::Simulator sim(model, inputs, {1e-12, 1e-14});
  const double catch_q1 = 66.6 * kPi / 180, rest = 0;
  sim.reset(0.0, &catch_q1, &rest);
  const int n = 30000;  // samples per period
  const double h = kPeriod / n;
  std::vector<double> power;
  sim.run(kPeriod, h, [&](double, biodyn::Data& d) { power.push_back(m3 * d.qdd[q3] * d.qd[q3]); });
  ASSERT_EQ(power.size(), static_cast<size_t>(n + 1));  // 0, h, ..., P
  // Crew of two, the second 1 s later: S(t) = P(t) + P(t - 1 + 3) on [0, 1),
  // P(t) + P(t - 1) on [1, 3]; each piece smooth (P jumps only at the period).
  const int shift = n / 3;
  std::vector<double> s1, s1sq, s2, s2sq;
  for (int i = 0; i <= shift; ++i) {
    const double s = power[i] + power[i - shift + n];
    s1.push_back(s), s1sq.push_back(s * s);
  }
  for (int i = shift; i <= n; ++i) {
    const double s = power[i] + power[i - shift];
    s2.push_back(s), s2sq.push_back(s * s);
  }
  const double mean = (simpson(s1, h) + simpson(s2, h)) / kPeriod;
  const double rms = std::sqrt((simpson(s1sq, h) + simpson(s2sq, h)) / kPeriod - mean * mean);
  double study_rms = NAN, study_mean = NAN;
  for (const auto& row : read_rows(study_test::results_dir("crew_timing", "two") / "crew_timing_fluctuation.csv"))
    if (row[0] == 2 && std::abs(row[1] - 1.0) < 1e-12) study_rms = row[6], study_mean = row[3];
  ASSERT_FALSE(std::isnan(study_rms)) << "no row for k = 2, d = 1 s";
  // The study sums 3000 cell averages (the trapezoid rule on each smooth
  // piece, error about dt^2/12 |P''|): observed 3e-7 relative for both. A
  // study that summed the point samples instead (the jump of P at the
  // period, 80 W, then costs about J dt / 2) is off by 1.2e-3.
  EXPECT_NEAR(study_mean, mean, 2e-6 * mean);
  EXPECT_NEAR(study_rms, rms, 2e-6 * rms);
  EXPECT_GT(rms, 1.0);
}

// The steady stroke is periodic: the slider's kinetic energy comes back, so
// its power has zero mean, the synchronised crew is still k times one rower,
// and evenly spread crews of 6 to 8 cancel most of the fluctuation.
TEST(CrewTiming, SteadyStrokeHasZeroMeanPower) {
  const nlohmann::json j = study_test::run("crew_timing", "steady", {{"curve", 1}});
  const auto& one = j["one_rower"];
  EXPECT_NEAR(one["power_mean"].get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(one["stroke_work"].get<double>(), 0.0, 1e-6);
  EXPECT_GT(one["power_rms"].get<double>(), 1.0);
  for (const auto& crew : j["crews"]) {
    const int k = crew["rowers"];
    EXPECT_NEAR(crew["synchronised"]["rms"].get<double>(), k * one["power_rms"].get<double>(), 1e-9);
    if (k >= 6) {
      EXPECT_LT(crew["smallest_rms"]["rms"].get<double>(), 0.05 * crew["synchronised"]["rms"].get<double>());
    }
  }
}

TEST(CrewTiming, BadInputGivesOneLineErrors) {
  const std::pair<Options, std::string> cases[] = {
      {{{"max_rowers", 1}}, "max_rowers must be a whole number from 2 to 16"},
      {{{"samples", 10}}, "samples must be a whole number from 100"},
      {{{"offset_step", 0.0015}}, "offset_step must be a positive multiple of the sampling step 0.001 s"},
      {{{"ramp_zero", 1}}, "give both ramp_torque"},
      {{{"curve", 2}}, "curve must be 0 (the single stroke of rowing_stroke) or 1"},
      {{{"curve", 1}, {"ramp_zero", 1}}, "ramp_torque and ramp_zero are for curve=0"},
  };
  study_test::expect_one_line_errors("crew_timing", cases);
}

// The compute half alone, without files: two rowers in step have twice one
// rower's power (peak and RMS), and half a period apart the RMS falls.
TEST(CrewTiming, ComputeHalfWithoutFiles) {
  const biodyn::Model model(biodyn::find_model("rowing_legs"));
  const biodyn::studies::rowing::Rower rower(model);
  biodyn::studies::CrewTimingOptions options;
  options.samples = 300;
  options.max_rowers = 2;
  options.offset_step = 0.5;
  options.ramp = biodyn::studies::rowing::Ramp{4.4, 0.2822};
  const auto r = biodyn::studies::compute_crew_timing(rower, options);
  ASSERT_EQ(r.crews.size(), 1u);
  EXPECT_NEAR(r.crews[0].synchronised.rms, 2 * r.single.rms, 1e-9 * r.single.rms);
  EXPECT_NEAR(r.crews[0].synchronised.peak, 2 * r.single.peak, 1e-9 * r.single.peak);
  EXPECT_LT(r.crews[0].smallest_rms.rms, r.crews[0].synchronised.rms);
  EXPECT_EQ(r.table.size(), 4u);  // offsets 0, 0.5, 1, 1.5 s
  EXPECT_EQ(biodyn::studies::summed_power({1, 2, 3}, 2, 1), (std::vector<double>{4, 3, 5}));
}

}  // namespace
