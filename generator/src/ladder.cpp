#include "ladder.hpp"

#include <sstream>

namespace biodyn::gen {
namespace {

void header(std::ostringstream& y, int n, bool bodies, const char* what) {
  y << "# Made by `biodyn-gen ladder " << n << (bodies ? " --bodies" : "") << "`; do not edit.\n"
    << "# A ladder of " << n << " four-bar loops in series: two rails of " << n << " uniform links\n"
    << "# hanging from pins at (0, 0) and (w, 0), joined at every joint by a rung of\n"
    << "# length w. " << what << "\n"
    << "# u_k: torque at joint k of the left rail.\n"
    << "name: " << (bodies ? "loop_ladder_bodies_" : "loop_ladder_") << n << "\n"
    << "description: Ladder of " << n << " four-bar loops in series (" << (bodies ? "body" : "link angle")
    << " coordinates).\n"
    << "planar: true\ngravity: [0, -g]\n\nparameters:\n"
    << "  g: {value: 9.81, unit: m/s^2, doc: gravitational acceleration}\n"
    << "  L: {value: 0.5, unit: m, doc: length of every rail link}\n"
    << "  w: {value: 0.4, unit: m, doc: length of every rung and distance of the rails' pins}\n"
    << "  m_left: {value: 1.0, unit: kg, doc: mass of a link of the left rail}\n"
    << "  m_right: {value: 1.5, unit: kg, doc: mass of a link of the right rail}\n"
    << "  m_rung: {value: 0.7, unit: kg, doc: mass of a rung}\n";
}

// Branch conditions, inputs (torques at the left rail's joints), drawing
// and outputs: the same for both coordinate sets (points l_k, r_k).
void tail(std::ostringstream& y, int n) {
  y << "\nbranch:\n";
  for (int k = 1; k <= n; ++k) y << "  - {positive: cos(c" << k << "), doc: rung " << k << " points from the left rail to the right}\n";
  y << "\ninputs:\n";
  for (int k = 1; k <= n; ++k) {
    y << "  u" << k << ": {unit: N m, conjugate: a" << k;
    if (k > 1) y << " - a" << k - 1;
    y << ", doc: torque at joint " << k << " of the left rail}\n";
  }
  y << "\ndrawing:\n  - [l0";
  for (int k = 1; k <= n; ++k) y << ", l" << k;
  y << "]\n  - [r0";
  for (int k = 1; k <= n; ++k) y << ", r" << k;
  y << "]\n";
  for (int k = 1; k <= n; ++k) y << "  - [l" << k << ", r" << k << "]\n";
  y << "\noutputs:\n  foot_x: {expr: l" << n << ".x, unit: m, doc: bottom of the left rail}\n"
    << "  foot_y: {expr: l" << n << ".y, unit: m, doc: bottom of the left rail}\n";
}

std::string angles(int n) {
  std::ostringstream y;
  header(y, n, false,
         "a_k, b_k: absolute angles of the left and right rail\n# links from the downward vertical; c_k: angle of "
         "rung k from +x (counter-\n# clockwise).");
  y << "\ncoordinates:\n";
  for (int k = 1; k <= n; ++k)
    y << "  a" << k << ": {unit: rad, independent: true, doc: angle of left rail link " << k << "}\n";
  for (int k = 1; k <= n; ++k) y << "  b" << k << ": {unit: rad, doc: angle of right rail link " << k << "}\n";
  for (int k = 1; k <= n; ++k) y << "  c" << k << ": {unit: rad, doc: angle of rung " << k << "}\n";
  y << "\npoints:\n  l0: [0, 0]\n  r0: [w, 0]\n";
  for (int k = 1; k <= n; ++k) {
    y << "  l" << k << ": [l" << k - 1 << ".x + L*sin(a" << k << "), l" << k - 1 << ".y - L*cos(a" << k << ")]\n"
      << "  r" << k << ": [r" << k - 1 << ".x + L*sin(b" << k << "), r" << k - 1 << ".y - L*cos(b" << k << ")]\n"
      << "  e" << k << ": [l" << k << ".x + w*cos(c" << k << "), l" << k << ".y + w*sin(c" << k << ")]\n";
  }
  y << "\nsegments:\n";
  for (int k = 1; k <= n; ++k) {
    y << "  left" << k << ": {mass: m_left, inertia: m_left*L^2/12, angle: a" << k << ", com: [(l" << k - 1 << ".x + l"
      << k << ".x)/2, (l" << k - 1 << ".y + l" << k << ".y)/2]}\n"
      << "  right" << k << ": {mass: m_right, inertia: m_right*L^2/12, angle: b" << k << ", com: [(r" << k - 1
      << ".x + r" << k << ".x)/2, (r" << k - 1 << ".y + r" << k << ".y)/2]}\n"
      << "  rung" << k << ": {mass: m_rung, inertia: m_rung*w^2/12, angle: c" << k << ", com: [(l" << k << ".x + e" << k
      << ".x)/2, (l" << k << ".y + e" << k << ".y)/2]}\n";
  }
  y << "\nconstraints:\n";
  for (int k = 1; k <= n; ++k) y << "  - {coincide: [e" << k << ", r" << k << "]}\n";
  tail(y, n);
  return y.str();
}

std::string bodies(int n) {
  std::ostringstream y;
  header(y, n, true,
         "Every body has the coordinates of its centre of mass\n# (x, y) and its angle: rails from the downward "
         "vertical, rungs from +x.");
  y << "\ncoordinates:\n";
  for (int k = 1; k <= n; ++k)
    y << "  a" << k << ": {unit: rad, independent: true, doc: angle of left rail link " << k << "}\n";
  for (int k = 1; k <= n; ++k) {
    const double top = -(k - 1) * 0.5, mid = -(k - 0.5) * 0.5;
    y << "  xl" << k << ": {unit: m, guess: 0, doc: centre of left rail link " << k << "}\n"
      << "  yl" << k << ": {unit: m, guess: " << mid << ", doc: centre of left rail link " << k << "}\n"
      << "  b" << k << ": {unit: rad, doc: angle of right rail link " << k << "}\n"
      << "  xr" << k << ": {unit: m, guess: 0.4, doc: centre of right rail link " << k << "}\n"
      << "  yr" << k << ": {unit: m, guess: " << mid << ", doc: centre of right rail link " << k << "}\n"
      << "  c" << k << ": {unit: rad, doc: angle of rung " << k << "}\n"
      << "  xc" << k << ": {unit: m, guess: 0.2, doc: centre of rung " << k << "}\n"
      << "  yc" << k << ": {unit: m, guess: " << top - 0.5 << ", doc: centre of rung " << k << "}\n";
  }
  y << "\npoints:\n  l0: [0, 0]\n  r0: [w, 0]\n";
  for (int k = 1; k <= n; ++k) {
    // Top and bottom ends of each rail link, both ends of each rung.
    y << "  lt" << k << ": [xl" << k << " - L/2*sin(a" << k << "), yl" << k << " + L/2*cos(a" << k << ")]\n"
      << "  l" << k << ": [xl" << k << " + L/2*sin(a" << k << "), yl" << k << " - L/2*cos(a" << k << ")]\n"
      << "  rt" << k << ": [xr" << k << " - L/2*sin(b" << k << "), yr" << k << " + L/2*cos(b" << k << ")]\n"
      << "  r" << k << ": [xr" << k << " + L/2*sin(b" << k << "), yr" << k << " - L/2*cos(b" << k << ")]\n"
      << "  s" << k << ": [xc" << k << " - w/2*cos(c" << k << "), yc" << k << " - w/2*sin(c" << k << ")]\n"
      << "  e" << k << ": [xc" << k << " + w/2*cos(c" << k << "), yc" << k << " + w/2*sin(c" << k << ")]\n";
  }
  y << "\nsegments:\n";
  for (int k = 1; k <= n; ++k) {
    y << "  left" << k << ": {mass: m_left, inertia: m_left*L^2/12, angle: a" << k << ", com: [xl" << k << ", yl" << k
      << "]}\n"
      << "  right" << k << ": {mass: m_right, inertia: m_right*L^2/12, angle: b" << k << ", com: [xr" << k << ", yr"
      << k << "]}\n"
      << "  rung" << k << ": {mass: m_rung, inertia: m_rung*w^2/12, angle: c" << k << ", com: [xc" << k << ", yc" << k
      << "]}\n";
  }
  y << "\nconstraints:\n";
  for (int k = 1; k <= n; ++k) {
    y << "  - {coincide: [lt" << k << ", l" << k - 1 << "]}\n"
      << "  - {coincide: [rt" << k << ", r" << k - 1 << "]}\n"
      << "  - {coincide: [s" << k << ", l" << k << "]}\n"
      << "  - {coincide: [e" << k << ", r" << k << "]}\n";
  }
  tail(y, n);
  return y.str();
}

}  // namespace

std::string loop_ladder_yaml(int n, LadderCoordinates coordinates) {
  return coordinates == LadderCoordinates::kAngles ? angles(n) : bodies(n);
}

}  // namespace biodyn::gen
