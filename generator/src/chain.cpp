#include "chain.hpp"

#include <sstream>

namespace biodyn::gen {

std::string pendulum_chain_yaml(int n) {
  std::ostringstream y;
  y << "# Made by `biodyn-gen chain " << n << "`; do not edit (a test compares it).\n"
    << "# A planar chain of " << n << " uniform links hanging from a fixed pin at the origin\n"
    << "# (shared/spec/models.md section 4). q_i: absolute angle of link i from the\n"
    << "# downward vertical, counter-clockwise. u_i: torque at joint i, conjugate to\n"
    << "# the relative angle q_i - q_(i-1).\n"
    << "name: pendulum_chain_" << n << "\n"
    << "description: Planar chain of " << n << " uniform links hanging from a pin, absolute link angles.\n"
    << "planar: true\ngravity: [0, -g]\n\nparameters:\n"
    << "  g: {value: 9.81, unit: m/s^2, doc: gravitational acceleration}\n";
  for (int i = 1; i <= n; ++i)
    y << "  m" << i << ": {value: 1.0, unit: kg, doc: mass of link " << i << "}\n"
      << "  L" << i << ": {value: 0.5, unit: m, doc: length of link " << i << "}\n";
  y << "\ncoordinates:\n";
  for (int i = 1; i <= n; ++i)
    y << "  q" << i << ": {unit: rad, independent: true, doc: angle of link " << i << " from the downward vertical}\n";
  y << "\npoints:\n  j1: [0, 0]\n";
  for (int i = 1; i <= n; ++i)
    y << "  j" << i + 1 << ": [j" << i << ".x + L" << i << "*sin(q" << i << "), j" << i << ".y - L" << i << "*cos(q" << i
      << ")]\n";
  y << "\nsegments:\n";
  for (int i = 1; i <= n; ++i)
    y << "  link" << i << ": {mass: m" << i << ", inertia: m" << i << "*L" << i << "^2/12, angle: q" << i
      << ", com: [(j" << i << ".x + j" << i + 1 << ".x)/2, (j" << i << ".y + j" << i + 1 << ".y)/2]}\n";
  y << "\ninputs:\n";
  for (int i = 1; i <= n; ++i) {
    y << "  u" << i << ": {unit: N m, conjugate: q" << i;
    if (i > 1) y << " - q" << i - 1;
    y << ", doc: torque at joint " << i << "}\n";
  }
  y << "\noutputs:\n  tip_x: {expr: j" << n + 1 << ".x, unit: m, doc: tip of the last link}\n"
    << "  tip_y: {expr: j" << n + 1 << ".y, unit: m, doc: tip of the last link}\n";
  return y.str();
}

}  // namespace biodyn::gen
