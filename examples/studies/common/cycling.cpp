#include "cycling.hpp"

#include <boost/math/tools/toms748_solve.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>

#include "biodyn/error.hpp"

namespace biodyn::studies {

double refine_root(const std::function<double(double)>& f, double a, double b, double fa, double fb, double tolerance) {
  if (fa == 0) return a;
  if (fb == 0) return b;
  if ((fa > 0) == (fb > 0)) throw Error("refine_root: the interval does not bracket a root");
  std::uintmax_t iterations = 200;
  const auto bracket = boost::math::tools::toms748_solve(
      f, a, b, fa, fb, [tolerance](double lo, double hi) { return std::abs(hi - lo) <= tolerance; }, iterations);
  return 0.5 * (bracket.first + bracket.second);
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

}  // namespace biodyn::studies
