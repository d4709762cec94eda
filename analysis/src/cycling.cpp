#include "biodyn/analysis/cycling.hpp"

#include <boost/math/tools/toms748_solve.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <cstdio>

#include "biodyn/error.hpp"

namespace biodyn::studies {

double FootRange::violation(double phi_l, double phi_r) const {
  double v = 0;
  for (double phi : {phi_l, phi_r}) v += std::max(0.0, gamma1 - phi) + std::max(0.0, phi - gamma2);
  return v;
}

std::vector<FootRange> foot_ranges(const Model& base) {
  std::vector<FootRange> ranges;
  for (const char* preset : {"physiological", "seed_compatible"}) {
    const Model m = base.with_preset(preset);
    ranges.push_back(
        {preset, m.parameters()[m.parameter_index("gamma1")], m.parameters()[m.parameter_index("gamma2")]});
  }
  return ranges;
}

double refine_root(const std::function<double(double)>& f, double a, double b, double fa, double fb, double tolerance) {
  if (fa == 0) return a;
  if (fb == 0) return b;
  if ((fa > 0) == (fb > 0)) throw Error("refine_root: the interval does not bracket a root");
  std::uintmax_t iterations = 200;
  const auto bracket = boost::math::tools::toms748_solve(
      f, a, b, fa, fb, [tolerance](double lo, double hi) { return std::abs(hi - lo) <= tolerance; }, iterations);
  return 0.5 * (bracket.first + bracket.second);
}

CyclistLegs::CyclistLegs(const Model& model) {
  const auto p = [&](const char* name) { return model.parameters()[model.parameter_index(name)]; };
  l1_ = p("l1"), l2_ = p("l2"), l3_ = p("l3"), l5_ = p("l5");
  hip_ = p("d") * Eigen::Vector2d(std::cos(p("xi")), std::sin(p("xi")));
  for (int side = 0; side < 2; ++side) {
    const char* s = side ? "_r" : "_l";
    foot_[side] = model.coordinate_index(std::string("theta3") + s);
    calf_[side] = model.coordinate_index(std::string("theta2") + s);
    thigh_[side] = model.coordinate_index(std::string("theta1") + s);
  }
  crank_ = model.coordinate_index("theta4");
}

Eigen::Vector2d CyclistLegs::ankle(int side, double foot, double crank) const {
  const double c = crank + side * kPi;
  return l5_ * Eigen::Vector2d(std::cos(c), std::sin(c)) + l3_ * Eigen::Vector2d(std::cos(foot), std::sin(foot));
}

bool CyclistLegs::closes_whole_revolution(double foot) const {
  const double centre = (hip_ - l3_ * Eigen::Vector2d(std::cos(foot), std::sin(foot))).norm();
  return std::abs(l1_ - l2_) < centre - l5_ && centre + l5_ < l1_ + l2_;
}

bool CyclistLegs::leg_angles(int side, double foot, double crank, double& calf, double& thigh) const {
  const Eigen::Vector2d a = ankle(side, foot, crank), to_hip = hip_ - a;
  const double dist = to_hip.norm();
  if (!reaches(dist)) return false;
  const Eigen::Vector2d along_dir = to_hip / dist, left(-along_dir.y(), along_dir.x());
  const double along = (l2_ * l2_ - l1_ * l1_ + dist * dist) / (2 * dist);
  const Eigen::Vector2d knee = a + along * along_dir + std::sqrt(std::max(0.0, l2_ * l2_ - along * along)) * left;
  calf = std::atan2(knee.y() - a.y(), knee.x() - a.x());
  thigh = std::atan2(hip_.y() - knee.y(), hip_.x() - knee.x());
  return true;
}

double CyclistLegs::phi(int side, double foot, double crank) const {
  double calf, thigh;
  if (!leg_angles(side, foot, crank, calf, thigh)) return std::numeric_limits<double>::quiet_NaN();
  return wrap_positive(kPi - calf + foot);
}

bool CyclistLegs::close(const Model& model, Data& data, const double* x) const {
  for (int side = 0; side < 2; ++side) {
    double calf, thigh;
    if (!leg_angles(side, x[side], x[2], calf, thigh)) return false;
    data.q[foot_[side]] = x[side];
    data.q[calf_[side]] = calf;
    data.q[thigh_[side]] = thigh;
  }
  data.q[crank_] = x[2];
  solve_positions(model, data);
  return true;
}

std::string at_crank_angle(const Model& model, double theta4, const std::exception& e) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", deg(theta4));
  const std::string changed = model.changed_parameters();
  return std::string("at crank angle theta4 = ") + buf + " deg" + (changed.empty() ? "" : " with " + changed) + ": " +
         e.what();
}

void sweep_crank(const Model& model, Data& data, const Eigen::VectorXd& q_independent, int steps, double turn,
                 const std::function<void(int step, double theta4)>& visit) {
  const int crank = model.independent_position("theta4");
  const int crank_q = model.info().independent_index[crank];
  const double start = q_independent[crank];
  double theta4 = start;
  try {
    assemble(model, data, q_independent.data());
    visit(0, theta4);
    for (int s = 1; s <= steps; ++s) {
      theta4 = start + turn * s / steps;
      data.q[crank_q] = theta4;
      solve_positions(model, data);
      visit(s, theta4);
    }
  } catch (const Error& e) {
    throw Error(at_crank_angle(model, theta4, e));
  }
}

int point_index(const ModelInfo& info, const char* name, const char* study) {
  for (int i = 0; i < info.num_points; ++i)
    if (std::string_view(info.points[i].name) == name) return i;
  throw Error(std::string(info.name) + ": no point '" + name + "' (" + study + " needs the points of bicycle_3dof)");
}

}  // namespace biodyn::studies
