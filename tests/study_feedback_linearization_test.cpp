// The feedback_linearization study against computations that do not go
// through it: its torques fed back into the runtime's forward dynamics (with
// the loops closed by assemble rather than the study's closed form), the
// convergence of its quadrature, and the effort integral of the independent
// SymPy reference (tests/independent/spec_models.py) with NumPy's
// pseudo-inverse and SciPy's adaptive quadrature, pasted below with the
// command that made it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/SVD>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/analysis/study.hpp"
#include "biodyn/analysis/studies/feedback_linearization.hpp"
#include "study_test_helpers.hpp"

namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180;

fs::path results_dir(const std::string& name) {
  return fs::temp_directory_path() /
         ("biodyn_study_feedback_linearization_test_" + name + "_" + std::to_string(::getpid()));
}

// Runs the study without the effort sweep (profiles at theta3 = 30 deg only)
// and returns its summary.
nlohmann::json run(const fs::path& dir, std::map<std::string, double> options) {
  biodyn::studies::StudyArgs args;
  args.results_dir = dir.string();
  args.options = std::move(options);
  args.options["sweep"] = 0;
  std::ifstream in(biodyn::studies::run_study(biodyn::studies::find_study("feedback_linearization"), args));
  return nlohmann::json::parse(in);
}

// The study's torques, applied to the model with the state rebuilt from the
// profile table, give the accelerations it was asked for: both feet still,
// the crank at K4c. And they are the minimum-norm torques: they have no part
// in the null space of G.
TEST(FeedbackLinearization, TorquesGiveTheWantedAccelerationsInForwardDynamics) {
  const fs::path dir = results_dir("forward");
  fs::remove_all(dir);
  run(dir, {{"steps", 400}});
  const study_test::Csv t = study_test::read_csv(dir / "feedback_linearization_profiles.csv");
  const char* inputs[] = {"u_al", "u_ar", "u_hl", "u_hr", "u_kl", "u_kr"};
  int checked = 0;
  for (size_t r = 0; r < t.rows.size(); r += 37) {
    const auto& row = t.rows[r];
    const int seat = static_cast<int>(row[t.column("seat")]);
    biodyn::Model model(biodyn::find_model("bicycle_3dof"));
    if (seat == 2) model = model.with_preset("recumbent");
    ASSERT_NE(seat, 1) << "the raised seat has no profile at 30 deg";
    biodyn::Data data(model);
    const double theta4 = row[t.column("theta4")];
    const Eigen::Vector3d q(30 * kDeg, 30 * kDeg, theta4);
    biodyn::assemble(model, data, q.data());
    data.qd.setZero();
    data.qd[model.coordinate_index("theta4")] = row[t.column("theta4_rate")];
    biodyn::solve_velocities(model, data);
    for (int j = 0; j < 6; ++j) data.u[model.input_index(inputs[j])] = row[t.column(inputs[j])];
    biodyn::forward_dynamics(model, data);
    EXPECT_NEAR(data.qdd_independent[0], 0, 1e-9) << "theta4 = " << theta4 / kDeg << " deg, seat " << seat;
    EXPECT_NEAR(data.qdd_independent[1], 0, 1e-9) << "theta4 = " << theta4 / kDeg << " deg, seat " << seat;
    EXPECT_NEAR(data.qdd_independent[2], 10, 1e-9) << "theta4 = " << theta4 / kDeg << " deg, seat " << seat;
    biodyn::compute_g_matrix(model, data);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(data.g_matrix, Eigen::ComputeFullV);
    const Eigen::VectorXd null_part = svd.matrixV().rightCols(3).transpose() * data.u;
    EXPECT_LT(null_part.norm(), 1e-12 * data.u.norm()) << "theta4 = " << theta4 / kDeg << " deg, seat " << seat;
    ++checked;
  }
  EXPECT_GE(checked, 15);
  fs::remove_all(dir);
}

// Halving Simpson's step (800 against 400 intervals) changes the effort by
// less than 1e-6 relative, and the result agrees with the SymPy reference
// integrated adaptively. Reference values, from
//   /usr/bin/python3 - <<EOF
//   import sys, math; sys.path.insert(0, 'tests/independent')
//   import numpy as np; from scipy.integrate import quad; from spec_models import get_model, DEG
//   m = get_model('bicycle_3dof')
//   def uu(t, pv, K=10.0, foot=30 * DEG):
//       r = m.evaluate_vectors([foot, foot, 0.5 * K * t * t], [0, 0, K * t], np.zeros(6), pv)
//       u = np.linalg.pinv(r['G']) @ (np.array([0, 0, K]) - np.linalg.solve(r['Mr'], r['Fr']))
//       return u @ u
//   for preset in (None, 'recumbent'):
//       pv = m.param_vector(preset=preset)
//       print(quad(lambda t: uu(t, pv), 0, math.sqrt(4 * math.pi / 10), epsabs=0, epsrel=1e-12, limit=400))
//   EOF
// (theta4_0 = 0, K4c = 10 rad/s^2, feet at 30 deg; quad's error estimates
// 1.1e-11 and 2.4e-11).
TEST(FeedbackLinearization, EffortConvergesAndAgreesWithTheSympyReference) {
  const struct {
    const char* seat;
    double sympy_effort;
  } cases[] = {{"upright", 187.06746353395}, {"recumbent", 206.401113065157}};
  const fs::path dir = results_dir("effort");
  fs::remove_all(dir);
  const nlohmann::json coarse = run(dir, {{"steps", 400}}), fine = run(dir, {{"steps", 800}});
  for (const auto& c : cases) {
    const double e400 = coarse["profile"][c.seat]["effort"].get<double>();
    const double e800 = fine["profile"][c.seat]["effort"].get<double>();
    EXPECT_LT(std::abs(e800 - e400) / e800, 1e-6) << c.seat;
    EXPECT_NEAR(e800, c.sympy_effort, 1e-6 * c.sympy_effort) << c.seat;
  }
  EXPECT_NEAR(fine["revolution_time"].get<double>(), std::sqrt(4 * M_PI / 10), 1e-15);
  fs::remove_all(dir);
}

// Bad input: one line naming what is wrong.
TEST(FeedbackLinearization, RejectsAnkleAnglesWhereTheLoopsCannotCloseAndBadOptions) {
  const fs::path dir = results_dir("errors");
  const auto message = [&](std::map<std::string, double> options) -> std::string {
    try {
      run(dir, std::move(options));
    } catch (const biodyn::Error& e) {
      return e.what();
    }
    return "(no error)";
  };
  // Upright, both feet at -90 deg (toes straight up): the legs are too short
  // near the bottom of the revolution.
  const std::string reach = message({{"theta3", -90}, {"steps", 4}});
  EXPECT_NE(reach.find("theta3 = -90.00 deg"), std::string::npos) << reach;
  EXPECT_NE(reach.find("at crank angle theta4 = "), std::string::npos) << reach;
  EXPECT_EQ(reach.find('\n'), std::string::npos) << reach;
  const std::string acceleration = message({{"K4c", 0}});
  EXPECT_NE(acceleration.find("K4c must be > 0"), std::string::npos) << acceleration;
  const std::string negative = message({{"K4c", -10}});
  EXPECT_NE(negative.find("K4c must be > 0"), std::string::npos) << negative;
  const std::string unknown = message({{"K4", 10}});
  EXPECT_NE(unknown.find("unknown option 'K4'"), std::string::npos) << unknown;
  fs::remove_all(dir);
}

}  // namespace

// The compute half on its own, without files: the profiles hold every node
// (the raised seat, whose legs cannot reach at 30 deg, says why it has none),
// their effort is Simpson's rule over those nodes, and each sweep's optimum
// is no worse than any grid angle where the loops close, inside the
// intervals where they close, and at least the optimum inside each range.
TEST(FeedbackLinearizationCompute, ProfilesAndSweepsHoldTogether) {
  biodyn::studies::FeedbackLinearizationOptions options;
  options.motion.steps = 200;
  options.ankle_step = 15;
  const auto r = biodyn::studies::compute_feedback_linearization(biodyn::Model(biodyn::find_model("bicycle_3dof")),
                                                                 options);
  ASSERT_EQ(r.seats.size(), 3u);
  ASSERT_EQ(r.profiles.size(), 3u);
  ASSERT_EQ(r.sweeps.size(), 3u);
  EXPECT_FALSE(r.profiles[1].skipped.empty());
  EXPECT_NE(r.profiles[1].skipped.find("cannot reach"), std::string::npos) << r.profiles[1].skipped;
  for (int k : {0, 2}) {
    const auto& p = r.profiles[k];
    ASSERT_TRUE(p.skipped.empty()) << p.skipped;
    ASSERT_EQ(p.nodes.size(), 201u);
    const double h = options.motion.duration() / 200;
    double simpson = 0;
    for (size_t i = 0; i < p.nodes.size(); ++i)
      simpson += (i == 0 || i == 200 ? 1 : i % 2 ? 4 : 2) * p.nodes[i].u.squaredNorm();
    EXPECT_NEAR(p.effort.value, simpson * h / 3, 1e-12 * p.effort.value);
    EXPECT_NEAR(p.nodes.back().time, options.motion.duration(), 1e-12);
    double largest = 0;
    for (const auto& n : p.nodes) largest = std::max(largest, n.u.cwiseAbs().maxCoeff());
    EXPECT_DOUBLE_EQ(p.peak.maxCoeff(), largest);
  }
  for (const auto& s : r.sweeps) {
    ASSERT_EQ(s.rows.size(), 24u);
    ASSERT_TRUE(s.optimum.has_value());
    int closing = 0;
    for (const auto& row : s.rows) {
      if (!row.closes) continue;
      ++closing;
      EXPECT_LE(s.optimum->effort, row.effort.value * (1 + 1e-12)) << row.foot;
    }
    EXPECT_GT(closing, 0);
    bool inside = false;
    for (const auto& interval : s.closing) {
      const double f = s.optimum->theta3 * 180 / M_PI;
      for (double shifted : {f, f + 360}) inside = inside || (shifted >= interval.first && shifted <= interval.second);
    }
    EXPECT_TRUE(inside) << s.optimum->theta3;
    ASSERT_EQ(s.in_range.size(), 2u);
    for (const auto& in : s.in_range) {
      if (!in.optimum) continue;
      EXPECT_GE(in.optimum->effort, s.optimum->effort * (1 - 1e-12));
    }
    ASSERT_TRUE(s.shifted_optimum.has_value());
    EXPECT_NEAR(s.shifted_start, M_PI / 2, 1e-15);
  }
}
