#include "biodyn/dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string_view>
#include <vector>

#include "biodyn/error.hpp"

namespace biodyn {
namespace {

const ModelInfo& info_of(const Model& m) { return m.info(); }

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string dependent_names(const Model& model) {
  std::string s;
  for (int k = 0; k < model.num_dependent(); ++k)
    s += (k ? ", " : "") + std::string(model.info().coordinates[model.info().dependent_index[k]].name);
  return s;
}

double max_abs(const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

// Residual phi(q) into data.constraints; returns max |phi|.
double evaluate_constraints(const Model& model, Data& data) {
  info_of(model).constraints(model.args(data.q.data()), data.constraints.data());
  return max_abs(data.constraints);
}

void check_branch(const Model& model, Data& data) {
  const ModelInfo& info = model.info();
  if (info.num_branch_conditions == 0) return;
  info.branch_values(model.args(data.q.data()), data.branch.data());
  for (int k = 0; k < info.num_branch_conditions; ++k) {
    if (!(data.branch[k] > 0)) {
      throw Error(std::string(info.name) + ": the loop closed on the wrong branch (" + info.branch_conditions[k].doc +
                  " fails, value " + format_number(data.branch[k]) + ") at " +
                  describe_configuration(model, data.q));
    }
  }
}

}  // namespace

std::string describe_configuration(const Model& model, const Eigen::VectorXd& q) {
  std::string s;
  for (int i = 0; i < model.num_coordinates(); ++i) {
    const CoordinateInfo& c = model.info().coordinates[i];
    s += (i ? ", " : "") + std::string(c.name) + " = " + format_number(q[i]);
    if (std::string_view(c.unit) == "rad") s += " rad (" + format_number(q[i] * 180.0 / M_PI) + " deg)";
    else if (c.unit[0]) s += std::string(" ") + c.unit;
  }
  return s;
}

void solve_positions(const Model& model, Data& data, const NewtonOptions& options) {
  const ModelInfo& info = model.info();
  const int nd = info.num_dependent;
  data.newton_iterations = 0;
  if (nd == 0) return;
  double residual = evaluate_constraints(model, data);
  while (!(residual <= options.tolerance)) {
    if (data.newton_iterations >= options.max_iterations || !std::isfinite(residual)) {
      throw Error(std::string(info.name) + ": the loop cannot close: residual max|phi| = " + format_number(residual) +
                  " after " + std::to_string(data.newton_iterations) + " Newton steps in " + dependent_names(model) +
                  ", at " + describe_configuration(model, data.q));
    }
    info.constraint_jacobian(model.args(data.q.data()), data.constraint_jacobian.data());
    for (int k = 0; k < nd; ++k) data.dependent_jacobian.col(k) = data.constraint_jacobian.col(info.dependent_index[k]);
    data.dependent_lu.compute(data.dependent_jacobian);
    // Pivot ratio of the LU factors: a cheap, allocation-free singularity test.
    const auto pivots = data.dependent_lu.matrixLU().diagonal().cwiseAbs();
    const double rcond = pivots.minCoeff() / pivots.maxCoeff();
    if (!(rcond > 1e-13)) {
      throw Error(std::string(info.name) + ": the Jacobian of the constraints in the dependent coordinates (" +
                  dependent_names(model) + ") is singular (pivot ratio " + format_number(rcond) + ") at " +
                  describe_configuration(model, data.q));
    }
    data.newton_step = data.dependent_lu.solve(data.constraints);
    // Damped Newton: halve the step while it does not reduce the residual.
    // A tiny step that does not reduce a residual below 1e-11 means the
    // rounding floor is reached: the loop is closed. A large one means there
    // is no solution nearby (just beyond a toggle, where the loop cannot
    // close): that is a failure, however small the residual.
    const double step_size = data.newton_step.cwiseAbs().maxCoeff();
    data.q_saved = data.q;
    double scale = 1.0;
    for (int halvings = 0;; ++halvings) {
      for (int k = 0; k < nd; ++k) data.q[info.dependent_index[k]] = data.q_saved[info.dependent_index[k]] - scale * data.newton_step[k];
      const double trial = evaluate_constraints(model, data);
      if (trial < residual) {
        residual = trial;
        break;
      }
      const bool rounding_floor = residual < 1e-11 && step_size < 1e-9;
      if (halvings == 8 || rounding_floor) {
        for (int k = 0; k < nd; ++k) data.q[info.dependent_index[k]] = data.q_saved[info.dependent_index[k]];
        if (rounding_floor) {
          check_branch(model, data);
          return;
        }
        data.newton_iterations = options.max_iterations - 1;  // stalled: report it now
        break;
      }
      scale *= 0.5;
    }
    ++data.newton_iterations;
  }
  check_branch(model, data);
}

namespace {

// Moves the independent coordinates in `group` from their values in data.q
// to `target` in steps of at most 0.1 (rad or m), closing the loops at each.
void continue_coordinates(const Model& model, Data& data, const std::vector<int>& group, const double* target,
                          const NewtonOptions& options) {
  const ModelInfo& info = model.info();
  double start[64];
  double span = 0.0;
  for (int k : group) {
    start[k] = data.q[info.independent_index[k]];
    span = std::max(span, std::abs(target[k] - start[k]));
  }
  const int steps = std::max(1, static_cast<int>(std::ceil(span / 0.1)));
  for (int s = 1; s <= steps; ++s) {
    const double t = static_cast<double>(s) / steps;
    for (int k : group) data.q[info.independent_index[k]] = start[k] + t * (target[k] - start[k]);
    solve_positions(model, data, options);
  }
}

}  // namespace

void assemble(const Model& model, Data& data, const double* q_independent, const NewtonOptions& options) {
  const ModelInfo& info = model.info();
  const int ni = info.num_independent;
  if (ni > 64) throw Error(std::string(info.name) + ": assemble supports at most 64 independent coordinates");
  auto reset = [&] {
    for (int i = 0; i < model.num_coordinates(); ++i) data.q[i] = info.coordinates[i].guess;
  };
  reset();
  if (info.num_dependent == 0) {
    for (int k = 0; k < ni; ++k) data.q[info.independent_index[k]] = q_independent[k];
    return;
  }
  // The reference configuration closes for the default parameters. Changed
  // parameters are reached first, by continuation at the reference
  // configuration in steps of 2% of their relative change (a seat moved from
  // upright to recumbent keeps the legs on the same branch).
  Eigen::VectorXd defaults(info.num_parameters);
  for (int i = 0; i < info.num_parameters; ++i) defaults[i] = info.parameters[i].default_value;
  double parameter_span = 0.0;
  for (int i = 0; i < info.num_parameters; ++i)
    if (model.parameters()[i] != defaults[i])
      parameter_span = std::max(parameter_span, std::abs(model.parameters()[i] - defaults[i]) /
                                                     std::max({1e-3, std::abs(defaults[i]), std::abs(model.parameters()[i])}));
  auto reference = [&] {
    reset();
    // Most changed parameters (masses, loads, a flywheel) leave the loops
    // alone: try them directly, and continue only if that fails.
    if (parameter_span > 0) {
      try {
        solve_positions(model, data, options);
        return;
      } catch (const Error&) {
        reset();
      }
    }
    const int steps = static_cast<int>(std::ceil(parameter_span / 0.02));
    for (int s = 1; s < steps; ++s)
      solve_positions(model.with_parameter_values(defaults + (static_cast<double>(s) / steps) *
                                                              (model.parameters() - defaults)),
                      data, options);
    solve_positions(model, data, options);
  };
  // Then the independent coordinates. A straight path in their space can
  // cross configurations where a loop cannot close (a leg straight), so other
  // paths are tried: one coordinate at a time, in both orders, and with
  // angles moved the short way round (then set to the value asked for).
  std::vector<std::vector<std::vector<int>>> paths;
  std::vector<int> all(ni);
  for (int k = 0; k < ni; ++k) all[k] = k;
  paths.push_back({all});
  if (ni > 1) {
    std::vector<std::vector<int>> forward, backward;
    for (int k = 0; k < ni; ++k) forward.push_back({k});
    for (int k = ni; k-- > 0;) backward.push_back({k});
    paths.push_back(forward);
    paths.push_back(backward);
  }
  // Targets: as given, each angle the short way round from the reference,
  // and each angle the long way round.
  std::vector<std::vector<double>> targets(1, std::vector<double>(q_independent, q_independent + ni));
  std::vector<double> short_way = targets[0], long_way = targets[0];
  for (int k = 0; k < ni; ++k) {
    const CoordinateInfo& c = info.coordinates[info.independent_index[k]];
    if (std::string_view(c.unit) != "rad") continue;
    short_way[k] = c.guess + std::remainder(q_independent[k] - c.guess, 2 * M_PI);
    long_way[k] = short_way[k] + (short_way[k] > c.guess ? -2 * M_PI : 2 * M_PI);
  }
  if (short_way != targets[0]) targets.push_back(short_way);
  if (long_way != targets[0]) targets.push_back(long_way);
  std::string first_error;
  for (size_t wrap = 0; wrap < targets.size(); ++wrap) {
    for (const auto& path : paths) {
      try {
        reference();
        for (const auto& group : path) continue_coordinates(model, data, group, targets[wrap].data(), options);
        if (wrap) {
          for (int k = 0; k < ni; ++k) data.q[info.independent_index[k]] = q_independent[k];
          solve_positions(model, data, options);
        }
        return;
      } catch (const Error& e) {
        if (first_error.empty()) first_error = e.what();
      }
    }
  }
  throw Error(first_error);
}

void solve_velocities(const Model& model, Data& data) {
  const ModelInfo& info = model.info();
  if (info.num_dependent == 0) return;
  info.velocity_map(model.args(data.q.data()), data.velocity_map.data());
  for (int r = 0; r < info.num_dependent; ++r) {
    double v = 0.0;
    for (int k = 0; k < info.num_independent; ++k) v += data.velocity_map(r, k) * data.qd[info.independent_index[k]];
    data.qd[info.dependent_index[r]] = v;
  }
}

void forward_dynamics(const Model& model, Data& data) {
  evaluate_reduced_dynamics(model, data);
  solve_accelerations(model, data);
}

void evaluate_reduced_dynamics(const Model& model, Data& data) {
  const ModelInfo& info = model.info();
  const int nd = info.num_dependent, nu = info.num_inputs;
  info.reduced_dynamics(model.args(data.q.data(), data.qd.data()), data.reduced_dynamics.data());
  // Unpack [A, qd_dep, b, M_r, F_r, B_r, qd . Q_p], each column-major.
  const double* x = data.reduced_dynamics.data();
  auto take = [&x](auto& m) {
    std::copy(x, x + m.size(), m.data());
    x += m.size();
  };
  take(data.velocity_map);
  for (int r = 0; r < nd; ++r) data.qd[info.dependent_index[r]] = *x++;
  take(data.acceleration_bias);
  take(data.reduced_mass_matrix);
  take(data.reduced_forcing);
  if (nu > 0) take(data.reduced_input_matrix);
  data.passive_power = *x;
}

void solve_accelerations(const Model& model, Data& data) {
  const ModelInfo& info = model.info();
  data.reduced_llt.compute(data.reduced_mass_matrix);
  if (data.reduced_llt.info() != Eigen::Success || !data.reduced_mass_matrix.allFinite()) {
    throw Error(std::string(info.name) + ": the reduced mass matrix is not positive definite (a singular "
                "configuration of the loops) at " + describe_configuration(model, data.q));
  }
  data.rhs = data.reduced_forcing;
  data.rhs.noalias() += data.reduced_input_matrix * data.u;
  data.qdd_independent = data.reduced_llt.solve(data.rhs);
  for (int k = 0; k < info.num_independent; ++k) data.qdd[info.independent_index[k]] = data.qdd_independent[k];
  for (int r = 0; r < info.num_dependent; ++r) {
    double a = data.acceleration_bias[r];
    for (int k = 0; k < info.num_independent; ++k) a += data.velocity_map(r, k) * data.qdd_independent[k];
    data.qdd[info.dependent_index[r]] = a;
  }
}

void compute_g_matrix(const Model&, Data& data) {
  data.g_matrix = data.reduced_llt.solve(data.reduced_input_matrix);
  data.drift = data.reduced_llt.solve(data.reduced_forcing);
}

void compute_full_dynamics(const Model& model, Data& data) {
  const ModelInfo& info = model.info();
  const KernelArgs args = model.args(data.q.data(), data.qd.data());
  info.mass_matrix(args, data.mass_matrix.data());
  info.forcing(args, data.forcing.data());
  info.input_matrix(args, data.input_matrix.data());
  info.constraints(args, data.constraints.data());
  info.constraint_jacobian(args, data.constraint_jacobian.data());
  info.constraint_bias(args, data.constraint_bias.data());
}

void compute_energy(const Model& model, Data& data) {
  model.info().energy(model.args(data.q.data(), data.qd.data()), data.energy.data());
}

void compute_outputs(const Model& model, Data& data) {
  model.info().output_values(model.args(data.q.data(), data.qd.data(), data.qdd.data(), data.u.data()),
                       data.outputs.data());
}

double constraint_residual(const Model& model, Data& data) { return evaluate_constraints(model, data); }

}  // namespace biodyn
