// Helpers the cycling studies share: sweeping the crank through a revolution
// with the loops closed at every step, and unit conversions.
#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "biodyn/dynamics.hpp"

namespace biodyn::studies {

inline constexpr double kPi = 3.14159265358979323846;
inline double deg(double rad) { return rad * 180.0 / kPi; }
inline double rad(double deg) { return deg * kPi / 180.0; }
/// An angle in [0, 2 pi).
inline double wrap_positive(double a) {
  a = std::fmod(a, 2 * kPi);
  return a < 0 ? a + 2 * kPi : a;
}

/// The index of the model's point `name`; Error naming `study`, which needs it.
int point_index(const ModelInfo& info, const char* name, const char* study);

/// Both legs of bicycle_3dof in closed form (models.md section 3): ankle
/// A = l5 e(crank) + l3 e(theta3) (the right crank at crank + pi), knee K with
/// |K - A| = l2 and |H - K| = l1 to the left of the directed line A -> H (the
/// model's branch, sin(theta2 - theta1) > 0). Studies that jump between
/// configurations far apart use it to start Newton on the intended branch
/// (continuation from the reference configuration can fail on the way
/// through places where a leg cannot reach) and to find where a leg cannot
/// reach; solve_positions then polishes the result with the model's kernels.
class CyclistLegs {
 public:
  explicit CyclistLegs(const Model& model);

  /// Ankle of the leg on `side` (0 left, 1 right), m.
  Eigen::Vector2d ankle(int side, double foot, double crank) const;
  /// Hip-to-ankle distance of one leg, m.
  double reach(int side, double foot, double crank) const { return (hip_ - ankle(side, foot, crank)).norm(); }
  /// l1 + l2 - |H - A| (m): how far the leg is from straight; <= 0: it cannot reach.
  double reach_margin(int side, double foot, double crank) const { return l1_ + l2_ - reach(side, foot, crank); }
  bool reaches(double distance) const { return std::abs(l1_ - l2_) < distance && distance < l1_ + l2_; }
  /// Whether both loops close at every crank angle with both feet at `foot`:
  /// over a revolution either ankle runs round the circle of radius l5 about
  /// l3 e(foot), so the hip-to-ankle distance spans |H - l3 e(foot)| -+ l5.
  bool closes_whole_revolution(double foot) const;
  /// Calf and thigh angles of one leg (rad); false when the leg cannot reach.
  bool leg_angles(int side, double foot, double crank, double& calf, double& thigh) const;
  /// Knee-ankle-toe angle phi = pi - theta2 + theta3 in [0, 2 pi); NaN when
  /// the leg cannot reach.
  double phi(int side, double foot, double crank) const;
  /// Sets data.q at x = (theta3_l, theta3_r, theta4) with both loops closed;
  /// false when a leg cannot reach.
  bool close(const Model& model, Data& data, const double* x) const;
  int foot(int side) const { return foot_[side]; }
  int calf(int side) const { return calf_[side]; }
  int thigh(int side) const { return thigh_[side]; }
  int crank() const { return crank_; }
  double leg_length() const { return l1_ + l2_; }

 private:
  double l1_, l2_, l3_, l5_;
  Eigen::Vector2d hip_;
  int foot_[2], calf_[2], thigh_[2], crank_;
};

/// The physical range of the foot, phi in [gamma1, gamma2] for both feet.
struct FootRange {
  std::string name;
  double gamma1, gamma2;  // rad
  /// How far (rad) the two phi lie outside the range; 0 inside.
  double violation(double phi_l, double phi_r) const;
  /// Whether phi from `lo` to `hi` (rad) lies inside.
  bool holds(double lo, double hi) const { return lo >= gamma1 && hi <= gamma2; }
};
/// The ranges of bicycle_3dof's presets "physiological" and "seed_compatible",
/// applied to `base` (the user's other parameters kept).
std::vector<FootRange> foot_ranges(const Model& base);

/// Assembles `model` at the independent coordinates `q_independent` (the
/// crank angle among them) and turns the crank (independent coordinate
/// "theta4") through `turn` radians in `steps` equal steps, closing the loops
/// from the previous solution at each (branch continuity). `visit(step,
/// theta4)` is called at the start (step 0) and after every step, with
/// data.q consistent; it may fill data.qd and call the dynamics. A failure
/// is rethrown as an Error naming the crank angle and the changed parameters.
void sweep_crank(const Model& model, Data& data, const Eigen::VectorXd& q_independent, int steps, double turn,
                 const std::function<void(int step, double theta4)>& visit);

/// A root of f in [a, b], where f(a) = fa and f(b) = fb have opposite signs
/// (or one is zero), to `tolerance` in the argument (TOMS 748, Boost.Math).
double refine_root(const std::function<double(double)>& f, double a, double b, double fa, double fb, double tolerance);

/// The message of `e` with the crank angle and the changed parameters added.
std::string at_crank_angle(const Model& model, double theta4, const std::exception& e);

}  // namespace biodyn::studies
