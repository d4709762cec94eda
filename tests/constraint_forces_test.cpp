// Constraint forces (biodyn/constraint_forces.hpp, issue 15) against two
// independent computations, on every shipped closed-loop model:
//   - the multipliers of the augmented system [M J^T; J 0] [qdd; -lambda] =
//     [F + B u; gamma] solved directly (biodyn check's solve), to 1e-10
//     relative;
//   - Newton-Euler on every body: with the constraint forces, gravity, the
//     input torques and the passive loads known, the joint reactions between
//     the bodies are the only unknowns; the equations m a_G = sum F and
//     I alpha = sum M of all bodies are more than the unknowns, and their
//     least-squares residual, per body, must vanish (below 1e-10 of the
//     body's largest load). The kinematics (the centres of mass and their
//     accelerations, by rigid-body formulas from the coordinates' rates) and
//     the joint structure are written here from the model files' geometry,
//     independent of the generator's Lagrange derivation;
//   - the shipped outputs that read constraint forces (the cyclists' pedal
//     forces, effective forces and indices of effectiveness, the rower's
//     slider forces), emitted by the generator as lambda's expression,
//     against the runtime's multipliers and the Newton-Euler joint forces.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "biodyn/check.hpp"
#include "biodyn/constraint_forces.hpp"
#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/units.hpp"

namespace {

using biodyn::Data;
using biodyn::Model;
using Eigen::Vector2d;

const char* const kClosedLoopModels[] = {"four_bar", "rowing_legs", "bicycle_1dof", "bicycle_3dof"};

Vector2d e(double a) { return {std::cos(a), std::sin(a)}; }
double cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// A point of a planar linkage: offset + sum_k c_k e(q[i_k] + phase_k) +
// sum_j d_j q[i_j] (sliders). Its acceleration is exact:
// c (q'' e_perp - q'^2 e) per rotating term.
struct Kin {
  Vector2d offset = Vector2d::Zero();
  struct Term {
    int coordinate;
    double length, phase;
  };
  struct Slide {
    int coordinate;
    Vector2d direction;
  };
  std::vector<Term> terms;
  std::vector<Slide> slides;

  Kin plus(const Kin& o) const {
    Kin k = *this;
    k.offset += o.offset;
    k.terms.insert(k.terms.end(), o.terms.begin(), o.terms.end());
    k.slides.insert(k.slides.end(), o.slides.begin(), o.slides.end());
    return k;
  }
  Kin rod(int coordinate, double length, double phase = 0) const {
    Kin k = *this;
    k.terms.push_back({coordinate, length, phase});
    return k;
  }
  Kin scaled(double s) const {
    Kin k = *this;
    k.offset *= s;
    for (auto& t : k.terms) t.length *= s;
    for (auto& d : k.slides) d.direction *= s;
    return k;
  }
  Kin midpoint(const Kin& o) const { return plus(o).scaled(0.5); }
  Vector2d position(const Data& d) const {
    Vector2d p = offset;
    for (const auto& t : terms) p += t.length * e(d.q[t.coordinate] + t.phase);
    for (const auto& s : slides) p += s.direction * d.q[s.coordinate];
    return p;
  }
  Vector2d acceleration(const Data& d) const {
    Vector2d a = Vector2d::Zero();
    for (const auto& t : terms) {
      const double angle = d.q[t.coordinate] + t.phase, w = d.qd[t.coordinate];
      a += t.length * (d.qdd[t.coordinate] * e(angle + M_PI / 2) - w * w * e(angle));
    }
    for (const auto& s : slides) a += s.direction * d.qdd[s.coordinate];
    return a;
  }
};

Kin fixed(Vector2d p) {
  Kin k;
  k.offset = p;
  return k;
}

// One rigid body: segments moving together (a cyclist's foot is two), its
// angle a coordinate (or -1: a translating point mass without a moment
// equation).
struct Segment {
  double mass, inertia;
  Kin com;
};
struct Body {
  std::string name;
  int angle;
  std::vector<Segment> parts;
};
// An unknown reaction: a force on body `a` at `at` and minus it on `b`
// (-1: the ground); `direction` set: one component only (a frictionless
// support).
struct Joint {
  std::string name;
  Kin at;
  int a, b;
  Vector2d direction = Vector2d::Zero();
};
// Known loads: multiplier `row` times `direction` at `at` on `body`; a
// couple (torque) on a body.
struct MultiplierForce {
  int row;
  Kin at;
  int body;
  Vector2d direction;
};
struct Couple {
  int body;
  std::function<double(const Data&)> torque;
};

struct Mechanism {
  std::vector<Body> bodies;
  std::vector<Joint> joints;
  std::vector<MultiplierForce> multipliers;
  std::vector<Couple> couples;
  Vector2d gravity;
  std::vector<std::pair<std::string, Kin>> named_points;  // checked against the model's points kernel
};

struct NewtonEuler {
  std::vector<double> body_residual;  // per body, relative to its largest load
  Eigen::VectorXd reactions;          // per joint: 2 components (or 1 with a direction), in joint order
  std::vector<int> joint_column;      // first column of each joint
  int rank = 0, unknowns = 0;
};

NewtonEuler newton_euler(const Mechanism& m, const Data& d) {
  const int nb = static_cast<int>(m.bodies.size());
  std::vector<int> row_of(nb);
  int rows = 0;
  for (int b = 0; b < nb; ++b) row_of[b] = rows, rows += m.bodies[b].angle >= 0 ? 3 : 2;
  NewtonEuler out;
  int cols = 0;
  for (const auto& j : m.joints) out.joint_column.push_back(cols), cols += j.direction.isZero() ? 2 : 1;
  out.unknowns = cols;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(rows, cols);
  Eigen::VectorXd inertial = Eigen::VectorXd::Zero(rows), known = Eigen::VectorXd::Zero(rows), scale = inertial;
  auto reference = [&](int b) { return m.bodies[b].parts[0].com.position(d); };
  auto add_force = [&](int b, const Vector2d& at, const Vector2d& f) {
    const int r = row_of[b];
    known[r] += f.x(), known[r + 1] += f.y();
    scale[r] = std::max(scale[r], f.norm()), scale[r + 1] = std::max(scale[r + 1], f.norm());
    if (m.bodies[b].angle >= 0) {
      const double moment = cross(at - reference(b), f);
      known[r + 2] += moment, scale[r + 2] = std::max(scale[r + 2], std::abs(moment));
    }
  };
  for (int b = 0; b < nb; ++b) {
    const Body& body = m.bodies[b];
    const int r = row_of[b];
    for (const auto& s : body.parts) {
      const Vector2d acc = s.com.acceleration(d), g = s.mass * m.gravity;
      inertial[r] += s.mass * acc.x(), inertial[r + 1] += s.mass * acc.y();
      if (body.angle >= 0)
        inertial[r + 2] += s.inertia * d.qdd[body.angle] + cross(s.com.position(d) - reference(b), s.mass * acc);
      add_force(b, s.com.position(d), g);
    }
  }
  for (const auto& f : m.multipliers) add_force(f.body, f.at.position(d), d.lambda[f.row] * f.direction);
  for (const auto& c : m.couples) {
    const double t = c.torque(d);
    known[row_of[c.body] + 2] += t, scale[row_of[c.body] + 2] = std::max(scale[row_of[c.body] + 2], std::abs(t));
  }
  for (size_t k = 0; k < m.joints.size(); ++k) {
    const Joint& j = m.joints[k];
    const Vector2d at = j.at.position(d);
    const std::vector<Vector2d> units =
        j.direction.isZero() ? std::vector<Vector2d>{{1, 0}, {0, 1}} : std::vector<Vector2d>{j.direction};
    for (size_t u = 0; u < units.size(); ++u) {
      const int col = out.joint_column[k] + static_cast<int>(u);
      for (const auto& [body, sign] : {std::pair{j.a, 1.0}, std::pair{j.b, -1.0}}) {
        if (body < 0) continue;
        const int r = row_of[body];
        a(r, col) += sign * units[u].x(), a(r + 1, col) += sign * units[u].y();
        if (m.bodies[body].angle >= 0) a(r + 2, col) += sign * cross(at - reference(body), units[u]);
      }
    }
  }
  // m a - known loads = reactions: A x = inertial - known.
  const Eigen::VectorXd rhs = inertial - known;
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  out.rank = static_cast<int>(qr.rank());
  out.reactions = qr.solve(rhs);
  const Eigen::VectorXd residual = a * out.reactions - rhs;
  for (int b = 0; b < nb; ++b) {
    const int n = m.bodies[b].angle >= 0 ? 3 : 2;
    double worst = 0, load = 1;
    for (int k = 0; k < n; ++k) {
      worst = std::max(worst, std::abs(residual[row_of[b] + k]));
      load = std::max({load, scale[row_of[b] + k], std::abs(inertial[row_of[b] + k])});
    }
    out.body_residual.push_back(worst / load);
  }
  return out;
}

// ----- the shipped models' geometry (models/*.yaml) --------------------------

struct Named {
  const Model& model;
  int q(const char* name) const {
    const auto& info = model.info();
    for (int i = 0; i < info.num_coordinates; ++i)
      if (std::string(info.coordinates[i].name) == name) return i;
    throw std::runtime_error(std::string("no coordinate ") + name);
  }
  int u(const char* name) const {
    const auto& info = model.info();
    for (int i = 0; i < info.num_inputs; ++i)
      if (std::string(info.inputs[i].name) == name) return i;
    throw std::runtime_error(std::string("no input ") + name);
  }
  double p(const char* name) const { return model.parameters()[model.parameter_index(name)]; }
  int row(const char* constraint) const {
    const auto& info = model.info();
    for (int c = 0; c < info.num_constraints; ++c)
      if (std::string(info.constraint_info[c].name) == constraint) return info.constraint_info[c].first_row;
    throw std::runtime_error(std::string("no constraint ") + constraint);
  }
};

double cylinder(double m, double r, double l) { return m * (3 * r * r + l * l) / 12; }

Mechanism four_bar(const Model& model) {
  const Named n{model};
  const int t1 = n.q("theta1"), t2 = n.q("theta2"), t3 = n.q("theta3");
  const double l0 = n.p("l0"), l1 = n.p("l1"), l2 = n.p("l2"), l3 = n.p("l3"), c = n.p("c");
  const Kin o = fixed({0, 0}), dpin = fixed({l0, 0});
  const Kin b = o.rod(t1, l1), cc = b.rod(t2, l2), cr = dpin.rod(t3, l3);
  Mechanism m;
  m.gravity = {0, -n.p("g")};
  m.bodies = {{"crank", t1, {{n.p("m1"), n.p("m1") * l1 * l1 / 12, o.midpoint(b)}}},
              {"coupler", t2, {{n.p("m2"), n.p("m2") * l2 * l2 / 12, b.midpoint(cc)}}},
              {"rocker", t3, {{n.p("m3"), n.p("m3") * l3 * l3 / 12, dpin.midpoint(cr)}}}};
  m.joints = {{"O", o, 0, -1}, {"B", b, 1, 0}, {"D", dpin, 2, -1}};
  const int r = n.row("C_C_rocker");  // the default name, after the points
  for (int k = 0; k < 2; ++k) {
    const Vector2d unit = k == 0 ? Vector2d(1, 0) : Vector2d(0, 1);
    m.multipliers.push_back({r + k, cc, 1, unit});
    m.multipliers.push_back({r + k, cr, 2, -unit});
  }
  const int tau = n.u("tau");
  m.couples = {{0, [tau](const Data& d) { return d.u[tau]; }}, {0, [c, t1](const Data& d) { return -c * d.qd[t1]; }}};
  m.named_points = {{"B", b}, {"C", cc}, {"C_rocker", cr}};
  return m;
}

Mechanism rowing(const Model& model) {
  const Named n{model};
  const int q1 = n.q("q1"), q2 = n.q("q2"), q3 = n.q("q3");
  const double l1 = n.p("L1"), l2 = n.p("L2");
  const Kin ankle = fixed({0, 0}), knee = ankle.rod(q1, l1), hip = knee.rod(q2, l2, -M_PI / 2);
  Kin torso;
  torso.slides.push_back({q3, {1, 0}});
  Mechanism m;
  m.gravity = {0, -n.p("g")};
  m.bodies = {{"shank", q1, {{n.p("m1"), n.p("I1"), ankle.rod(q1, l1 - n.p("Lc1"))}}},
              {"thigh", q2, {{n.p("m2"), n.p("I2"), knee.rod(q2, l2 - n.p("Lc2"), -M_PI / 2)}}},
              {"torso", -1, {{n.p("m3"), 0, torso}}}};
  // The seat slides on y = 0: the rail carries the torso's weight.
  m.joints = {{"ankle", ankle, 0, -1}, {"knee", knee, 1, 0}, {"seat", torso, 2, -1, {0, 1}}};
  const int rail = n.row("rail"), slider = n.row("slider");
  m.multipliers = {{rail, hip, 1, {0, 1}}, {slider, torso, 2, {1, 0}}, {slider, hip, 1, {-1, 0}}};
  const int t = n.u("T_knee");
  m.couples = {{1, [t](const Data& d) { return d.u[t]; }}, {0, [t](const Data& d) { return -d.u[t]; }}};
  m.named_points = {{"knee", knee}, {"hip", hip}};
  return m;
}

// The cyclists: crank (0), then per leg [foot,] calf, thigh. Returns the
// mechanism and, per side, the index of the crank-to-leg joint at the pedal.
Mechanism cyclist(const Model& model, bool feet, std::vector<int>* pedal_joints) {
  const Named n{model};
  const int t4 = n.q("theta4");
  const double l1 = n.p("l1"), l2 = n.p("l2"), l5 = n.p("l5"), m5 = n.p("m5"), r5 = n.p("r5");
  const double c0 = n.p("c0"), c1 = n.p("c1"), c2 = n.p("c2");
  Mechanism m;
  m.gravity = {0, -n.p("g")};
  const Kin centre = fixed({0, 0});
  m.bodies.push_back({"crank", t4, {{2 * m5, 2 * (cylinder(m5, r5, l5) + m5 * l5 * l5 / 4) + n.p("J_f"), centre}}});
  m.joints.push_back({"C", centre, 0, -1});
  m.couples.push_back({0, [=](const Data& d) {
                         const double w = d.qd[t4];
                         return -(c0 + c1 * w + c2 * w * w);
                       }});
  for (const char* side : {"l", "r"}) {
    const std::string s = side;
    const int t1 = n.q(("theta1_" + s).c_str()), t2 = n.q(("theta2_" + s).c_str());
    const Kin pedal = centre.rod(t4, l5, s == "l" ? 0 : M_PI);
    const int first = static_cast<int>(m.bodies.size());
    Kin ankle = pedal;
    int calf = first, lower = 0;  // the body the calf's lower end joins (crank or foot)
    if (feet) {
      const int t3 = n.q(("theta3_" + s).c_str());
      const double l3 = n.p("l3"), l4 = n.p("l4");
      ankle = pedal.rod(t3, l3);
      const Kin toe = pedal.rod(t3, l4, M_PI);
      m.bodies.push_back({"foot_" + s, t3,
                          {{n.p("m3"), cylinder(n.p("m3"), n.p("r3"), l3), ankle.midpoint(pedal)},
                           {n.p("m4"), cylinder(n.p("m4"), n.p("r4"), l4), pedal.midpoint(toe)}}});
      pedal_joints->push_back(static_cast<int>(m.joints.size()));
      m.joints.push_back({"B_" + s, pedal, first, 0});
      calf = first + 1, lower = first;
      m.named_points.push_back({"A_" + s, ankle});
      m.named_points.push_back({"T_" + s, toe});
      const int ua = n.u(("u_a" + s).c_str());
      m.couples.push_back({first, [ua](const Data& d) { return d.u[ua]; }});
      m.couples.push_back({calf, [ua](const Data& d) { return -d.u[ua]; }});
    }
    const Kin knee = ankle.rod(t2, l2), hip = knee.rod(t1, l1);
    m.bodies.push_back({"calf_" + s, t2, {{n.p("m2"), cylinder(n.p("m2"), n.p("r2"), l2), ankle.midpoint(knee)}}});
    m.bodies.push_back({"thigh_" + s, t1, {{n.p("m1"), cylinder(n.p("m1"), n.p("r1"), l1), knee.midpoint(hip)}}});
    const int thigh = calf + 1;
    if (!feet) pedal_joints->push_back(static_cast<int>(m.joints.size()));
    m.joints.push_back({(feet ? "A_" : "P_") + s, ankle, calf, lower});
    m.joints.push_back({"K_" + s, knee, thigh, calf});
    const int r = n.row(("hip_" + s).c_str());
    m.multipliers.push_back({r, hip, thigh, {1, 0}});
    m.multipliers.push_back({r + 1, hip, thigh, {0, 1}});
    const int uh = n.u(("u_h" + s).c_str()), uk = n.u(("u_k" + s).c_str());
    m.couples.push_back({thigh, [uh](const Data& d) { return d.u[uh]; }});
    m.couples.push_back({thigh, [uk](const Data& d) { return d.u[uk]; }});
    m.couples.push_back({calf, [uk](const Data& d) { return -d.u[uk]; }});
    m.named_points.push_back({(feet ? "B_" : "P_") + s, pedal});
    m.named_points.push_back({"K_" + s, knee});
    m.named_points.push_back({"H_" + s, hip});
  }
  return m;
}

Model shipped(const std::string& name) {
  const Model model(biodyn::find_model(name));
  // The cyclists' crank resistance is zero by default: give it all three
  // terms so that the passive load is part of the balance.
  if (name.rfind("bicycle", 0) == 0) return model.with_parameters({{"c0", 2.0}, {"c1", 0.5}, {"c2", 0.05}});
  return model;
}

Mechanism mechanism(const Model& model, std::vector<int>* pedal_joints) {
  const std::string name = model.info().name;
  if (name == "four_bar") return four_bar(model);
  if (name == "rowing_legs") return rowing(model);
  return cyclist(model, name == "bicycle_3dof", pedal_joints);
}

// A random consistent state with accelerations from the reduced dynamics.
void random_state(const Model& model, Data& data, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto& info = model.info();
  Eigen::VectorXd qi(model.num_independent());
  for (int k = 0; k < qi.size(); ++k) {
    const std::string name = info.coordinates[info.independent_index[k]].name;
    const bool crank = std::string(info.name) == "four_bar" || name == "theta4";
    qi[k] = info.coordinates[info.independent_index[k]].guess + (crank ? M_PI : 0.35) * unit(rng);
  }
  biodyn::assemble(model, data, qi.data());
  for (int k = 0; k < qi.size(); ++k) data.qd[info.independent_index[k]] = 3.0 * unit(rng);
  for (int j = 0; j < model.num_inputs(); ++j) data.u[j] = 40.0 * unit(rng);
  biodyn::forward_dynamics(model, data);
}

double relative(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

class ClosedLoop : public ::testing::TestWithParam<const char*> {
 protected:
  Model model{shipped(GetParam())};
};

TEST_P(ClosedLoop, EveryConstraintIsNamedAndCoversItsRows) {
  const auto& info = model.info();
  ASSERT_NE(info.constraint_info, nullptr);
  int rows = 0;
  for (int c = 0; c < info.num_constraints; ++c) {
    EXPECT_EQ(info.constraint_info[c].first_row, rows);
    EXPECT_EQ(info.constraint_info[c].rows, info.constraint_info[c].coincide ? 2 : 1);
    EXPECT_STREQ(info.constraint_info[c].unit, "N");
    rows += info.constraint_info[c].rows;
  }
  EXPECT_EQ(rows, info.num_dependent);
  EXPECT_EQ(biodyn::count_of(model, biodyn::Quantity::kConstraintForce), info.num_dependent);
}

TEST_P(ClosedLoop, MultipliersMatchTheAugmentedSystem) {
  std::mt19937 rng(15);
  Data data(model), augmented(model);
  double worst = 0, worst_residual = 0;
  for (int s = 0; s < 40; ++s) {
    random_state(model, data, rng);
    worst_residual = std::max(worst_residual, biodyn::compute_constraint_forces(model, data));
    augmented.q = data.q, augmented.qd = data.qd, augmented.u = data.u;
    const Eigen::VectorXd solution = biodyn::solve_augmented_system(model, augmented);
    worst = std::max(worst, relative(data.lambda, -solution.tail(model.num_dependent())));
  }
  RecordProperty("max_relative_error", std::to_string(worst));
  std::printf("%s: multipliers vs augmented system: max relative error %.3g; full-system residual %.3g\n", GetParam(),
              worst, worst_residual);
  EXPECT_LT(worst, 1e-10);
  EXPECT_LT(worst_residual, 1e-12);
}

TEST_P(ClosedLoop, NewtonEulerHoldsOnEveryBody) {
  std::mt19937 rng(42);
  Data data(model);
  std::vector<int> pedals;
  const Mechanism m = mechanism(model, &pedals);
  std::vector<double> worst(m.bodies.size(), 0.0);
  Eigen::VectorXd points(2 * model.info().num_points);
  for (int s = 0; s < 40; ++s) {
    random_state(model, data, rng);
    biodyn::compute_constraint_forces(model, data);
    // The test's geometry is the model file's: its points where they meet.
    model.info().point_positions(model.args(data.q.data()), points.data());
    for (const auto& [name, kin] : m.named_points) {
      int k = 0;
      while (std::string(model.info().points[k].name) != name) ++k;
      ASSERT_LT((kin.position(data) - points.segment<2>(2 * k)).norm(), 1e-13) << name;
    }
    const NewtonEuler ne = newton_euler(m, data);
    ASSERT_EQ(ne.rank, ne.unknowns) << "the joint reactions are not determined";
    for (size_t b = 0; b < m.bodies.size(); ++b) worst[b] = std::max(worst[b], ne.body_residual[b]);
  }
  for (size_t b = 0; b < m.bodies.size(); ++b) {
    std::printf("%s: Newton-Euler residual on %s: %.3g (relative to its largest load)\n", GetParam(),
                m.bodies[b].name.c_str(), worst[b]);
    EXPECT_LT(worst[b], 1e-10) << m.bodies[b].name;
  }
}

// Wrong multipliers must be seen: the Newton-Euler residual is a real check.
TEST_P(ClosedLoop, NewtonEulerSeesAWrongMultiplier) {
  std::mt19937 rng(7);
  Data data(model);
  std::vector<int> pedals;
  const Mechanism m = mechanism(model, &pedals);
  random_state(model, data, rng);
  biodyn::compute_constraint_forces(model, data);
  data.lambda[0] += 1.0;  // 1 N
  const NewtonEuler ne = newton_euler(m, data);
  EXPECT_GT(*std::max_element(ne.body_residual.begin(), ne.body_residual.end()), 1e-4);
}

INSTANTIATE_TEST_SUITE_P(Shipped, ClosedLoop, ::testing::ValuesIn(kClosedLoopModels));

int output(const Model& model, const std::string& name) {
  for (int k = 0; k < model.num_outputs(); ++k)
    if (model.info().outputs[k].name == name) return k;
  throw std::runtime_error("no output " + name);
}

// The generated pedal-force outputs (lambda's expression emitted by the
// generator) against the Newton-Euler reaction at the pedal: the force the
// crank exerts on the leg there is minus the foot's force on the pedal.
TEST(ShippedOutputs, PedalForcesOfBothCyclists) {
  for (const char* name : {"bicycle_1dof", "bicycle_3dof"}) {
    const Model model = shipped(name);
    std::vector<int> pedals;
    const Mechanism m = mechanism(model, &pedals);
    std::mt19937 rng(3);
    Data data(model);
    double worst = 0;
    for (int s = 0; s < 30; ++s) {
      random_state(model, data, rng);
      biodyn::compute_constraint_forces(model, data);
      biodyn::compute_outputs(model, data);
      const NewtonEuler ne = newton_euler(m, data);
      const double theta4 = data.q[Named{model}.q("theta4")];
      for (int k = 0; k < 2; ++k) {
        const std::string side = k == 0 ? "l" : "r";
        const Vector2d reaction = ne.reactions.segment<2>(ne.joint_column[pedals[k]]);
        const Vector2d force = -reaction;  // the foot's on the pedal
        const Vector2d tangent = (k == 0 ? 1.0 : -1.0) * e(theta4 + M_PI / 2);
        const double effective = force.dot(tangent);
        const double scale = std::max(1.0, force.norm());
        worst = std::max({worst, std::abs(data.outputs[output(model, "pedal_" + side + "_x")] - force.x()) / scale,
                          std::abs(data.outputs[output(model, "pedal_" + side + "_y")] - force.y()) / scale,
                          std::abs(data.outputs[output(model, "pedal_effective_" + side)] - effective) / scale,
                          std::abs(data.outputs[output(model, "pedal_effectiveness_" + side)] - effective / force.norm())});
      }
    }
    std::printf("%s: pedal outputs vs Newton-Euler reactions: max relative error %.3g\n", name, worst);
    EXPECT_LT(worst, 1e-10) << name;
  }
}

TEST(ShippedOutputs, RowerSliderForcesAreTheMultipliers) {
  const Model model = shipped("rowing_legs");
  const Named n{model};
  std::mt19937 rng(5);
  Data data(model);
  double worst = 0;
  for (int s = 0; s < 30; ++s) {
    random_state(model, data, rng);
    biodyn::compute_constraint_forces(model, data);
    biodyn::compute_outputs(model, data);
    const double slider = data.lambda[n.row("slider")], rail = data.lambda[n.row("rail")];
    worst = std::max({worst, std::abs(data.outputs[output(model, "slider_force")] - slider) / std::max(1.0, std::abs(slider)),
                      std::abs(data.outputs[output(model, "rail_force")] - rail) / std::max(1.0, std::abs(rail))});
    // m3 q3'' = slider: the torso's Newton equation in x.
    EXPECT_NEAR(slider, n.p("m3") * data.qdd[n.q("q3")], 1e-10 * std::max(1.0, std::abs(slider)));
  }
  EXPECT_LT(worst, 1e-10);
}

TEST(ConstraintForces, ModelWithoutLoopsHasNone) {
  const Model model(biodyn::find_model("pendulum_chain_2"));
  Data data(model);
  EXPECT_EQ(model.info().num_constraints, 0);
  EXPECT_EQ(biodyn::count_of(model, biodyn::Quantity::kConstraintForce), 0);
  data.q.setZero(), data.qd.setZero(), data.u.setZero();
  biodyn::forward_dynamics(model, data);
  EXPECT_LT(biodyn::compute_constraint_forces(model, data), 1e-12);
  EXPECT_EQ(data.lambda.size(), 0);
}

TEST(ConstraintForces, NamesAndUnitsOfTheColumns) {
  const Model cyclist(biodyn::find_model("bicycle_1dof")), rower(biodyn::find_model("rowing_legs"));
  EXPECT_EQ(biodyn::header_cells(cyclist, biodyn::Quantity::kConstraintForce),
            (std::vector<std::string>{"hip_l_x [N]", "hip_l_y [N]", "hip_r_x [N]", "hip_r_y [N]"}));
  EXPECT_EQ(biodyn::header_cells(rower, biodyn::Quantity::kConstraintForce),
            (std::vector<std::string>{"rail [N]", "slider [N]"}));
  EXPECT_EQ(biodyn::name_of(Model(biodyn::find_model("four_bar")), biodyn::Quantity::kConstraintForce, 1), "C_C_rocker_y");
}

}  // namespace
