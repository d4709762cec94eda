#include "biodyn/muscle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "biodyn/error.hpp"

namespace biodyn::muscle {
namespace {

// De Groote et al. 2016, supplementary material (S1-S3).
struct Gaussian {
  double b1, b2, b3, b4;
};
constexpr Gaussian kActive[3] = {{0.815, 1.055, 0.162, 0.063}, {0.433, 0.717, -0.030, 0.200}, {0.100, 1.000, 0.354, 0.000}};
constexpr double kPassiveShape = 4.0, kPassiveStrain = 0.6;        // k_PE, e0
constexpr double kD1 = -0.318, kD2 = -8.149, kD3 = -0.374, kD4 = 0.886;  // force-velocity
constexpr double kC1 = 0.200, kC2 = 0.995, kC3 = 0.250;                // tendon

[[noreturn]] void fail(const char* name, const char* format, double a, double b) {
  char text[320];
  std::snprintf(text, sizeof text, format, a, b);
  throw Error(std::string("muscle '") + name + "': " + text);
}

// Fibre length and cos(pennation) from the fibre's projection on the line of
// action w = L - l_T, at constant thickness h = l_opt sin(alpha_opt).
struct Fiber {
  double length, cos_alpha, alpha;
};
Fiber fiber(const Parameters& p, double projection, const char* name) {
  if (!(projection > 0))
    fail(name,
         "the musculotendon length leaves the fibre %.6g m along the line of action (the tendon is %.6g m "
         "longer than the whole unit); the path or the tendon slack length does not fit this configuration",
         projection, -projection);
  const double h = p.optimal_fiber_length * std::sin(p.pennation_angle);
  const double length = std::hypot(projection, h);
  return {length, projection / length, std::atan2(h, projection)};
}

}  // namespace

double active_force_length(double l) {
  double f = 0;
  for (const Gaussian& g : kActive) {
    const double width = g.b3 + g.b4 * l;
    f += g.b1 * std::exp(-0.5 * (l - g.b2) * (l - g.b2) / (width * width));
  }
  return f;
}

double passive_force_length(double l) {
  return (std::exp(kPassiveShape * (l - 1.0) / kPassiveStrain) - 1.0) / (std::exp(kPassiveShape) - 1.0);
}

double force_velocity(double v) { return kD1 * std::asinh(kD2 * v + kD3) + kD4; }

double force_velocity_inverse(double f) { return (std::sinh((f - kD4) / kD1) - kD3) / kD2; }

double tendon_force_length(double lt, double k_t) { return kC1 * std::exp(k_t * (lt - kC2)) - kC3; }

double tendon_force_length_inverse(double f, double k_t) { return kC2 + std::log((f + kC3) / kC1) / k_t; }

double tendon_force_length_slope(double lt, double k_t) { return k_t * kC1 * std::exp(k_t * (lt - kC2)); }

double activation_rate(double e, double a, double tau_act, double tau_deact, double smoothing) {
  const double switching = 0.5 * std::tanh(smoothing * (e - a));
  const double z = 0.5 + 1.5 * a;
  return (e - a) * ((0.5 + switching) / (tau_act * z) + (0.5 - switching) * z / tau_deact);
}

Parameters Parameters::from_column(const double* c, bool compliant) {
  Parameters p;
  p.max_isometric_force = c[kMaxIsometricForce];
  p.optimal_fiber_length = c[kOptimalFiberLength];
  p.tendon_slack_length = c[kTendonSlackLength];
  p.pennation_angle = c[kPennationAngle];
  p.max_contraction_velocity = c[kMaxContractionVelocity];
  p.activation_time = c[kActivationTime];
  p.deactivation_time = c[kDeactivationTime];
  p.tendon_stiffness = c[kTendonStiffness];
  p.compliant_tendon = compliant;
  return p;
}

Values evaluate(const Parameters& p, double length, double velocity, double a, double tendon_force, const char* name) {
  Values v;
  const double l_opt = p.optimal_fiber_length, v_scale = p.max_contraction_velocity * l_opt;
  if (!p.compliant_tendon) {
    v.tendon_length = p.tendon_slack_length;
    const Fiber f = fiber(p, length - p.tendon_slack_length, name);
    v.fiber_length = f.length;
    v.pennation = f.alpha;
    v.fiber_velocity = velocity * f.cos_alpha;  // l_M dl_M = w dw at constant thickness
    const double l = f.length / l_opt;
    v.tendon_force = p.max_isometric_force *
                     (a * active_force_length(l) * force_velocity(v.fiber_velocity / v_scale) +
                      passive_force_length(l)) *
                     f.cos_alpha;
    return v;
  }
  if (!(tendon_force > -kC3))
    fail(name, "the normalised tendon force %.6g is at or below %.3g, where the tendon curve has no length",
         tendon_force, -kC3);
  const double lt = tendon_force_length_inverse(tendon_force, p.tendon_stiffness);
  v.tendon_length = p.tendon_slack_length * lt;
  const Fiber f = fiber(p, length - v.tendon_length, name);
  v.fiber_length = f.length;
  v.pennation = f.alpha;
  const double l = f.length / l_opt;
  // tendon_force = (a f_L f_V + f_PE) cos(alpha), solved for f_V within f_V([-1, 1]).
  const double needed = tendon_force / f.cos_alpha - passive_force_length(l), active = a * active_force_length(l);
  static const double slowest = force_velocity(-1.0), fastest = force_velocity(1.0);
  const double fv = active > 0 ? std::clamp(needed / active, slowest, fastest) : needed > 0 ? fastest : slowest;
  v.fiber_velocity = force_velocity_inverse(fv) * v_scale;
  // w = l_M cos(alpha) = sqrt(l_M^2 - h^2): dw/dt = dl_M/dt / cos(alpha).
  const double tendon_velocity = velocity - v.fiber_velocity / f.cos_alpha;
  v.tendon_force_rate = tendon_force_length_slope(lt, p.tendon_stiffness) * tendon_velocity / p.tendon_slack_length;
  v.tendon_force = p.max_isometric_force * tendon_force;
  return v;
}

double equilibrium_tendon_force(const Parameters& p, double length, double a, const char* name) {
  // g(F) = F - (a f_L f_V(0) + f_PE) cos(alpha) at the fibre that the tendon
  // length of F leaves; negative near F = -c3, positive where the fibre
  // lies across the line of action (w -> 0).
  const double h = p.optimal_fiber_length * std::sin(p.pennation_angle), isometric = force_velocity(0.0);
  const auto g = [&](double force) {
    const double w = length - p.tendon_slack_length * tendon_force_length_inverse(force, p.tendon_stiffness);
    const double lm = std::hypot(w, h), l = lm / p.optimal_fiber_length;
    return force - (a * active_force_length(l) * isometric + passive_force_length(l)) * w / lm;
  };
  double lo = -0.99 * kC3;
  double hi = tendon_force_length(length / p.tendon_slack_length, p.tendon_stiffness);  // w = 0
  if (!(hi > lo) || !(g(lo) < 0))
    fail(name, "no static equilibrium: the musculotendon length %.6g m is too short for the tendon (slack length %.6g m)",
         length, p.tendon_slack_length);
  hi = std::min(hi, 1e3);
  for (int k = 0; k < 200 && hi - lo > 1e-15 * std::max(1.0, std::abs(hi)); ++k) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) < 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

int num_states(const ModelInfo& info) {
  int n = info.num_muscles;
  for (int m = 0; m < info.num_muscles; ++m) n += info.muscles[m].compliant_tendon ? 1 : 0;
  return n;
}

namespace {

// The kernels' values at data.q, data.qd and the model's parameters.
void evaluate_kinematics(const Model& model, Data& data) {
  const ModelInfo& info = model.info();
  info.muscle_parameters(model.args(nullptr), data.muscle_parameters.data());
  info.muscle_lengths(model.args(data.q.data()), data.muscle_length.data());
  info.muscle_velocities(model.args(data.q.data(), data.qd.data()), data.muscle_velocity.data());
}

Parameters parameters_of(const Model& model, const Data& data, int m) {
  return Parameters::from_column(data.muscle_parameters.data() + kNumMuscleParameters * m,
                                 model.info().muscles[m].compliant_tendon);
}

double excitation_of(const Model& model, const Data& data, int m) {
  const MuscleInfo& muscle = model.info().muscles[m];
  const double e = data.u[muscle.input];
  if (!(e >= 0 && e <= 1)) fail(muscle.name, "excitation %.6g is outside [0, 1]", e, 0.0);
  return e;
}

}  // namespace

double evaluate_muscles(const Model& model, Data& data, const double* x, double* xdot) {
  check_data(model, data);
  const ModelInfo& info = model.info();
  const int nm = info.num_muscles;
  if (nm == 0) return 0;
  evaluate_kinematics(model, data);
  double power = 0;
  for (int m = 0, c = nm; m < nm; ++m) {
    const Parameters p = parameters_of(model, data, m);
    const double e = excitation_of(model, data, m), a = x[m];
    const double state = p.compliant_tendon ? x[c] : 0.0;
    const Values v = evaluate(p, data.muscle_length[m], data.muscle_velocity[m], a, state, info.muscles[m].name);
    data.excitation[m] = e;
    data.activation[m] = a;
    data.fiber_length[m] = v.fiber_length;
    data.fiber_velocity[m] = v.fiber_velocity;
    data.tendon_force[m] = v.tendon_force;
    data.muscle_power[m] = -v.tendon_force * data.muscle_velocity[m];
    power += data.muscle_power[m];
    if (xdot) {
      xdot[m] = activation_rate(e, a, p.activation_time, p.deactivation_time);
      if (p.compliant_tendon) xdot[c] = v.tendon_force_rate;
    }
    if (p.compliant_tendon) ++c;
  }
  return power;
}

void use_tendon_forces(const Model& model, Data& data) {
  const ModelInfo& info = model.info();
  for (int m = 0; m < info.num_muscles; ++m) data.u[info.muscles[m].input] = data.tendon_force[m];
}

void use_excitations(const Model& model, Data& data) {
  const ModelInfo& info = model.info();
  for (int m = 0; m < info.num_muscles; ++m) data.u[info.muscles[m].input] = data.excitation[m];
}

void initial_states(const Model& model, Data& data, double* x) {
  check_data(model, data);
  const ModelInfo& info = model.info();
  const int nm = info.num_muscles;
  if (nm == 0) return;
  evaluate_kinematics(model, data);
  for (int m = 0, c = nm; m < nm; ++m) {
    const Parameters p = parameters_of(model, data, m);
    x[m] = excitation_of(model, data, m);
    if (p.compliant_tendon) x[c++] = equilibrium_tendon_force(p, data.muscle_length[m], x[m], info.muscles[m].name);
  }
}

}  // namespace biodyn::muscle
