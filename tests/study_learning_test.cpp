// Independent checks of the learning study (seed 001, sections 2.3 and 2.4):
// revolution times of fixed bang-bang schedules against a separate
// integration of the spec (SymPy reference model and SciPy, numbers pasted
// below with the script that made them), the searched optima against
// perturbations of their switch angles made here, the analytic rule's
// switch angles against the geometry of the leg in closed form, and the
// errors on bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "biodyn/error.hpp"
#include "biodyn/analysis/study.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/analysis/parallel.hpp"
#include "biodyn/analysis/studies/learning.hpp"

namespace {

namespace fs = std::filesystem;
namespace studies = biodyn::studies;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

using Options = std::map<std::string, double>;

nlohmann::json run_study(const std::string& name, const Options& options) {
  const fs::path dir =
      fs::temp_directory_path() / ("biodyn_study_learning_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  studies::StudyArgs args;
  args.results_dir = dir.string();
  args.quiet = true;
  args.options = options;
  std::ifstream in(studies::run_study(studies::find_study("learning"), args));
  return nlohmann::json::parse(in);
}

// The revolution time of one given schedule (the study's schedule mode, at
// its default rtol 1e-10).
double schedule_time(const Options& options) {
  const nlohmann::json summary = run_study("schedule", options);
  EXPECT_TRUE(summary["completed"].get<bool>());
  return summary["time"].get<double>();
}

// Reference times from the independent SymPy model of the spec
// (tests/independent/spec_models.py, a Lagrange derivation typed in from
// shared/spec/models.md, sharing no code with the generator or the runtime)
// integrated by SciPy, made with /usr/bin/python3 by this script:
//
//   import math, sys; sys.path.insert(0, "tests/independent")
//   import numpy as np; from scipy.integrate import solve_ivp
//   from spec_models import get_model
//   D = math.pi / 180; m = get_model("bicycle_1dof"); i4 = m.coords.index("theta4"); U = 20.0
//   def window(x, on, off): return 1.0 if (x - on) % (2 * math.pi) < (off - on) else -1.0
//   def revolution(start, u_of, switches):  # switches: crank angles (rad) where u jumps
//       goal = start + 2 * math.pi; t, y = 0.0, np.array([start, 0.0])
//       for cut in sorted(s for s in switches if start < s < goal) + [goal]:
//           u = u_of(0.5 * (y[0] + cut))  # constant up to the next switch
//           f = lambda t, y: [y[1], m.evaluate({"theta4": y[0]}, {"theta4": y[1]}, u)["qdd"][i4]]
//           ev = lambda t, y: y[0] - cut; ev.terminal, ev.direction = True, 1
//           sol = solve_ivp(f, (t, t + 5), y, method="DOP853", rtol=1e-12, atol=1e-12, events=ev)
//           assert sol.status == 1 and np.all(np.diff(sol.y[0]) >= 0)  # forward only
//           t, y = sol.t_events[0][0], sol.y_events[0][0]
//       return t
//   hip, knee = (110 * D, 280 * D), (70 * D, 260 * D)
//   def u1(x): return {"u_hl": U * window(x, *hip), "u_hr": U * window(x, hip[0] + math.pi, hip[1] + math.pi),
//                      "u_kl": U * window(x, *knee), "u_kr": U * window(x, knee[0] + math.pi, knee[1] + math.pi)}
//   s1 = [(a + 360 * k) * D for a in (110, 280, 290, 460, 70, 260, 250, 440) for k in (-1, 0, 1)]
//   print("%.12f" % revolution(30 * D, u1, s1))
//   def u2(x):
//       h = U if x > 140 * D else -U; k = U if x > 100 * D else -U
//       return {"u_hl": h, "u_hr": -h, "u_kl": k, "u_kr": -k}
//   print("%.12f" % revolution(0.0, u2, [140 * D, 100 * D]))
//
// It printed 0.290016832917 and 0.273434800618 (in 2 s).
constexpr double kWindowsReference = 0.290016832917;       // s
constexpr double kSingleSwitchReference = 0.273434800618;  // s

// The study integrates with CVODE restarted at every switch; SciPy's DOP853
// at 1e-12 stops at each switch too. At the study's default rtol 1e-10 they
// agree to 1.0e-9 and 2.0e-9 s (4e-10 s at rtol 1e-11); the bound, 3e-9 s,
// is what docs/results.md states, far below what a mistake in a schedule would cost: the switch
// angles lie away from the joints' turning points, where moving one by 1 deg
// changes the time by about 1e-4 s, and the windows are not half a turn
// wide, so the right leg "opposite" instead of "shifted" changes it by
// 9.5e-4 s.
TEST(Learning, RevolutionTimesMatchAnIndependentIntegrationOfTheSpec) {
  // Windows of extension torque, the right leg half a turn later.
  EXPECT_NEAR(schedule_time({{"start", 30}, {"hip_on", 110}, {"hip_off", 280}, {"knee_on", 70}, {"knee_off", 260}}),
              kWindowsReference, 3e-9);
  // One switch each, the right leg opposite.
  EXPECT_NEAR(schedule_time({{"start", 0},
                             {"hip_switch", 140},
                             {"hip_before", -1},
                             {"knee_switch", 100},
                             {"knee_before", -1}}),
              kSingleSwitchReference, 3e-9);
}

// The legs are the same: from theta4_0 + 180 deg the right leg is where the
// left was, and with the right leg half a turn behind the left the motion
// is the same, so the time is too.
TEST(Learning, HalfATurnLaterTheTimeIsTheSame) {
  for (double start : {0.0, 40.0}) {
    const Options rule = {{"hip_on", 123.2}, {"hip_off", 299}, {"knee_on", 85}, {"knee_off", 265}};
    Options early = rule, late = rule;
    early["start"] = start;
    late["start"] = start + 180;
    EXPECT_NEAR(schedule_time(early), schedule_time(late), 1e-9) << start;
  }
}

// Closed-form left leg (shared/spec/models.md section 2): hip H = d e(xi),
// pedal P = l5 e(theta4), the knee K where the circles |K - P| = l2 and
// |H - K| = l1 meet to the left of P -> H. Angles in rad.
struct Leg {
  double theta1, theta2;
};
Leg closed_form_leg(double theta4) {
  const double l1 = 0.40, l2 = 0.45, l5 = 0.17, d = 0.60, xi = 85 * kDeg;
  const double hx = d * std::cos(xi), hy = d * std::sin(xi), px = l5 * std::cos(theta4), py = l5 * std::sin(theta4);
  const double dx = hx - px, dy = hy - py, dist = std::hypot(dx, dy), ux = dx / dist, uy = dy / dist;
  const double along = (l2 * l2 - l1 * l1 + dist * dist) / (2 * dist), across = std::sqrt(l2 * l2 - along * along);
  const double kx = px + along * ux - across * uy, ky = py + along * uy + across * ux;
  return {std::atan2(hy - ky, hx - kx), std::atan2(ky - py, kx - px)};
}

// Options of one joint of a searched optimum, its switch angles moved by
// `shift` deg.
void add_joint(Options& o, const std::string& joint, const nlohmann::json& j, double shift_on, double shift_off) {
  if (j.contains("switch")) {
    o[joint + "_switch"] = j["switch"].get<double>() / kDeg + shift_on;
    o[joint + "_before"] = j["before"].get<std::string>() == "+" ? 1 : -1;
    return;
  }
  const double on = j["extension_from"].get<double>() / kDeg, to = j["extension_to"].get<double>() / kDeg;
  o[joint + "_on"] = on + shift_on;
  o[joint + "_off"] = (to > on ? to : to + 360) + shift_off;
}

// A small search (one start, theta4_0 = 0; about 2.5 s), then checks of
// what it found, in one test so that the search runs once.
//
// Each optimum is a local minimum: moving any one of its switch angles by
// +-1 deg (and, where the case ties angles together, the tied ones with it)
// does not shorten the revolution. The smallest increase from theta4_0 = 0
// is about 4e-7 s (case 3 and case3_opposite, whose valleys are flattest),
// the times' integration error about 1e-10 s.
//
// The analytic rule's switch angles are where the joints turn: the knee
// angle, which depends only on the hip-pedal distance, at theta4 = xi and
// xi + 180 deg; theta1 where the calf lies along the crank (Appendix C:
// theta2 = theta4 at its minimum, theta4 - 180 deg at its maximum), checked
// on the closed-form leg. No searched case beats the rule (it maximises the
// work at every crank angle), and case 3 finds it.
TEST(Learning, SearchFindsLocalMinimaAndTheAnalyticRule) {
  const nlohmann::json summary = run_study("search", {{"starts", 1}});
  const auto optimum = [&](const std::string& name) -> const nlohmann::json& {
    return summary["cases"][name]["per_start"][0];
  };
  const auto time = [&](const std::string& name) { return optimum(name)["time"].get<double>(); };

  struct Move {
    const char* case_name;
    double hip_on, hip_off, knee_on, knee_off;  // deg, multiplied by +-1
  };
  const Move moves[] = {{"case1a", 1, 0, 1, 0},  // one switch for hip and knee
                        {"case1b", 1, 1, 1, 1},  // theta_s and theta_s + 180 for both
                        {"case2", 1, 0, 0, 0},   {"case2", 0, 0, 1, 0},   {"case3", 1, 0, 0, 0},
                        {"case3", 0, 1, 0, 0},   {"case3", 0, 0, 1, 0},   {"case3", 0, 0, 0, 1},
                        {"case3_opposite", 1, 0, 0, 0}, {"case3_opposite", 0, 1, 0, 0},
                        {"case3_opposite", 0, 0, 1, 0}, {"case3_opposite", 0, 0, 0, 1}};
  for (const Move& m : moves) {
    const nlohmann::json& best = optimum(m.case_name);
    ASSERT_TRUE(best["completed"].get<bool>()) << m.case_name;
    for (double sign : {-1.0, 1.0}) {
      Options o = {{"start", best["theta4_0"].get<double>() / kDeg}};
      add_joint(o, "hip", best["hip"], sign * m.hip_on, sign * m.hip_off);
      add_joint(o, "knee", best["knee"], sign * m.knee_on, sign * m.knee_off);
      if (best["right_leg"].get<std::string>() == "opposite") o["right_opposite"] = 1;
      EXPECT_GT(schedule_time(o) - best["time"].get<double>(), 0.0)
          << m.case_name << " moved by " << sign << " deg: " << nlohmann::json(o).dump();
    }
  }

  const nlohmann::json& tp = summary["turning_points"];  // rad
  EXPECT_NEAR(tp["knee_l_min"].get<double>() / kDeg, 85, 1e-8);
  EXPECT_NEAR(tp["knee_l_max"].get<double>() / kDeg, 265, 1e-8);
  const double hip_min = tp["theta1_l_min"].get<double>(), hip_max = tp["theta1_l_max"].get<double>();
  EXPECT_NEAR(std::remainder(closed_form_leg(hip_min).theta2 - hip_min, 2 * kPi), 0, 1e-9);
  EXPECT_NEAR(std::remainder(closed_form_leg(hip_max).theta2 - hip_max - kPi, 2 * kPi), 0, 1e-9);
  for (double side : {-1.0, 1.0}) {
    EXPECT_GT(closed_form_leg(hip_min + side * kDeg).theta1, closed_form_leg(hip_min).theta1);
    EXPECT_LT(closed_form_leg(hip_max + side * kDeg).theta1, closed_form_leg(hip_max).theta1);
  }

  // 5e-9 s: the times' integration error at rtol 1e-10 is up to about 1e-9 s
  // (case 3 ends 3e-10 s below the rule from 0 deg).
  const double analytic = time("analytic");
  for (const char* name : {"analytic_ref6", "case1a", "case1b", "case2", "case3", "case3_opposite"})
    EXPECT_GT(time(name), analytic - 5e-9) << name;
  // Case 3 starts from case 1b's synchronised optimum and separates the hip
  // from the knee: it ends on the rule within the flat valley's resolution.
  EXPECT_NEAR(time("case3"), analytic, 1e-8);
  const nlohmann::json& hip = optimum("case3")["hip"];
  const nlohmann::json& knee = optimum("case3")["knee"];
  EXPECT_NEAR(std::remainder(hip["extension_from"].get<double>() - hip_min, 2 * kPi) / kDeg, 0, 0.3);
  EXPECT_NEAR(std::remainder(hip["extension_to"].get<double>() - hip_max, 2 * kPi) / kDeg, 0, 0.3);
  EXPECT_NEAR(std::remainder(knee["extension_from"].get<double>() / kDeg - 85, 360), 0, 0.3);
  EXPECT_NEAR(std::remainder(knee["extension_to"].get<double>() / kDeg - 265, 360), 0, 0.3);
  // The learning sequence pays off: each case is at least as fast as the
  // one with fewer freedoms.
  EXPECT_LE(time("case2"), time("case1a"));
  EXPECT_LE(time("case3"), time("case2"));
  EXPECT_LE(time("case3"), time("case1b"));
}

std::string error_of(const Options& options) {
  try {
    run_study("bad", options);
  } catch (const biodyn::Error& e) {
    return e.what();
  }
  return "";
}

void expect_one_line_error(const Options& options, const std::string& fragment) {
  const std::string message = error_of(options);
  EXPECT_NE(message.find(fragment), std::string::npos) << "'" << message << "' lacks '" << fragment << "'";
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST(Learning, BadInputGivesOneLineErrors) {
  const Options rule = {{"start", 0}, {"hip_on", 123}, {"hip_off", 299}, {"knee_on", 85}, {"knee_off", 265}};
  Options reversed = rule;
  reversed["hip_off"] = 100;  // before hip_on
  expect_one_line_error(reversed, "switch angles out of order: hip_off = 100 deg must be after hip_on = 123 deg");
  Options too_wide = rule;
  too_wide["knee_off"] = 85 + 361;
  expect_one_line_error(too_wide, "switch angles out of order: knee_off");
  expect_one_line_error({{"start", 90}, {"hip_switch", 45}, {"hip_before", 1}, {"knee_switch", 100}, {"knee_before", 1}},
                        "switch angles out of order: hip_switch = 45 deg must lie from start = 90 deg");
  expect_one_line_error({{"start", 0}, {"hip_switch", 45}, {"hip_before", 0.5}, {"knee_switch", 100}, {"knee_before", 1}},
                        "hip_before must be +1 or -1");
  for (double torque : {0.0, -20.0}) {
    expect_one_line_error({{"torque", torque}}, "torque must be positive");
    Options schedule = rule;
    schedule["torque"] = torque;
    expect_one_line_error(schedule, "torque must be positive");
  }
  expect_one_line_error({{"starts", 0}}, "starts must be a whole number");
  expect_one_line_error({{"start", 0}, {"hip_on", 123}}, "hip_on and hip_off go together");
  expect_one_line_error({{"tourque", 20}}, "unknown option 'tourque'");
  for (double threads : {-1.0, 1.5}) expect_one_line_error({{"threads", threads}}, "threads must be a whole number");
}

}  // namespace

// ----- the compute half, called directly (no files) ---------------------------

namespace {

// One start, theta4_0 = 150 deg (the fastest), every case against the row of
// docs/studies/learning.md's table "Our times" (4 decimals), and the turning
// points against its table of the analytic rule (123.2345, 299.0477, 85,
// 265 deg).
TEST(LearningCompute, OneStartGivesTheDocumentedRow) {
  const biodyn::Model model(biodyn::find_model("bicycle_1dof"));
  const studies::TurningPoints tp = studies::turning_points(model);
  EXPECT_NEAR(tp.hip_min / kDeg, 123.2345, 1e-4);
  EXPECT_NEAR(tp.hip_max / kDeg, 299.0477, 1e-4);
  EXPECT_NEAR(tp.knee_min / kDeg, 85, 1e-8);
  EXPECT_NEAR(tp.knee_max / kDeg, 265, 1e-8);
  const studies::RunOptions final{20, 1e-10, 2, false};
  const auto row = studies::learning_start(model, tp, studies::search_options(final), final, 150 * kDeg);
  const double documented[] = {0.2579, 0.2626, 0.2610, 0.2604, 0.2586, 0.2579, 0.2579};
  ASSERT_EQ(row.size(), std::size(documented));
  for (size_t c = 0; c < row.size(); ++c) {
    EXPECT_EQ(row[c].name, studies::kLearningCases[c]);
    ASSERT_TRUE(row[c].final.completed) << row[c].name;
    EXPECT_NEAR(row[c].final.time, documented[c], 5e-5) << row[c].name;
    // The energy balance of the reported run.
    EXPECT_LT(std::abs(row[c].final.energy_residual), 1e-8 * std::abs(row[c].final.work)) << row[c].name;
  }
}

}  // namespace

// ----- the searches' machinery: the Revolver, the turned-back stop, threads ------

namespace {

// A Revolver runs schedule after schedule (different starts, tolerances,
// polarities, a trajectory asked for or not) with the same figures as a
// fresh Simulator per run (revolve): nothing of one run leaks into the next.
TEST(LearningSearches, ARevolverGivesTheFiguresOfFreshRuns) {
  const biodyn::Model model(biodyn::find_model("bicycle_1dof"));
  const studies::RunOptions final{20, 1e-10, 2, false};
  const studies::RunOptions search = studies::search_options(final);
  const studies::Schedule windows{studies::window(110 * kDeg, 280 * kDeg), studies::window(70 * kDeg, 260 * kDeg),
                                  studies::RightLeg::kShifted};
  const studies::Schedule single{studies::single_switch(140 * kDeg, -1), studies::single_switch(100 * kDeg, -1),
                                 studies::RightLeg::kOpposite};
  const studies::Schedule backwards{studies::single_switch(300 * kDeg, -1), studies::single_switch(300 * kDeg, -1),
                                    studies::RightLeg::kOpposite};
  struct Run {
    const studies::Schedule* schedule;
    double start;  // deg
    const studies::RunOptions* options;
  };
  const Run runs[] = {{&windows, 30, &final},   {&single, 0, &search},   {&windows, 30, &search},
                      {&backwards, 0, &search}, {&single, 0, &final},    {&windows, 200, &final},
                      {&backwards, 0, &final},  {&windows, 30, &final}};
  studies::Revolver revolver(model);
  for (const Run& run : runs) {
    std::vector<studies::Sample> reused, fresh;
    const studies::Revolution a = revolver.revolve(*run.schedule, run.start * kDeg, *run.options, &reused);
    const studies::Revolution b = studies::revolve(model, *run.schedule, run.start * kDeg, *run.options, &fresh);
    EXPECT_EQ(a.completed, b.completed) << run.start;
    EXPECT_EQ(a.time, b.time) << run.start;
    EXPECT_EQ(a.reached, b.reached) << run.start;
    EXPECT_EQ(a.work, b.work) << run.start;
    EXPECT_EQ(a.segments, b.segments) << run.start;
    ASSERT_EQ(reused.size(), fresh.size()) << run.start;
    for (size_t k = 0; k < fresh.size(); ++k) ASSERT_EQ(reused[k].theta4, fresh[k].theta4) << run.start << " " << k;
  }
}

// A search's run stops where the crank turns back. With one degree of
// freedom and torques that depend on the crank angle only, the energy
// T + V - W(theta4) is constant, so the crank never passes where it came to
// rest: the run to the time limit (full) reaches no further than the run
// stopped there, within the sampling of the maximum at the integrator's
// steps (a later swing's steps can land closer to the same turning point).
TEST(LearningSearches, ACrankThatTurnsBackGetsNoFurther) {
  const biodyn::Model model(biodyn::find_model("bicycle_1dof"));
  studies::RunOptions full{20, 1e-8, 2, true};
  studies::RunOptions stopped = full;
  stopped.stop_when_turned_back = true;
  EXPECT_TRUE(studies::search_options(full).stop_when_turned_back);
  int turned = 0;
  for (double on : {0.0, 60.0, 120.0, 180.0, 240.0, 300.0}) {
    // Hip and knee extending together for half a turn from `on`, the right
    // leg opposite: from rest at 0 deg some of these stall.
    const studies::Schedule s{studies::window(on * kDeg, (on + 180) * kDeg), studies::window((on + 90) * kDeg, (on + 120) * kDeg),
                              studies::RightLeg::kOpposite};
    const studies::Revolution a = studies::revolve(model, s, 0.0, full), b = studies::revolve(model, s, 0.0, stopped);
    EXPECT_EQ(a.completed, b.completed) << on;
    if (a.completed) {
      EXPECT_EQ(a.time, b.time) << on;  // a completed run never turns back
      continue;
    }
    ++turned;
    EXPECT_TRUE(b.turned_back) << on;
    EXPECT_LT(b.time, full.time_limit) << on;
    EXPECT_EQ(a.time, full.time_limit) << on;
    EXPECT_GE(a.reached, b.reached - 1e-12) << on;
    EXPECT_LT(a.reached - b.reached, 1e-3) << on;
    EXPECT_NEAR(studies::cost(a, 0.0, full), studies::cost(b, 0.0, stopped), 1e-3) << on;
    EXPECT_NE(studies::status_text(b, 0.0).find("turned back after"), std::string::npos);
  }
  EXPECT_GE(turned, 1);
}

// The starts run on any number of threads with the same results, to the
// last bit: each start is a function of its inputs only.
TEST(LearningSearches, TheFiguresDoNotDependOnTheThreads) {
  const biodyn::Model model(biodyn::find_model("bicycle_1dof"));
  studies::LearningOptions options;
  options.starts = 2;
  options.threads = 1;
  const studies::LearningResult one = studies::compute_learning(model, options);
  options.threads = 2;
  const studies::LearningResult two = studies::compute_learning(model, options);
  EXPECT_EQ(one.threads, 1);
  EXPECT_EQ(two.threads, 2);
  ASSERT_EQ(one.cases.size(), 2u);
  ASSERT_EQ(two.cases.size(), 2u);
  for (size_t k = 0; k < 2; ++k)
    for (size_t c = 0; c < one.cases[k].size(); ++c) {
      const studies::LearningCase &a = one.cases[k][c], &b = two.cases[k][c];
      EXPECT_EQ(a.start, b.start);
      EXPECT_EQ(a.x, b.x) << a.name << " " << k;
      EXPECT_EQ(a.final.time, b.final.time) << a.name << " " << k;
      EXPECT_EQ(a.evaluations, b.evaluations) << a.name << " " << k;
      if (!std::isnan(a.perturbation) || !std::isnan(b.perturbation)) {  // NaN: not checked (analytic_ref6)
        EXPECT_EQ(a.perturbation, b.perturbation) << a.name << " " << k;
      }
    }
  EXPECT_EQ(one.best_start, two.best_start);
}

// parallel_for runs each piece once, on the threads asked for, and rethrows
// the lowest piece's exception after all have run.
TEST(LearningSearches, ParallelForRunsEachPieceOnceAndRethrows) {
  std::vector<int> runs(50, 0);
  std::vector<size_t> order;
  studies::parallel_for(runs.size(), 4, [&](size_t k) { ++runs[k]; }, [&](size_t k, size_t finished) {
    order.push_back(k);
    EXPECT_EQ(finished, order.size());
  });
  for (int r : runs) EXPECT_EQ(r, 1);
  EXPECT_EQ(order.size(), runs.size());
  EXPECT_EQ(studies::threads_used(4, 50), 4);
  EXPECT_EQ(studies::threads_used(4, 2), 2);
  EXPECT_GE(studies::threads_used(0, 50), 1);
  std::fill(runs.begin(), runs.end(), 0);
  try {
    studies::parallel_for(runs.size(), 3, [&](size_t k) {
      ++runs[k];
      if (k == 7 || k == 30) throw biodyn::Error("piece " + std::to_string(k));
    });
    ADD_FAILURE() << "no exception";
  } catch (const biodyn::Error& e) {
    EXPECT_STREQ(e.what(), "piece 7");
  }
  for (int r : runs) EXPECT_EQ(r, 1);
}

}  // namespace
