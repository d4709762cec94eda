// The g_rank study against computations that do not go through it: at the
// points it reports, G with the loops closed by the runtime's own assemble
// (continuation from the reference configuration, where the study uses a
// closed form), and values of the independent SymPy reference
// (tests/independent/spec_models.py, a separate Lagrange derivation from the
// spec, with NumPy's SVD), pasted below with the command that made them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/analysis/study.hpp"
#include "biodyn/analysis/studies/g_rank.hpp"

namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180;

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    for (size_t i = 0; i < columns.size(); ++i)
      if (columns[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

Table read_csv(const fs::path& path) {
  Table t;
  std::ifstream in(path);
  std::string line, cell;
  std::getline(in, line);
  for (std::stringstream s(line); std::getline(s, cell, ',');) t.columns.push_back(cell);
  while (std::getline(in, line)) {
    t.rows.emplace_back();
    // An empty cell is a gap (CsvWriter::row_with_gaps): NaN here.
    for (std::stringstream s(line); std::getline(s, cell, ',');)
      t.rows.back().push_back(cell.empty() ? std::numeric_limits<double>::quiet_NaN() : std::stod(cell));
    if (!line.empty() && line.back() == ',') t.rows.back().push_back(std::numeric_limits<double>::quiet_NaN());
  }
  return t;
}

// A small run of the study (8 starts per seat, no map): about a second.
class GRankStudy : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("biodyn_study_g_rank_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    biodyn::studies::StudyArgs args;
    args.results_dir = dir_.string();
    args.options = {{"theta4_starts", 2}, {"theta3_starts", 2}, {"range_starts", 2}, {"map_step", 0}};
    std::ifstream in(biodyn::studies::run_study(biodyn::studies::find_study("g_rank"), args));
    summary_ = nlohmann::json::parse(in);
    points_ = read_csv(dir_ / "g_rank_points.csv");
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static fs::path dir_;
  static nlohmann::json summary_;
  static Table points_;
};
fs::path GRankStudy::dir_;
nlohmann::json GRankStudy::summary_;
Table GRankStudy::points_;

// Singular values of G at (theta3_l, theta3_r, theta4) in rad, the loops
// closed by the runtime's assemble.
Eigen::VectorXd singular_values(const biodyn::Model& model, biodyn::Data& data, const Eigen::Vector3d& q) {
  biodyn::assemble(model, data, q.data());
  data.qd.setZero();
  data.u.setZero();
  biodyn::forward_dynamics(model, data);
  biodyn::compute_g_matrix(model, data);
  return Eigen::JacobiSVD<Eigen::MatrixXd>(data.g_matrix).singularValues();
}

biodyn::Model seat_model(int seat) {
  const biodyn::Model model(biodyn::find_model("bicycle_3dof"));
  return seat == 0 ? model : model.with_preset("recumbent");
}

// Every point the study calls rank deficient is one where the runtime also
// finds sigma3 < 1e-5, where a leg is straight (knee angle 180 deg: the
// loop-closure Jacobian is singular, the edge of the region where the loops
// close), and where turning that leg's foot by 1e-6 rad either opens the
// loop or raises sigma3 (at least one of the two directions closes).
TEST_F(GRankStudy, RankDeficientPointsAreConfirmedAndLieWhereALegIsStraight) {
  const int seat = points_.column("seat [1]"), deficient = points_.column("rank_deficient [1]");
  int confirmed = 0;
  for (const auto& row : points_.rows) {
    if (row[deficient] != 1) continue;
    const biodyn::Model model = seat_model(static_cast<int>(row[seat]));
    biodyn::Data data(model);
    Eigen::Vector3d q(row[points_.column("theta3_l [rad]")], row[points_.column("theta3_r [rad]")],
                      row[points_.column("theta4 [rad]")]);
    const double sigma3 = singular_values(model, data, q)[2];
    EXPECT_LT(sigma3, 1e-5) << "at " << q.transpose() / kDeg;
    // The straighter leg: its knee angle theta1 + pi - theta2 is pi.
    double knee[2];
    for (int side = 0; side < 2; ++side) {
      const char* s = side ? "_r" : "_l";
      knee[side] = std::remainder(data.q[model.coordinate_index(std::string("theta1") + s)] + M_PI -
                                      data.q[model.coordinate_index(std::string("theta2") + s)],
                                  2 * M_PI);
    }
    const int straight = std::abs(std::abs(knee[0]) - M_PI) < std::abs(std::abs(knee[1]) - M_PI) ? 0 : 1;
    EXPECT_NEAR(std::abs(knee[straight]), M_PI, 1e-5) << "at " << q.transpose() / kDeg;
    int closing = 0;
    for (double step : {1e-6, -1e-6}) {
      Eigen::Vector3d nearby = q;
      nearby[straight] += step;
      try {
        EXPECT_GT(singular_values(model, data, nearby)[2], 100 * sigma3) << "at " << nearby.transpose() / kDeg;
        ++closing;
      } catch (const biodyn::Error&) {
        // Beyond the straight leg the loop cannot close.
      }
    }
    EXPECT_GE(closing, 1) << "at " << q.transpose() / kDeg;
    ++confirmed;
  }
  EXPECT_GE(confirmed, 8);
  int reported = 0;
  for (const auto& [name, seat_summary] : summary_["seats"].items()) {
    reported += seat_summary["rank_deficient_points"].get<int>();
    EXPECT_LT(seat_summary["largest_reach_margin_of_rank_deficient_points"].get<double>(), 1e-9) << name;
  }
  EXPECT_EQ(reported, confirmed);
}

// A point the study found (upright, start theta3 = (90, -90) deg, theta4 =
// 180 deg, with `biodyn study g_rank --set
// theta4_starts=2,theta3_starts=2,range_starts=2,map_step=0`): the left leg
// is straight near left BDC. SymPy reference values, from
//   /usr/bin/python3 -c "import sys; sys.path.insert(0, 'tests/independent');
//     import numpy as np; from spec_models import get_model, DEG;
//     m = get_model('bicycle_3dof'); r = m.evaluate_vectors([x * DEG for x in q], [0, 0, 0],
//     np.zeros(6), m.param_vector()); print(np.linalg.svd(r['G'], compute_uv=False))"
// at q and at q with theta3_l moved inward (larger reach margin) by d rad.
TEST(GRankReference, SympyConfirmsARankDeficientPointAndLargerSigma3Nearby) {
  const Eigen::Vector3d q(-20.244013640245551 * kDeg, -89.816513652755361 * kDeg, 265.39388319825679 * kDeg);
  const double sympy_sigma3 = 4.5176635467294527e-07;  // reach margin of the left leg 3.3e-16 m
  struct Nearby {
    double inward_rad, sympy_sigma3;
  };
  const Nearby nearby[] = {{1e-12, 1.1082272462507208e-05}, {1e-10, 0.00011078360140605069},
                           {1e-8, 0.0011077948683440491},   {1e-6, 0.011074001491296847},
                           {1e-4, 0.11003038525211992},     {1e-2, 0.81846894772908552}};
  EXPECT_LT(sympy_sigma3, 1e-5);
  const biodyn::Model model(biodyn::find_model("bicycle_3dof"));
  biodyn::Data data(model);
  EXPECT_LT(singular_values(model, data, q)[2], 1e-5);
  double previous = sympy_sigma3;
  for (const Nearby& n : nearby) {
    // Inward is toward larger theta3_l here (the reference's margin grows).
    Eigen::Vector3d p = q;
    p[0] += n.inward_rad;
    const double sigma3 = singular_values(model, data, p)[2];
    // sigma3 goes as the square root of the reach margin, about 0.18 m/rad
    // times the inward turn; both loop solves close to about 1e-14 m, so the
    // two sigma3 may differ by about 1e-14 / (2 * 0.18 * inward) relative.
    const double tolerance = std::max(1e-9, 3e-14 / n.inward_rad);
    EXPECT_NEAR(sigma3, n.sympy_sigma3, tolerance * n.sympy_sigma3) << "inward " << n.inward_rad << " rad";
    EXPECT_GT(n.sympy_sigma3, previous);
    previous = n.sympy_sigma3;
  }
}

// G has neither gravity nor an absolute direction in it, so the recumbent
// seat (xi = 20 deg) has the upright G with every angle turned by -65 deg;
// the study reports this, and SymPy gives (same command as above)
// sigma = [15.57039123717366, 6.095963444830312, 2.0242391598511587] upright
// at (30, 100, 120) deg and [15.570391237173656, 6.095963444830309,
// 2.024239159851159] recumbent at (-35, 35, 55) deg.
TEST_F(GRankStudy, RecumbentIsTheUprightSeatTurned) {
  const double sympy[3] = {15.57039123717366, 6.095963444830312, 2.0242391598511587};
  for (int seat = 0; seat < 2; ++seat) {
    const biodyn::Model model = seat_model(seat);
    biodyn::Data data(model);
    const Eigen::Vector3d q = seat == 0 ? Eigen::Vector3d(30, 100, 120) * kDeg : Eigen::Vector3d(-35, 35, 55) * kDeg;
    const Eigen::VectorXd s = singular_values(model, data, q);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(s[k], sympy[k], 1e-12 * sympy[0]) << "seat " << seat;
  }
  EXPECT_NEAR(summary_["recumbent_is_upright_turned"]["turn"].get<double>(), 65 * kDeg, 1e-9);
  EXPECT_LT(
      summary_["recumbent_is_upright_turned"]["largest_singular_value_difference_relative_to_sigma1"].get<double>(),
      1e-12);
}

TEST(GRankOptions, UnknownOptionIsAnError) {
  biodyn::studies::StudyArgs args;
  args.results_dir =
      (fs::temp_directory_path() / ("biodyn_study_g_rank_options_" + std::to_string(::getpid()))).string();
  args.options = {{"theta5_starts", 3}};
  try {
    biodyn::studies::run_study(biodyn::studies::find_study("g_rank"), args);
    ADD_FAILURE() << "no error";
  } catch (const biodyn::Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown option 'theta5_starts'"), std::string::npos) << e.what();
  }
  fs::remove_all(args.results_dir);
}

}  // namespace

// ----- the compute half, called directly (no files) ---------------------------

namespace {

// sigma3 near a straight left leg against docs/studies/g_rank.md's table
// (3 digits), each foot angle the last before the reach margin drops below
// the target (Boost.Math's TOMS 748); a small search's counts add up.
TEST(GRankCompute, Sigma3NearAStraightLegAndSmallSearch) {
  biodyn::studies::GRankOptions options;
  options.theta4_starts = 2;
  options.theta3_starts = 2;
  options.range_starts = 1;
  options.map_step = 0;
  const biodyn::Model model(biodyn::find_model("bicycle_3dof"));
  const biodyn::studies::GRankResult r = biodyn::studies::compute_g_rank(model, options);
  const double margins[] = {1e-3, 1e-5, 1e-7, 1e-9, 1e-11, 1e-13};
  const double sigma3[] = {0.682, 0.0760, 0.00757, 7.57e-4, 7.57e-5, 7.57e-6};
  ASSERT_EQ(r.near_straight.size(), 6u);
  for (int k = 0; k < 6; ++k) {
    EXPECT_GT(r.near_straight[k].margin, margins[k]) << k;
    EXPECT_LT(r.near_straight[k].margin, margins[k] * (1 + 1e-3) + 1e-15) << k;
    EXPECT_NEAR(r.near_straight[k].sigma3, sigma3[k], 0.006 * sigma3[k]) << k;
  }
  EXPECT_NEAR(r.turn, 65 * kDeg, 1e-12);
  EXPECT_LT(r.turned_difference, 1e-12);
  ASSERT_EQ(r.seats.size(), 2u);
  for (const auto& seat : r.seats) {
    EXPECT_EQ(seat.runs, static_cast<int>(seat.points.size())) << seat.name;
    EXPECT_EQ(seat.straight[0] + seat.straight[1], seat.deficient) << seat.name;
    int deficient = 0;
    for (const auto& p : seat.points) deficient += p.deficient;
    EXPECT_EQ(deficient, seat.deficient) << seat.name;
    EXPECT_GT(seat.runs, 0) << seat.name;
  }
}

}  // namespace
