// The muscle curves of biodyn/muscle.hpp against an independent
// implementation of De Groote, Kinney, Rao and Fregly 2016 (Ann Biomed Eng
// 44:2922), written here from the paper's supplementary equations S1-S4 and
// eq. 1-2 with its published (three-digit) constants, at tabulated points;
// and the curves' own values where a textbook Hill model has 1 or 0
// (docs/muscles.md, "The curves at their reference points").
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "biodyn/muscle.hpp"

namespace {

// --- De Groote et al. 2016, supplement (written out, not shared with the runtime) ---

// S1, tendon force-length: f_T = c1 exp(k_T (l~T - c2)) - c3.
double tendon(double lt, double kt) { return 0.2 * std::exp(kt * (lt - 0.995)) - 0.25; }

// S2, active force-length: three Gaussian-like terms,
// b1 exp(-0.5 (l - b2)^2 / (b3 + b4 l)^2).
double active(double l) {
  const double b[3][4] = {{0.815, 1.055, 0.162, 0.063}, {0.433, 0.717, -0.030, 0.200}, {0.1, 1.0, 0.354, 0.0}};
  double sum = 0;
  for (const auto& g : b) {
    const double den = g[2] + g[3] * l;
    sum += g[0] * std::exp(-0.5 * std::pow(l - g[1], 2) / (den * den));
  }
  return sum;
}

// S3, passive force-length: (exp(k_PE (l - 1) / e0) - 1) / (exp(k_PE) - 1), k_PE = 4, e0 = 0.6.
double passive(double l) { return (std::exp(4.0 * (l - 1.0) / 0.6) - 1.0) / (std::exp(4.0) - 1.0); }

// S4, force-velocity: d1 log((d2 v + d3) + sqrt((d2 v + d3)^2 + 1)) + d4.
double velocity(double v) {
  const double s = -8.149 * v - 0.374;
  return -0.318 * std::log(s + std::sqrt(s * s + 1.0)) + 0.886;
}

// Eq. 1-2, activation dynamics with the smooth switch f = 0.5 tanh(b (e - a)), b = 0.1:
// da/dt = [ (f + 0.5) / (tau_a (0.5 + 1.5 a)) + (0.5 + 1.5 a) (0.5 - f) / tau_d ] (e - a).
double activation(double e, double a, double tau_a, double tau_d) {
  const double f = 0.5 * std::tanh(0.1 * (e - a));
  return ((f + 0.5) / (tau_a * (0.5 + 1.5 * a)) + (0.5 + 1.5 * a) * (0.5 - f) / tau_d) * (e - a);
}

// The relative agreement asked of two implementations of one formula in
// double precision (different operation order, log(x + sqrt(x^2 + 1)) vs asinh).
constexpr double kTol = 1e-13;

void expect_near_rel(double a, double b, const char* what, double x) {
  EXPECT_NEAR(a, b, kTol * std::max(1.0, std::abs(b))) << what << " at " << x;
}

TEST(MuscleCurves, ActiveForceLengthMatchesThePublishedGaussians) {
  for (double l = 0.3; l <= 1.9001; l += 0.05) expect_near_rel(biodyn::muscle::active_force_length(l), active(l), "f_L", l);
  // The shape the paper fits: a plateau at optimal length, the ascending limb
  // to about 0.5 l_opt, the descending limb to about 1.6 l_opt.
  EXPECT_GT(active(1.0), active(0.8));
  EXPECT_GT(active(1.0), active(1.2));
  EXPECT_LT(active(0.5), 0.25);
  EXPECT_LT(active(1.7), 0.25);
}

TEST(MuscleCurves, PassiveForceLengthMatchesThePublishedExponential) {
  for (double l = 0.5; l <= 1.8001; l += 0.05) expect_near_rel(biodyn::muscle::passive_force_length(l), passive(l), "f_PE", l);
  EXPECT_DOUBLE_EQ(passive(1.0), 0.0);
  EXPECT_NEAR(passive(1.6), 1.0, 1e-15);  // one F_max at 60 % fibre strain (e0 = 0.6)
}

TEST(MuscleCurves, ForceVelocityAndItsInverseMatchThePublishedCurve) {
  for (double v = -1.0; v <= 1.0001; v += 0.05) {
    expect_near_rel(biodyn::muscle::force_velocity(v), velocity(v), "f_V", v);
    EXPECT_NEAR(biodyn::muscle::force_velocity_inverse(velocity(v)), v, 1e-12) << "f_V^-1 at " << v;
  }
  // Shortening at v_max leaves almost no force; lengthening gives more than isometric.
  EXPECT_NEAR(velocity(-1.0), 0.0, 0.02);
  EXPECT_GT(velocity(0.5), 1.4);
}

TEST(MuscleCurves, TendonForceLengthAndItsInverseMatchThePublishedCurve) {
  for (double kt : {35.0, 20.0, 50.0})
    for (double lt = 0.98; lt <= 1.06001; lt += 0.005) {
      expect_near_rel(biodyn::muscle::tendon_force_length(lt, kt), tendon(lt, kt), "f_T", lt);
      EXPECT_NEAR(biodyn::muscle::tendon_force_length_inverse(tendon(lt, kt), kt), lt, 1e-12) << "f_T^-1 at " << lt;
    }
  // The default k_T = 35 stretches the tendon by about 5 % at F_max.
  EXPECT_NEAR(biodyn::muscle::tendon_force_length_inverse(1.0), 1.049, 0.002);
  EXPECT_DOUBLE_EQ(biodyn::muscle::tendon_force_length(1.0), biodyn::muscle::tendon_force_length(1.0, 35));
}

TEST(MuscleCurves, ActivationRateMatchesEquationsOneAndTwo) {
  const std::vector<double> levels = {0.0, 0.01, 0.1, 0.3, 0.5, 0.8, 1.0};
  for (double e : levels)
    for (double a : levels)
      for (auto [ta, td] : {std::pair{0.015, 0.060}, std::pair{0.010, 0.040}})
        EXPECT_NEAR(biodyn::muscle::activation_rate(e, a, ta, td), activation(e, a, ta, td),
                    kTol * std::max(1.0, std::abs(activation(e, a, ta, td))))
            << "e " << e << " a " << a;
  // Activation rises faster than it falls (tau_act < tau_deact), and rests at a = e.
  EXPECT_GT(activation(1.0, 0.5, 0.015, 0.06), -activation(0.0, 0.5, 0.015, 0.06));
  EXPECT_EQ(activation(0.4, 0.4, 0.015, 0.06), 0.0);
}

// The reference points: optimal length, zero velocity, slack length.
// The published constants do not put the curves at 1 (or 0) there; biodyn
// uses them as published, so these are the values it computes with.
TEST(MuscleCurves, ValuesAtTheReferencePointsAreThePublishedConstants) {
  EXPECT_NEAR(biodyn::muscle::active_force_length(1.0), 0.99933, 5e-6);
  EXPECT_NEAR(active(1.0), 0.99933, 5e-6);
  EXPECT_NEAR(biodyn::muscle::force_velocity(0.0), 1.00232, 5e-6);
  EXPECT_NEAR(velocity(0.0), 1.00232, 5e-6);
  EXPECT_NEAR(biodyn::muscle::tendon_force_length(1.0), -0.011749, 5e-6);
  EXPECT_NEAR(tendon(1.0, 35), -0.011749, 5e-6);
  EXPECT_DOUBLE_EQ(biodyn::muscle::passive_force_length(1.0), 0.0);
}

// A rigid-tendon muscle at optimal fibre length, full activation and zero
// velocity pulls F_max f_L(1) f_V(0) cos(alpha_opt), the curves' own values.
TEST(MuscleCurves, IsometricForceAtOptimalLengthIsMaxForceTimesTheCurvesThere) {
  biodyn::muscle::Parameters p;
  p.max_isometric_force = 5000;
  p.optimal_fiber_length = 0.087;
  p.tendon_slack_length = 0.136;
  p.pennation_angle = 3 * M_PI / 180;
  // Fibre at l_opt: the line of action is l_opt cos(alpha_opt) long.
  const double length = p.tendon_slack_length + p.optimal_fiber_length * std::cos(p.pennation_angle);
  const biodyn::muscle::Values v = biodyn::muscle::evaluate(p, length, 0.0, 1.0, 0.0, "vasti");
  EXPECT_NEAR(v.fiber_length, p.optimal_fiber_length, 1e-15);
  EXPECT_NEAR(v.pennation, p.pennation_angle, 1e-14);
  EXPECT_NEAR(v.tendon_force, 5000 * active(1.0) * velocity(0.0) * std::cos(p.pennation_angle), 1e-9);
  // Half activation, shortening at a quarter of v_max, fibre at 1.2 l_opt (adds passive force).
  const double l = 1.2 * p.optimal_fiber_length, h = p.optimal_fiber_length * std::sin(p.pennation_angle);
  const double w = std::sqrt(l * l - h * h), cos_alpha = w / l;
  const double vm = -0.25 * p.max_contraction_velocity * p.optimal_fiber_length;  // fibre velocity
  const biodyn::muscle::Values u = biodyn::muscle::evaluate(p, p.tendon_slack_length + w, vm / cos_alpha, 0.5, 0.0, "vasti");
  EXPECT_NEAR(u.fiber_velocity, vm, 1e-12);
  EXPECT_NEAR(u.tendon_force, 5000 * (0.5 * active(1.2) * velocity(-0.25) + passive(1.2)) * cos_alpha, 1e-9);
}

}  // namespace
