// biodyn check (biodyn/check.hpp): every figure from two independent
// computations of the same quantity at random valid states.
#include "biodyn/check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <sstream>

#include "biodyn/constraint_forces.hpp"
#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/simulate.hpp"

namespace biodyn {
namespace {

struct State {
  Eigen::VectorXd q, qd, u;
};

constexpr const char* kAugmentedDescription =
    "reduced accelerations and constraint forces vs [M J^T; J 0] solve";

bool is_angle(const ModelInfo& info, int coordinate) {
  return std::string_view(info.coordinates[coordinate].unit) == "rad";
}

double smallest_branch(const Model& model, const Eigen::VectorXd& q, Eigen::VectorXd& branch, int* which = nullptr) {
  const ModelInfo& info = model.info();
  if (info.num_branch_conditions == 0 || !info.branch_values) return std::numeric_limits<double>::infinity();
  info.branch_values(model.args(q.data()), branch.data());
  int k = 0;
  branch.head(info.num_branch_conditions).minCoeff(&k);
  if (which) *which = k;
  return branch[k];
}

/// Input magnitudes of gravity's order: |F(q0, 0)| / |B_j| at the reference
/// configuration (1 N m or N where either is zero).
Eigen::VectorXd input_scale(const Model& model, const Data& reference) {
  Data data(model);
  data.q = reference.q;
  data.qd.setZero();
  compute_full_dynamics(model, data);
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(model.num_inputs());
  const double f = data.forcing.norm();
  for (int j = 0; j < model.num_inputs(); ++j) {
    const double b = data.input_matrix.col(j).norm();
    if (f > 0 && b > 0 && std::isfinite(f / b)) scale[j] = f / b;
  }
  return scale;
}

/// Random independent coordinates around the reference configuration
/// (angles +-1 rad in open chains and +-0.35 rad in loops, lengths +-0.2 m
/// and +-0.05 m), closed by assemble (so on the intended branch).
bool random_configuration(const Model& model, Data& data, std::mt19937& rng, std::string& why) {
  const ModelInfo& info = model.info();
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const bool loops = info.num_dependent > 0;
  Eigen::VectorXd qi(info.num_independent);
  for (int k = 0; k < qi.size(); ++k) {
    const int c = info.independent_index[k];
    const double span = is_angle(info, c) ? (loops ? 0.35 : 1.0) : (loops ? 0.05 : 0.2);
    qi[k] = info.coordinates[c].guess + span * unit(rng);
  }
  try {
    assemble(model, data, qi.data());
  } catch (const Error& e) {
    why = e.what();
    return false;
  }
  int k = 0;
  if (smallest_branch(model, data.q, data.branch, &k) <= 0) {
    why = "branch condition '" + std::string(info.branch_conditions[k].name) + "' fails at " +
          describe_configuration(model, data.q);
    return false;
  }
  return true;
}

void random_rates(const Model& model, Data& data, std::mt19937& rng, double span) {
  const ModelInfo& info = model.info();
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int k = 0; k < info.num_independent; ++k) data.qd[info.independent_index[k]] = span * unit(rng);
  solve_velocities(model, data);
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

/// max |a - b| / max(1, max |b|).
double relative_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.size() == 0) return 0.0;
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

/// Keeps the worst figure and where it was met.
struct Worst {
  double value = 0;
  std::string where;
  void offer(double v, const std::string& at) {
    if (!(v <= value)) {  // a NaN is the worst of all
      value = v;
      where = at;
    }
  }
};

CheckFigure figure(std::string name, std::string description, double tolerance, std::string unit) {
  CheckFigure f;
  f.name = std::move(name);
  f.description = std::move(description);
  f.tolerance = tolerance;
  f.unit = std::move(unit);
  return f;
}

void finish(CheckFigure& f, const Worst& worst, int samples) {
  f.samples = samples;
  f.value = worst.value;
  f.passed = std::isfinite(worst.value) && (f.upper_bound ? worst.value <= f.tolerance : worst.value > f.tolerance);
  if (!std::isfinite(f.value)) f.value = std::numeric_limits<double>::max();  // never NaN in an output
  f.status = f.passed ? "ok" : "failed";
  if (!worst.where.empty()) f.detail = "worst at " + worst.where;
}

void no_states(CheckFigure& f, const CheckReport& report) {
  f.passed = false;
  f.status = "failed";
  f.value = std::numeric_limits<double>::max();
  f.detail = "no valid random state in " + std::to_string(report.states_drawn) + " tries (last: " +
             report.last_invalid + ")";
}

std::string at_state(const Model& model, int sample, const Eigen::VectorXd& q) {
  return "state " + std::to_string(sample + 1) + " (" + describe_configuration(model, q) + ")";
}

CheckFigure check_derivations(const Model& model, const std::vector<State>& states, const CheckOptions& options) {
  CheckFigure f = figure("derivations", "Jacobian form vs literal Lagrange: M, F, M_r, F_r", 1e-10, "1");
  const ModelInfo& a = model.info();
  const ModelInfo* b = options.second_derivation;
  auto unavailable = [&](const std::string& why) {
    f.status = "unavailable";
    f.passed = false;
    f.value = std::numeric_limits<double>::max();
    f.detail = why;
    return f;
  };
  if (!b) return unavailable(options.second_derivation_missing);
  if (b->num_coordinates != a.num_coordinates || b->num_parameters != a.num_parameters ||
      b->num_inputs != a.num_inputs || std::string_view(b->name) != a.name)
    return unavailable("the second derivation is of another model ('" + std::string(b->name) + "')");
  const int nq = a.num_coordinates, ni = a.num_independent;
  const bool reduced = a.reduced_mass_matrix && b->reduced_mass_matrix && a.reduced_forcing && b->reduced_forcing;
  Eigen::MatrixXd m1(nq, nq), m2(nq, nq), r1(ni, ni), r2(ni, ni);
  Eigen::VectorXd f1(nq), f2(nq), g1(ni), g2(ni);
  Worst worst;
  for (size_t s = 0; s < states.size(); ++s) {
    const KernelArgs args = model.args(states[s].q.data(), states[s].qd.data());
    a.mass_matrix(args, m1.data());
    b->mass_matrix(args, m2.data());
    a.forcing(args, f1.data());
    b->forcing(args, f2.data());
    double e = std::max(relative_difference(m1, m2), relative_difference(f1, f2));
    if (reduced) {
      a.reduced_mass_matrix(args, r1.data());
      b->reduced_mass_matrix(args, r2.data());
      a.reduced_forcing(args, g1.data());
      b->reduced_forcing(args, g2.data());
      e = std::max({e, relative_difference(r1, r2), relative_difference(g1, g2)});
    }
    worst.offer(e, at_state(model, static_cast<int>(s), states[s].q));
  }
  finish(f, worst, static_cast<int>(states.size()));
  return f;
}

CheckFigure check_augmented(const Model& model, const std::vector<State>& states) {
  CheckFigure f = figure("augmented_system", kAugmentedDescription, 1e-9, "1");
  const ModelInfo& info = model.info();
  const int nq = info.num_coordinates, nd = info.num_dependent;
  const bool reduced_kernels = !info.sparsity || info.sparsity->reduced_kernels;
  Data data(model);
  Worst worst;
  for (size_t s = 0; s < states.size(); ++s) {
    data.q = states[s].q;
    data.qd = states[s].qd;
    data.u = states[s].u;
    Eigen::VectorXd reduced;
    try {
      forward_dynamics(model, data);
      reduced = data.qdd;
      if (!reduced_kernels) {  // forward_dynamics solved the augmented system: reduce numerically instead
        reduce_numerically(model, data);
        const Eigen::VectorXd qi = data.reduced_mass_matrix.llt().solve(data.reduced_forcing +
                                                                         data.reduced_input_matrix * data.u);
        for (int k = 0; k < info.num_independent; ++k) reduced[info.independent_index[k]] = qi[k];
        const Eigen::VectorXd dep = data.velocity_map * qi + data.acceleration_bias;
        for (int r = 0; r < nd; ++r) reduced[info.dependent_index[r]] = dep[r];
      }
    } catch (const Error& e) {
      worst.offer(std::numeric_limits<double>::infinity(), at_state(model, static_cast<int>(s), data.q) + ": " + e.what());
      continue;
    }
    const Eigen::VectorXd solution = solve_augmented_system(model, data);
    double e = (reduced - solution.head(nq)).norm() / std::max(1.0, solution.head(nq).norm());
    // The constraint forces recovered from the reduced solution against the
    // system's own multipliers.
    data.qdd = reduced;
    try {
      compute_constraint_forces(model, data);
      const Eigen::VectorXd lambda = -solution.tail(nd);
      e = std::max(e, (data.lambda - lambda).norm() / std::max(1.0, lambda.norm()));
    } catch (const Error& error) {
      worst.offer(std::numeric_limits<double>::infinity(), at_state(model, static_cast<int>(s), data.q) + ": " + error.what());
      continue;
    }
    worst.offer(e, at_state(model, static_cast<int>(s), data.q));
  }
  finish(f, worst, static_cast<int>(states.size()));
  return f;
}

CheckFigure check_velocity_map(const Model& model, const std::vector<State>& states) {
  CheckFigure f = figure("velocity_map", "A vs central differences of the position solve", 1e-7, "1");
  const ModelInfo& info = model.info();
  const int nd = info.num_dependent, ni = info.num_independent;
  if (nd == 0) {
    f.status = "not_applicable";
    f.passed = true;
    f.detail = "no loops: no dependent coordinates";
    return f;
  }
  Data data(model), probe(model);
  const double h = 1e-6;
  Worst worst;
  Eigen::VectorXd column(nd);
  for (size_t s = 0; s < states.size(); ++s) {
    data.q = states[s].q;
    data.qd = states[s].qd;
    if (info.velocity_map) info.velocity_map(model.args(data.q.data()), data.velocity_map.data());
    else reduce_numerically(model, data);
    double e = 0;
    try {
      for (int k = 0; k < ni; ++k) {
        for (int sign : {+1, -1}) {
          probe.q = data.q;
          probe.q[info.independent_index[k]] += sign * h;
          solve_positions(model, probe);
          for (int r = 0; r < nd; ++r)
            column[r] = (sign > 0 ? 0.0 : column[r]) + sign * probe.q[info.dependent_index[r]] / (2 * h);
        }
        // Central differences: error O(h^2) plus rounding 1e-16 / h.
        e = std::max(e, (column - data.velocity_map.col(k)).cwiseAbs().maxCoeff() /
                            std::max(1.0, data.velocity_map.col(k).cwiseAbs().maxCoeff()));
      }
    } catch (const Error& err) {
      e = std::numeric_limits<double>::infinity();
      worst.offer(e, at_state(model, static_cast<int>(s), data.q) + ": " + err.what());
      continue;
    }
    worst.offer(e, at_state(model, static_cast<int>(s), data.q));
  }
  finish(f, worst, static_cast<int>(states.size()));
  return f;
}

CheckFigure check_energy(const Model& model, const std::vector<State>& states) {
  CheckFigure f = figure("energy_rate", "dE/dt vs input power + passive power", 1e-8, "1");
  const ModelInfo& info = model.info();
  Data data(model), probe(model);
  Worst worst;
  for (size_t s = 0; s < states.size(); ++s) {
    data.q = states[s].q;
    data.qd = states[s].qd;
    data.u = states[s].u;
    try {
      forward_dynamics(model, data);
    } catch (const Error& e) {
      worst.offer(std::numeric_limits<double>::infinity(), at_state(model, static_cast<int>(s), data.q) + ": " + e.what());
      continue;
    }
    compute_full_dynamics(model, data);
    data.passive_forces.setZero();
    if (info.passive_forces) info.passive_forces(model.args(data.q.data(), data.qd.data()), data.passive_forces.data());
    const Eigen::VectorXd input_force = data.input_matrix * data.u;
    const double power = data.qd.dot(input_force) + data.qd.dot(data.passive_forces);
    const double rate = energy_rate(model, data, probe);
    // The scale: the generalised forces' powers one by one (gravity's too).
    const double scale = std::max(1.0, (data.qd.cwiseProduct(data.forcing + input_force)).cwiseAbs().sum());
    worst.offer(std::abs(rate - power) / scale, at_state(model, static_cast<int>(s), data.q) + ": dE/dt " +
                                                    number(rate) + " W, power " + number(power) + " W");
  }
  finish(f, worst, static_cast<int>(states.size()));
  return f;
}

/// Random smooth inputs: two sinusoids per input, of gravity's order.
struct RandomInputs {
  Eigen::MatrixXd amplitude, frequency, phase;  // nu x 2
  Eigen::VectorXd offset;                       // nu: a muscle's mean excitation, else 0
  void evaluate(double t, double* u) const {
    for (int j = 0; j < amplitude.rows(); ++j) {
      u[j] = offset[j];
      for (int i = 0; i < 2; ++i) u[j] += amplitude(j, i) * std::sin(frequency(j, i) * t + phase(j, i));
    }
  }
};

/// A random reference for the independent coordinates, from the start:
/// q0 + a (sin(w t + p) - sin p) (angles 0.3 rad in open chains and 0.15
/// rad in loops, lengths 0.05 and 0.02 m, w from 3 to 10 rad/s).
struct RandomReference {
  Eigen::VectorXd start, amplitude, frequency, phase;
  void evaluate(double t, FeedbackLinearization::Reference& r) const {
    for (int k = 0; k < start.size(); ++k) {
      const double x = frequency[k] * t + phase[k], a = amplitude[k], w = frequency[k];
      r.q[k] = start[k] + a * (std::sin(x) - std::sin(phase[k]));
      r.qd[k] = a * w * std::cos(x);
      r.qdd[k] = -a * w * w * std::sin(x);
    }
  }
};

/// True when the inputs can give the independent coordinates any
/// accelerations at `state` (B_r of full rank ni), so that a motion can
/// track a reference.
bool fully_actuated(const Model& model, const State& state) {
  const ModelInfo& info = model.info();
  // A muscle's input is an excitation in [0, 1], not a force to be chosen.
  if (!info.reduced_dynamics || info.num_inputs < info.num_independent || info.num_muscles > 0) return false;
  Data data(model);
  data.q = state.q;
  data.qd = state.qd;
  data.u.setZero();
  try {
    forward_dynamics(model, data);
  } catch (const Error&) {
    return false;
  }
  return Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(data.reduced_input_matrix).rank() ==
         info.num_independent;
}

/// The loops along short motions from random valid states: where the inputs
/// can set every independent acceleration, the motion tracks a random
/// reference by feedback linearisation (so it stays near its start, where
/// the loops close); otherwise the inputs are random sinusoids.
void check_motions(const Model& model, const State& reference, const std::vector<State>& starts,
                   const CheckOptions& options, std::mt19937& rng, CheckFigure& loops, CheckFigure& branch) {
  const ModelInfo& info = model.info();
  const int nu = info.num_inputs, ni = info.num_independent;
  const bool closed = info.num_dependent > 0;
  Data scratch(model);
  scratch.q = reference.q;
  const Eigen::VectorXd scale = input_scale(model, scratch);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), positive(0.0, 1.0);
  Worst worst_residual;
  Worst lowest;  // the smallest branch condition, negated so that Worst keeps it
  lowest.value = -std::numeric_limits<double>::infinity();
  std::string failure;
  int runs = 0, tracked = 0;
  Eigen::VectorXd branch_values(std::max(1, info.num_branch_conditions));
  for (int m = 0; m < options.motions; ++m) {
    // With muscles the motions start at the reference configuration: a random
    // valid state can put a path shorter than its tendon (a rigid tendon
    // cannot be there).
    const State& start = info.num_muscles > 0 ? reference : starts[m % starts.size()];
    RandomInputs inputs{Eigen::MatrixXd(nu, 2), Eigen::MatrixXd(nu, 2), Eigen::MatrixXd(nu, 2),
                        Eigen::VectorXd::Zero(nu)};
    // Muscles: excitations of 0.02 +- 0.02 (inside [0, 1]), a gentle motion.
    for (int k = 0; k < info.num_muscles; ++k) inputs.offset[info.muscles[k].input] = 0.02;
    for (int j = 0; j < nu; ++j)
      for (int i = 0; i < 2; ++i) {
        inputs.amplitude(j, i) = (inputs.offset[j] > 0 ? 0.01 * positive(rng) : 0.1 * scale[j] * unit(rng));
        inputs.frequency(j, i) = 2.0 + 8.0 * positive(rng);
        inputs.phase(j, i) = M_PI * unit(rng);
      }
    RandomReference path{Eigen::VectorXd(ni), Eigen::VectorXd(ni), Eigen::VectorXd(ni), Eigen::VectorXd(ni)};
    for (int k = 0; k < ni; ++k) {
      const int c = info.independent_index[k];
      path.start[k] = start.q[c];
      path.amplitude[k] = (is_angle(info, c) ? (closed ? 0.15 : 0.3) : (closed ? 0.02 : 0.05)) * unit(rng);
      path.frequency[k] = 3.0 + 7.0 * positive(rng);
      path.phase[k] = M_PI * unit(rng);
    }
    const bool track = fully_actuated(model, start);
    std::unique_ptr<InputSchedule> schedule;
    if (track)
      schedule = std::make_unique<FeedbackLinearization>(
          model, [&path](double t, FeedbackLinearization::Reference& r) { path.evaluate(t, r); },
          Eigen::VectorXd::Constant(ni, 100.0), Eigen::VectorXd::Constant(ni, 20.0));
    else
      schedule = std::make_unique<CallbackInputs>(
          [&inputs](double t, const Model&, const Data&, double* u) { inputs.evaluate(t, u); });
    Simulator sim(model, *schedule);
    FeedbackLinearization::Reference r0{Eigen::VectorXd(ni), Eigen::VectorXd(ni), Eigen::VectorXd(ni)};
    path.evaluate(0.0, r0);
    if (!track) r0.qd.setZero();
    ++runs;
    tracked += track;
    const std::string motion = "motion " + std::to_string(m + 1) + (track ? " (tracking a random reference)" : " (random inputs)");
    try {
      sim.reset(0.0, r0.q.data(), r0.qd.data());
      sim.run(options.motion_time, 0.0, [&](double t, Data& data) {
        const std::string at = motion + ", t = " + number(t) + " s (" + describe_configuration(model, data.q) + ")";
        worst_residual.offer(constraint_residual(model, data), at);
        int k = 0;
        const double b = smallest_branch(model, data.q, branch_values, &k);
        if (std::isfinite(b))
          lowest.offer(-b, at + ", condition '" + std::string(info.branch_conditions[k].name) + "'");
      });
    } catch (const Error& e) {
      failure = motion + ": " + e.what();
      break;
    }
  }
  finish(loops, worst_residual, runs);
  if (info.num_dependent == 0) {
    loops.status = "not_applicable";
    loops.detail = "no loops: no constraints";
  }
  if (info.num_branch_conditions == 0) {
    branch.status = "not_applicable";
    branch.passed = true;
    branch.samples = runs;
    branch.detail = "the model has no branch conditions";
  } else {
    Worst smallest{-lowest.value, lowest.where};
    finish(branch, smallest, runs);
  }
  const std::string kind = std::to_string(tracked) + " of " + std::to_string(runs) + " motions tracking a random reference";
  for (CheckFigure* f : {&loops, &branch}) {
    if (!failure.empty()) {
      f->passed = false;
      f->status = "failed";
      f->detail = f == &loops ? failure : "the motion failed (loops_along_motion says where)";
    } else if (f->status == "ok") {
      f->detail = kind + "; " + f->detail;
    }
  }
}

}  // namespace

bool CheckReport::passed() const {
  return std::all_of(checks.begin(), checks.end(), [](const CheckFigure& f) { return f.passed; });
}

std::string CheckReport::failed() const {
  std::string out;
  for (const auto& f : checks)
    if (!f.passed) out += (out.empty() ? "" : ", ") + f.name;
  return out;
}

double energy_rate(const Model& model, const Data& data, Data& probe, double* step) {
  const int ns = model.num_segments();
  auto energy_at = [&](double s) {
    probe.q = data.q + s * data.qd + 0.5 * s * s * data.qdd;
    probe.qd = data.qd + s * data.qdd;
    compute_energy(model, probe);
    return probe.energy[2 * ns + 2];
  };
  auto central = [&](double h) { return (energy_at(h) - energy_at(-h)) / (2 * h); };
  const double rate_scale = std::max({1.0, data.qd.cwiseAbs().maxCoeff(), std::sqrt(data.qdd.cwiseAbs().maxCoeff())});
  const double h = 5e-3 / rate_scale;
  if (step) *step = h;
  const double r1 = (4 * central(h / 2) - central(h)) / 3;
  const double r2 = (4 * central(h / 4) - central(h / 2)) / 3;
  return (16 * r2 - r1) / 15;
}

Eigen::VectorXd solve_augmented_system(const Model& model, Data& data) {
  const int nq = model.info().num_coordinates, nd = model.info().num_dependent;
  compute_full_dynamics(model, data);
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(nq + nd, nq + nd);
  kkt.topLeftCorner(nq, nq) = data.mass_matrix;
  kkt.topRightCorner(nq, nd) = data.constraint_jacobian.transpose();
  kkt.bottomLeftCorner(nd, nq) = data.constraint_jacobian;
  Eigen::VectorXd rhs(nq + nd);
  rhs << data.forcing + data.input_matrix * data.u, data.constraint_bias;
  return kkt.fullPivLu().solve(rhs);
}

CheckReport check_model(const Model& model, const CheckOptions& options) {
  if (options.samples < 1) throw Error("check: samples must be at least 1, got " + std::to_string(options.samples));
  if (options.motions < 1) throw Error("check: motions must be at least 1, got " + std::to_string(options.motions));
  if (!(options.motion_time > 0) || !std::isfinite(options.motion_time))
    throw Error("check: the motion time must be a positive number of seconds");
  const ModelInfo& info = model.info();
  CheckReport report;
  report.model = info.name;
  report.seed = options.seed;
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);

  // The reference configuration (for the input scale) and the random states.
  Data data(model);
  State reference;
  {
    Eigen::VectorXd qi(info.num_independent);
    for (int k = 0; k < qi.size(); ++k) qi[k] = info.coordinates[info.independent_index[k]].guess;
    try {
      assemble(model, data, qi.data());
    } catch (const Error&) {
      for (int i = 0; i < info.num_coordinates; ++i) data.q[i] = info.coordinates[i].guess;
    }
    reference.q = data.q;
  }
  const Eigen::VectorXd scale = input_scale(model, data);
  std::vector<State> states;
  while (static_cast<int>(states.size()) < options.samples && report.states_drawn < 5 * options.samples) {
    ++report.states_drawn;
    if (!random_configuration(model, data, rng, report.last_invalid)) continue;
    try {
      random_rates(model, data, rng, 3.0);
    } catch (const Error& e) {
      report.last_invalid = e.what();
      continue;
    }
    State s{data.q, data.qd, Eigen::VectorXd(info.num_inputs)};
    for (int j = 0; j < info.num_inputs; ++j) s.u[j] = scale[j] * unit(rng);
    states.push_back(std::move(s));
  }
  report.states_valid = static_cast<int>(states.size());

  CheckFigure loops = figure("loops_along_motion", "max |phi| along random-input motions", 1e-9, "m");
  CheckFigure branch = figure("branch_along_motion", "smallest branch condition along the motions", 0.0, "1");
  branch.upper_bound = false;
  if (info.num_branch_conditions > 0) branch.unit = info.branch_conditions[0].unit;
  if (states.empty()) {
    report.checks = {figure("derivations", "Jacobian form vs literal Lagrange: M, F, M_r, F_r", 1e-10, "1"),
                     figure("augmented_system", kAugmentedDescription, 1e-9, "1"),
                     figure("velocity_map", "A vs central differences of the position solve", 1e-7, "1"),
                     figure("energy_rate", "dE/dt vs input power + passive power", 1e-8, "1"), loops, branch};
    for (auto& f : report.checks) no_states(f, report);
    return report;
  }
  report.checks.push_back(check_derivations(model, states, options));
  report.checks.push_back(check_augmented(model, states));
  report.checks.push_back(check_velocity_map(model, states));
  report.checks.push_back(check_energy(model, states));
  check_motions(model, reference, states, options, rng, loops, branch);
  report.checks.push_back(loops);
  report.checks.push_back(branch);
  return report;
}

}  // namespace biodyn
