#include "biodyn/dynamics.hpp"

#include <cmath>
#include <cstdio>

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
    data.q_saved = data.q;
    double scale = 1.0;
    for (int halvings = 0;; ++halvings) {
      for (int k = 0; k < nd; ++k) data.q[info.dependent_index[k]] = data.q_saved[info.dependent_index[k]] - scale * data.newton_step[k];
      const double trial = evaluate_constraints(model, data);
      if (trial < residual) {
        residual = trial;
        break;
      }
      if (halvings == 8) {
        // No decrease: at the rounding floor the loop is closed; elsewhere
        // Newton has stalled and the next pass reports it.
        for (int k = 0; k < nd; ++k) data.q[info.dependent_index[k]] = data.q_saved[info.dependent_index[k]];
        if (residual < 1e-11) {
          check_branch(model, data);
          return;
        }
        data.newton_iterations = options.max_iterations - 1;  // report it now
        break;
      }
      scale *= 0.5;
    }
    ++data.newton_iterations;
  }
  check_branch(model, data);
}

void assemble(const Model& model, Data& data, const double* q_independent, const NewtonOptions& options) {
  const ModelInfo& info = model.info();
  const int ni = info.num_independent;
  for (int i = 0; i < model.num_coordinates(); ++i) data.q[i] = info.coordinates[i].guess;
  if (info.num_dependent == 0) {
    for (int k = 0; k < ni; ++k) data.q[info.independent_index[k]] = q_independent[k];
    return;
  }
  // The reference configuration closes for the default parameters; with
  // other parameters it is the starting guess.
  solve_positions(model, data, options);
  // Continuation in steps of at most 0.1 (rad or m) per independent coordinate.
  double span = 0.0;
  for (int k = 0; k < ni; ++k)
    span = std::max(span, std::abs(q_independent[k] - info.coordinates[info.independent_index[k]].guess));
  const int steps = std::max(1, static_cast<int>(std::ceil(span / 0.1)));
  for (int s = 1; s <= steps; ++s) {
    const double t = static_cast<double>(s) / steps;
    for (int k = 0; k < ni; ++k) {
      const double start = info.coordinates[info.independent_index[k]].guess;
      data.q[info.independent_index[k]] = start + t * (q_independent[k] - start);
    }
    solve_positions(model, data, options);
  }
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
  const ModelInfo& info = model.info();
  const KernelArgs args = model.args(data.q.data(), data.qd.data(), nullptr, data.u.data());
  info.reduced_mass_matrix(args, data.reduced_mass_matrix.data());
  info.reduced_forcing(args, data.reduced_forcing.data());
  info.reduced_input_matrix(args, data.reduced_input_matrix.data());
  data.reduced_llt.compute(data.reduced_mass_matrix);
  if (data.reduced_llt.info() != Eigen::Success || !data.reduced_mass_matrix.allFinite()) {
    throw Error(std::string(info.name) + ": the reduced mass matrix is not positive definite (a singular "
                "configuration of the loops) at " + describe_configuration(model, data.q));
  }
  data.rhs = data.reduced_forcing;
  data.rhs.noalias() += data.reduced_input_matrix * data.u;
  data.qdd_independent = data.reduced_llt.solve(data.rhs);
  for (int k = 0; k < info.num_independent; ++k) data.qdd[info.independent_index[k]] = data.qdd_independent[k];
  if (info.num_dependent == 0) return;
  info.velocity_map(args, data.velocity_map.data());
  info.acceleration_bias(args, data.acceleration_bias.data());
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
