// Independent checks of the equilibria study (seed 001, Figure 2.2): each
// equilibrium it reports must be a sign change of the slope of the total
// potential energy V(theta4) along the crank revolution, with V computed here
// in closed form (two-circle leg solution and segment heights from
// shared/spec/models.md section 2, no kernel), stable exactly where V has a
// minimum; no sign change may be missed; and bad options give clear errors.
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

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/analysis/study.hpp"
#include "biodyn/analysis/studies/equilibria.hpp"
#include "study_test_helpers.hpp"

namespace {

namespace studies = biodyn::studies;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

// Table A.1 of the seed as the spec gives it; the seed's g.
constexpr double kL1 = 0.40, kL2 = 0.45, kL5 = 0.17, kD = 0.60, kM1 = 2.83, kM2 = 2.77, kG = 9.8;

// Potential energy of both legs (J, zero at the crank centre's height): each
// segment is uniform, so its centre of mass is its midpoint. The crank arms'
// common centre of mass is the crank centre and adds nothing.
double potential_energy(double theta4, double xi) {
  const double hx = kD * std::cos(xi), hy = kD * std::sin(xi);
  double v = 0;
  for (double pedal : {theta4, theta4 + kPi}) {
    const double px = kL5 * std::cos(pedal), py = kL5 * std::sin(pedal);
    const double dx = hx - px, dy = hy - py, dist = std::hypot(dx, dy);
    const double along = (kL2 * kL2 - kL1 * kL1 + dist * dist) / (2 * dist);
    const double across = std::sqrt(kL2 * kL2 - along * along);
    // Knee to the left of the directed line pedal -> hip.
    const double ky = py + (along * dy + across * dx) / dist;
    v += kG * (kM2 * (py + ky) / 2 + kM1 * (ky + hy) / 2);
  }
  return v;
}

// dV/dtheta4 (N m) by central differences; = -F_r at rest with zero input.
double potential_slope(double theta4, double xi) {
  const double h = 1e-5;
  return (potential_energy(theta4 + h, xi) - potential_energy(theta4 - h, xi)) / (2 * h);
}

struct Row {
  double theta4_deg;
  bool stable;
};

std::filesystem::path results_dir(const std::string& test) {
  const auto dir = std::filesystem::temp_directory_path() / ("biodyn_study_equilibria_test_" + test + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

nlohmann::json run_study(const std::string& test, studies::StudyArgs args) {
  args.results_dir = results_dir(test).string();
  args.quiet = true;
  std::ifstream in(studies::run_study(studies::find_study("equilibria"), args));
  return nlohmann::json::parse(in);
}

// Equilibria per seat angle (deg) from the study's CSV (rad).
std::map<double, std::vector<Row>> read_table(const std::string& path) {
  const study_test::Csv csv = study_test::read_csv(path);
  EXPECT_EQ(csv.header, (std::vector<std::string>{"xi [rad]", "theta4 [rad]", "stable [1]", "dFr_dtheta4 [N m/rad]"}));
  std::map<double, std::vector<Row>> table;
  for (size_t r = 0; r < csv.rows.size(); ++r)
    table[csv.at(r, "xi") / kDeg].push_back({csv.at(r, "theta4") / kDeg, csv.at(r, "stable") == 1});
  return table;
}

// Checks one seat: every reported root is a zero and a sign change of dV/dtheta4
// of the right kind, and every sign change on a 0.25 deg grid is reported.
void check_seat(double xi_deg, const std::vector<Row>& rows) {
  const double xi = xi_deg * kDeg;
  // Torque scale at this seat, for the zero test.
  double scale = 0;
  for (int i = 0; i < 360; ++i) scale = std::max(scale, std::abs(potential_slope(i * kDeg, xi)));
  for (const Row& r : rows) {
    const double t = r.theta4_deg * kDeg;
    // Roots to 1e-10 rad, slopes of a few N m/rad: |dV/dtheta4| of order
    // 1e-9 N m there; the difference quotient adds about 1e-10.
    EXPECT_LT(std::abs(potential_slope(t, xi)), 1e-7 * std::max(scale, 1.0))
        << "xi " << xi_deg << " theta4 " << r.theta4_deg;
    const double before = potential_slope(t - 1e-3, xi), after = potential_slope(t + 1e-3, xi);
    EXPECT_LT(before * after, 0) << "no sign change at xi " << xi_deg << " theta4 " << r.theta4_deg;
    // Stable: V has a minimum (dV/dtheta4 from - to +).
    EXPECT_EQ(r.stable, before < 0 && after > 0) << "xi " << xi_deg << " theta4 " << r.theta4_deg;
  }
  int changes = 0;
  const int n = 1440;
  for (int i = 0; i < n; ++i) {
    const double a = potential_slope(2 * kPi * i / n, xi), b = potential_slope(2 * kPi * (i + 1) / n, xi);
    if (a * b >= 0) continue;
    ++changes;
    bool reported = false;
    for (const Row& r : rows) reported |= std::abs(std::remainder(r.theta4_deg - 360.0 * (i + 0.5) / n, 360.0)) < 0.25;
    EXPECT_TRUE(reported) << "sign change of dV/dtheta4 near " << 360.0 * i / n << " deg missed at xi " << xi_deg;
  }
  EXPECT_EQ(changes, static_cast<int>(rows.size())) << "xi " << xi_deg;
}

TEST(Equilibria, AreSignChangesOfThePotentialEnergySlope) {
  studies::StudyArgs args;
  args.options = {{"step", 7.5}};  // 25 seats from 0 to 180 deg, keeping the test fast
  const nlohmann::json summary = run_study("sign_changes", args);
  const auto table = read_table(summary["files"][0].get<std::string>());
  ASSERT_EQ(table.size(), 25u);
  for (const auto& [xi, rows] : table) check_seat(xi, rows);
  // The seed's two named seats, from the summary.
  for (const char* position : {"upright", "recumbent"}) {
    const auto& seat = summary[position];
    std::vector<Row> rows;
    for (const auto& e : seat["equilibria"]) rows.push_back({e["theta4"].get<double>() / kDeg, e["stable"].get<bool>()});
    ASSERT_EQ(rows.size(), 4u) << position;
    check_seat(seat["xi"].get<double>() / kDeg, rows);
  }
  EXPECT_DOUBLE_EQ(summary["upright"]["xi"].get<double>(), 85.0 * kDeg);
  EXPECT_DOUBLE_EQ(summary["recumbent"]["xi"].get<double>(), 20.0 * kDeg);
  EXPECT_EQ(summary["units"]["upright.stable_theta4"], "rad");
}

// compute_equilibria without files, one seat (xi = 85 deg): the seed's
// upright equilibria of docs/results.md "Figure 2.2" (stable at 39.17 and
// 219.17 deg, unstable at 124.51 and 304.51 deg), each a sign change of the
// closed-form potential's slope (check_seat), and the seed's seats filled.
TEST(Equilibria, ComputeGivesTheDocumentedUprightSeat) {
  studies::EquilibriaOptions options;
  options.xi_min_deg = options.xi_max_deg = 85;
  const studies::EquilibriaResult r =
      studies::compute_equilibria(biodyn::Model(biodyn::find_model("bicycle_1dof")), options);
  ASSERT_EQ(r.seats.size(), 1u);
  EXPECT_EQ(r.fewest, 4u);
  EXPECT_EQ(r.most, 4u);
  const double stable[] = {39.17, 219.17}, unstable[] = {124.51, 304.51};
  int s = 0, u = 0;
  std::vector<Row> rows;
  for (const studies::Equilibrium& e : r.seats[0].roots) {
    EXPECT_NEAR(e.theta4 / kDeg, e.stable ? stable[s++] : unstable[u++], 0.005);
    EXPECT_EQ(e.stable, e.slope < 0);
    rows.push_back({e.theta4 / kDeg, e.stable});
  }
  EXPECT_EQ(s, 2);
  EXPECT_EQ(u, 2);
  check_seat(85, rows);
  EXPECT_EQ(r.upright.roots.size(), 4u);
  EXPECT_EQ(r.upright.torque.size(), 721u);
  EXPECT_EQ(r.recumbent.roots.size(), 4u);
  EXPECT_LT(r.largest_residual, 1e-8);
}

// The closed-form V is the model's potential energy (its energy kernel): the
// same function of the crank angle up to a constant, so the sign changes
// above are those of the model's own gravity torque.
TEST(Equilibria, ClosedFormPotentialIsTheModelsPotential) {
  for (double xi_deg : {85.0, 20.0, 150.0}) {
    const biodyn::Model model = biodyn::Model(biodyn::find_model("bicycle_1dof")).with_parameter("xi", xi_deg * kDeg);
    biodyn::Data data(model);
    const int v_index = 2 * model.num_segments() + 1;  // [T per segment, V per segment, T, V, T + V]
    double offset = NAN;
    for (int i = 0; i < 36; ++i) {
      const double theta4 = i * 10 * kDeg;
      biodyn::assemble(model, data, &theta4);
      data.qd.setZero();
      biodyn::compute_energy(model, data);
      const double difference = data.energy[v_index] - potential_energy(theta4, xi_deg * kDeg);
      if (i == 0) offset = difference;
      EXPECT_NEAR(difference, offset, 1e-12) << "xi " << xi_deg << " theta4 " << i * 10;
    }
  }
}

TEST(Equilibria, BadOptionsGiveClearErrors) {
  auto message = [](const std::map<std::string, double>& options) -> std::string {
    studies::StudyArgs args;
    args.options = options;
    try {
      run_study("bad", args);
    } catch (const biodyn::Error& e) {
      return e.what();
    }
    return "";
  };
  const std::string below = message({{"xi_min", -5}});
  EXPECT_NE(below.find("xi_min"), std::string::npos) << below;
  EXPECT_NE(below.find("[0, 180]"), std::string::npos) << below;
  const std::string above = message({{"xi_max", 200}});
  EXPECT_NE(above.find("xi_max"), std::string::npos) << above;
  EXPECT_NE(above.find("[0, 180]"), std::string::npos) << above;
  EXPECT_NE(message({{"xi_min", 100}, {"xi_max", 50}}).find("above xi_max"), std::string::npos);
  EXPECT_NE(message({{"step", 0}}).find("step"), std::string::npos);
  EXPECT_NE(message({{"samples", 4}}).find("samples"), std::string::npos);
  EXPECT_NE(message({{"xi", 85}}).find("unknown option 'xi'"), std::string::npos);
  for (const std::string& m : {below, above}) EXPECT_EQ(m.find('\n'), std::string::npos) << m;
}

}  // namespace
