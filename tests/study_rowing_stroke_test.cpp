// Checks of the rowing_stroke study (seed 000, one stroke from rest at the
// catch): the calibrated ramp against an independent SciPy integration of
// the spec, the energy balance at tight tolerance, the slider power against
// the slider's kinetic energy read from the CSV, the terminal events, the
// user curve against the ramp it reproduces, and errors on bad input.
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

#include "biodyn/analysis/studies/rowing_stroke.hpp"
#include "biodyn/error.hpp"
#include "biodyn/registry.hpp"
#include "study_test_helpers.hpp"

namespace {

namespace fs = std::filesystem;
using study_test::Options;

double deg(double rad) { return rad * 180 / M_PI; }

// Columns of a CSV by header name.
std::map<std::string, std::vector<double>> read_csv(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  // "t [s]": columns by their bare name.
  for (std::string cell; std::getline(header, cell, ',');) names.push_back(cell.substr(0, cell.find(" [")));
  std::map<std::string, std::vector<double>> columns;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    size_t k = 0;
    for (std::string cell; std::getline(row, cell, ','); ++k) columns[names.at(k)].push_back(std::stod(cell));
    EXPECT_EQ(k, names.size()) << line;
  }
  return columns;
}

// The ramp's two numbers, the finish time and the shank rate back at the
// catch from an independent model: the slider-crank reduced by hand to q1
// (q2 = acos(L1 sin q1 / L2), q3 = L1 cos q1 + L2 sin q2), its kinetic energy
// (1/2) M(q1) q1'^2 and potential V(q1) differentiated by SymPy, the equation
// M q1'' + M'/2 q1'^2 + V' = T d(knee)/dq1 integrated by SciPy's DOP853 at
// rtol = atol = 1e-13, and the two conditions solved by scipy.optimize.fsolve
// from (10 N m, 0.4 s):
//
//   import numpy as np, sympy as sp, math; from scipy.integrate import solve_ivp; from scipy.optimize import fsolve
//   m1,m2,m3,L1,L2,Lc1,Lc2,I1,I2,g = 6.47,15.0,51.6,0.421,0.432,0.182,0.187,0.1045,0.2928,9.81
//   q = sp.symbols('q'); q2 = sp.acos(L1*sp.sin(q)/L2); a, b = L1-Lc1, L2-Lc2; d = lambda e: sp.diff(e, q)
//   x1, y1 = a*sp.cos(q), a*sp.sin(q); x2, y2 = L1*sp.cos(q)+b*sp.sin(q2), L1*sp.sin(q)-b*sp.cos(q2)
//   x3 = L1*sp.cos(q)+L2*sp.sin(q2)
//   M = m1*(d(x1)**2+d(y1)**2)+I1+m2*(d(x2)**2+d(y2)**2)+I2*d(q2)**2+m3*d(x3)**2; V = g*(m1*y1+m2*y2)
//   knee = sp.pi/2+q2-q; fM, fdM, fdV, fk, fdk = [sp.lambdify(q, e) for e in (M, d(M), d(V), knee, d(knee))]
//   D = math.pi/180; q0 = 66.6*D
//   def run(T0, td):
//       f = lambda t, y: [y[1], (T0*(1-t/td)*fdk(y[0])-fdV(y[0])-0.5*fdM(y[0])*y[1]**2)/fM(y[0])]
//       ev = lambda t, y: fk(y[0])-fk(q0); ev.terminal, ev.direction = True, -1
//       fin = lambda t, y: y[1]; fin.direction = 1
//       return solve_ivp(f, (0, 10), [q0, 0], method='DOP853', rtol=1e-13, atol=1e-13, events=[ev, fin])
//   def res(p): s = run(*p); return [fk(s.y_events[1][0][0])/D-164, s.t_events[0][0]-3]
//   x = fsolve(res, (10, 0.4), xtol=1e-14); s = run(*x)
//   print(x, s.t_events[1][0], s.y_events[0][0][1])
//
// It printed T0 = 4.397664399266, t_zero = 0.282181853514, the finish at
// 2.133975892055 s and q1' = 1.568663379288 rad/s at the catch.
TEST(RowingStroke, CalibratedRampMatchesAnIndependentIntegration) {
  const nlohmann::json j = study_test::run("rowing_stroke", "calibrated", {})["ramp"];
  ASSERT_TRUE(j["calibrated"].get<bool>());
  EXPECT_TRUE(j["calibration"]["converged"].get<bool>());
  // At the study's default rtol 1e-10 the two solutions agree to 2.6e-10
  // (T0) and 1.0e-10 (t_zero) relative, the finish to 2e-10 s and the rate
  // at the catch to 2.5e-9 rad/s (docs/results.md states these; a 1% change
  // in any mass moves T0 by more than 1e-3 relative).
  EXPECT_NEAR(j["T0"].get<double>(), 4.397664399266, 3e-10 * 4.4);
  EXPECT_NEAR(j["t_zero"].get<double>(), 0.282181853514, 2e-10 * 0.28);
  const auto& s = j["stroke"];
  EXPECT_EQ(s["end"], "catch");
  EXPECT_NEAR(s["end_time"].get<double>(), 3.0, 1e-8);
  EXPECT_NEAR(s["finish"]["time"].get<double>(), 2.133975892055, 3e-10);
  EXPECT_NEAR(deg(s["finish"]["knee"].get<double>()), 164.0, 1e-6);
  EXPECT_NEAR(s["end_state"]["q1_rate"].get<double>(), 1.568663379288, 3e-9);
  EXPECT_NEAR(deg(s["end_state"]["knee"].get<double>()), 49.970344154832, 1e-8);
  EXPECT_LT(s["max_constraint_residual"].get<double>(), 1e-12);
  // Work of the torque = change of the energy: 3.5e-9 at the default rtol 1e-10.
  EXPECT_LT(s["energy_balance"]["max_relative_error"].get<double>(), 4e-9);
}

// Work of the torque = change of the total energy, along the whole stroke:
// 7.7e-11 relative at rtol 1e-12 (`--set rtol=1e-12`, docs/results.md).
TEST(RowingStroke, EnergyBalanceClosesAtTightTolerance) {
  const nlohmann::json s = study_test::run("rowing_stroke", "balance", {{"rtol", 1e-12}})["ramp"]["stroke"];
  EXPECT_LT(s["energy_balance"]["max_relative_error"].get<double>(), 1e-10);
  EXPECT_NEAR(s["work"].get<double>(), s["energy_change"].get<double>(), 1e-8 * std::abs(s["work"].get<double>()));
  EXPECT_GT(std::abs(s["work"].get<double>()), 1.0);  // the check is not vacuous
}

// The CSV: the slider power m3 q3'' q3' against the slider's kinetic energy
// (1/2) m3 q3'^2 from the same file: its time derivative by central
// differences, and the power's integral by the trapezoid rule against the
// energy's change; the per-body energies sum to the system's; total - work
// stays constant.
TEST(RowingStroke, CsvPowerAndEnergiesAgree) {
  study_test::run("rowing_stroke", "csv", {{"ramp_torque", 4.4}, {"ramp_zero", 0.2822}, {"interval", 0.0005}});
  auto c = read_csv(study_test::results_dir("rowing_stroke", "csv") / "rowing_stroke_ramp.csv");
  const auto &t = c["t"], &v = c["slider_velocity"], &power = c["slider_power"];
  const auto& torso = c["kinetic_torso"];
  ASSERT_GT(t.size(), 1000u);
  const double m3 = 51.6;
  double scale = 0, worst = 0, integral = 0;
  for (double p : power) scale = std::max(scale, std::abs(p));
  for (size_t i = 0; i < t.size(); ++i) {
    EXPECT_NEAR(torso[i], 0.5 * m3 * v[i] * v[i], 1e-9 * (1 + torso[i]));
    if (i + 1 < t.size()) integral += 0.5 * (power[i] + power[i + 1]) * (t[i + 1] - t[i]);
    if (i == 0 || i + 2 >= t.size() || t[i + 1] - t[i] < 1e-4 || t[i] - t[i - 1] < 1e-4) continue;
    const double derivative = (torso[i + 1] - torso[i - 1]) / (t[i + 1] - t[i - 1]);
    worst = std::max(worst, std::abs(derivative - power[i]));
    const double total = c["kinetic"][i] + c["potential"][i];
    EXPECT_NEAR(c["total"][i], total, 1e-9 * std::abs(total));
    EXPECT_NEAR(c["kinetic"][i], c["kinetic_shank"][i] + c["kinetic_thigh"][i] + torso[i], 1e-9 * (1 + torso[i]));
    EXPECT_NEAR(c["total"][i] - c["work"][i], c["total"][0], 1e-6);
  }
  // Central differences at 0.5 ms: error about h^2/6 |P''|, under 1e-4 of the peak here.
  EXPECT_LT(worst, 1e-4 * scale);
  EXPECT_NEAR(integral, torso.back() - torso.front(), 1e-5 * std::abs(torso.back()));
}

// Terminal events: the knee at full extension ends an over-driven stroke
// (180 deg exactly), a strongly braked one flexes from the catch
// and runs to the time limit.
TEST(RowingStroke, TerminalEvents) {
  const nlohmann::json over = study_test::run("rowing_stroke", "over", {{"ramp_torque", 50}, {"ramp_zero", 1}})["ramp"]["stroke"];
  EXPECT_EQ(over["end"], "full_extension");
  EXPECT_NEAR(deg(over["end_state"]["knee"].get<double>()), 180.0, 1e-8);
  EXPECT_LT(over["end_time"].get<double>(), 1.0);
  // Gravity alone extends the legs: a holding torque below -8.94 N m (the
  // static torque at the catch) flexes them, so they never leave the catch
  // and only the time limit ends the run (the catch event fires falling only
  // and the knee angle starts there).
  const nlohmann::json held = study_test::run("rowing_stroke", "flex", {{"ramp_torque", -20}, {"ramp_zero", 100}, {"duration", 0.5}})["ramp"]["stroke"];
  EXPECT_EQ(held["end"], "time");
  EXPECT_NEAR(held["end_time"].get<double>(), 0.5, 1e-12);
  EXPECT_LT(deg(held["end_state"]["knee"].get<double>()), 49.97);
}

// A user curve of two knots is a linear ramp: the same stroke as the ramp.
TEST(RowingStroke, UserCurveThroughTheRampsKnotsIsTheRamp) {
  const double T0 = 4.3976643993, zero = 0.2821818535;
  const nlohmann::json j = study_test::run("rowing_stroke",
      "user", {{"ramp_torque", T0}, {"ramp_zero", zero}, {"t1", 0}, {"u1", T0}, {"t2", 6}, {"u2", T0 * (1 - 6 / zero)}});
  const auto &ramp = j["ramp"]["stroke"], &user = j["user"]["stroke"];
  EXPECT_EQ(user["end"], "catch");
  EXPECT_NEAR(user["end_time"].get<double>(), ramp["end_time"].get<double>(), 1e-9);
  EXPECT_NEAR(deg(user["finish"]["knee"].get<double>()), deg(ramp["finish"]["knee"].get<double>()), 1e-7);
  EXPECT_NEAR(user["work"].get<double>(), ramp["work"].get<double>(), 1e-7);
}

TEST(RowingStroke, BadInputGivesOneLineErrors) {
  const std::pair<Options, std::string> cases[] = {
      {{{"t1", 0}, {"u1", 1}, {"t2", 0}, {"u2", 2}}, "knot times must increase, but t2 = 0 s follows 0 s"},
      {{{"t1", 0}}, "knot 1 needs both t1 and u1"},
      {{{"t2", 0}, {"u2", 1}}, "knot t2 given without t1"},
      {{{"ramp_torque", 5}}, "give both ramp_torque"},
      {{{"ramp_torque", 5}, {"ramp_zero", 0}}, "ramp_zero must be positive"},
      {{{"rtol", 0}}, "rtol must be from 1e-13 to 1e-4"},
      {{{"knee", 1}}, "unknown option 'knee'"},
  };
  study_test::expect_one_line_errors("rowing_stroke", cases);
}

// The compute half alone, without files: the SciPy ramp of the first test
// gives the same stroke (the catch at 3 s, the finish at 2.133975892055 s).
TEST(RowingStroke, ComputeHalfWithoutFiles) {
  const biodyn::Model model(biodyn::find_model("rowing_legs"));
  const biodyn::studies::rowing::Rower rower(model);
  biodyn::studies::RowingStrokeOptions options;
  options.ramp = biodyn::studies::rowing::Ramp{4.397664399266, 0.282181853514};
  const auto r = biodyn::studies::compute_rowing_stroke(rower, options);
  EXPECT_FALSE(r.calibrated);
  EXPECT_FALSE(r.user_stroke.has_value());
  EXPECT_EQ(r.ramp_stroke.end, "catch");
  EXPECT_NEAR(r.ramp_stroke.end_time, 3.0, 1e-8);
  ASSERT_TRUE(r.ramp_stroke.finish_found);
  EXPECT_NEAR(r.ramp_stroke.finish_time, 2.133975892055, 1e-9);
  EXPECT_NEAR(deg(r.ramp_stroke.finish_knee), 164.0, 1e-7);
}

}  // namespace
