#include "biodyn/dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string_view>
#include <vector>

#include "biodyn/error.hpp"
#include "biodyn/finite.hpp"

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

// ----- The sparse path (issue 6) ---------------------------------------------

bool use_sparse(const Data& data, int size, int from) {
  return data.solver == Solver::kSparse || (data.solver == Solver::kAuto && size >= from);
}

Pattern pattern_of(const SparsityPattern* p, int rows, int cols) {
  Pattern out;
  out.rows = rows;
  out.cols = cols;
  if (p) {
    out.column_start.assign(p->column_start, p->column_start + cols + 1);
    out.row_index.assign(p->row_index, p->row_index + p->nnz);
    return out;
  }
  // Kernels generated before patterns existed: dense.
  for (int j = 0; j <= cols; ++j) out.column_start.push_back(j * rows);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) out.row_index.push_back(i);
  return out;
}

void gather(SparseWorkspace::System& sys, const double* first, int first_size, const double* second) {
  for (size_t k = 0; k < sys.source.size(); ++k) {
    const int at = sys.source[k];
    sys.values[k] = at < first_size ? first[at] : second[at - first_size];
  }
}

// J_dep's pattern: the dependent columns of J; values gathered from J.
SparseWorkspace::System& newton_system(const Model& model, Data& data) {
  SparseWorkspace::System& sys = data.sparse.newton;
  if (!sys.source.empty() || model.num_dependent() == 0) return sys;
  const ModelInfo& info = model.info();
  const int nd = info.num_dependent, nq = info.num_coordinates;
  const Pattern jac = pattern_of(info.sparsity ? &info.sparsity->constraint_jacobian : nullptr, nd, nq);
  sys.pattern = {nd, nd, {0}, {}};
  for (int k = 0; k < nd; ++k) {
    const int c = info.dependent_index[k];
    for (int e = jac.column_start[c]; e < jac.column_start[c + 1]; ++e) {
      sys.pattern.row_index.push_back(jac.row_index[e]);
      sys.source.push_back(c * nd + jac.row_index[e]);
    }
    sys.pattern.column_start.push_back(sys.pattern.nnz());
  }
  sys.values.resize(sys.source.size());
  return sys;
}

// [M J^T; J 0]: values gathered from M (offsets < nq^2) and J.
SparseWorkspace::System& augmented_system(const Model& model, Data& data) {
  SparseWorkspace::System& sys = data.sparse.augmented;
  if (!sys.source.empty()) return sys;
  const ModelInfo& info = model.info();
  const int nq = info.num_coordinates, nd = info.num_dependent;
  const Pattern m = pattern_of(info.sparsity ? &info.sparsity->mass_matrix : nullptr, nq, nq);
  const Pattern jac = pattern_of(info.sparsity ? &info.sparsity->constraint_jacobian : nullptr, nd, nq);
  sys.pattern = {nq + nd, nq + nd, {0}, {}};
  std::vector<std::vector<int>> jac_rows(nd);  // J^T columns: the q entries of each constraint
  for (int j = 0; j < nq; ++j) {
    for (int e = m.column_start[j]; e < m.column_start[j + 1]; ++e) {
      sys.pattern.row_index.push_back(m.row_index[e]);
      sys.source.push_back(j * nq + m.row_index[e]);
    }
    for (int e = jac.column_start[j]; e < jac.column_start[j + 1]; ++e) {
      const int r = jac.row_index[e];
      sys.pattern.row_index.push_back(nq + r);
      sys.source.push_back(nq * nq + j * nd + r);
      jac_rows[r].push_back(j);
    }
    sys.pattern.column_start.push_back(sys.pattern.nnz());
  }
  for (int r = 0; r < nd; ++r) {
    for (int j : jac_rows[r]) {
      sys.pattern.row_index.push_back(j);
      sys.source.push_back(nq * nq + j * nd + r);
    }
    sys.pattern.column_start.push_back(sys.pattern.nnz());
  }
  sys.values.resize(sys.source.size());
  return sys;
}

SparseWorkspace::System& mass_system(const Model& model, Data& data) {
  SparseWorkspace::System& sys = data.sparse.mass;
  if (!sys.source.empty() || model.num_independent() == 0) return sys;
  const ModelInfo& info = model.info();
  const int ni = info.num_independent;
  sys.pattern = pattern_of(info.sparsity ? &info.sparsity->reduced_mass_matrix : nullptr, ni, ni);
  for (int j = 0; j < ni; ++j)
    for (int e = sys.pattern.column_start[j]; e < sys.pattern.column_start[j + 1]; ++e)
      sys.source.push_back(j * ni + sys.pattern.row_index[e]);
  sys.values.resize(sys.source.size());
  return sys;
}

// Factorises J_dep at data.constraint_jacobian (dense LU or KLU); returns the
// pivot ratio min |u_ii| / max |u_ii| of the factors.
double factor_dependent_jacobian(const Model& model, Data& data) {
  const ModelInfo& info = model.info();
  const int nd = info.num_dependent;
  if (use_sparse(data, nd, kSparseNewtonFrom)) {
    SparseWorkspace::System& sys = newton_system(model, data);
    gather(sys, data.constraint_jacobian.data(), nd * info.num_coordinates, nullptr);
    if (!data.sparse.newton_lu.analyzed()) data.sparse.newton_lu.analyze(sys.pattern);
    return data.sparse.newton_lu.factorize(sys.values.data()) ? data.sparse.newton_lu.rcond() : 0.0;
  }
  for (int k = 0; k < nd; ++k) data.dependent_jacobian.col(k) = data.constraint_jacobian.col(info.dependent_index[k]);
  data.dependent_lu.compute(data.dependent_jacobian);
  const auto pivots = data.dependent_lu.matrixLU().diagonal().cwiseAbs();
  return pivots.minCoeff() / pivots.maxCoeff();
}

// x = J_dep^-1 b with the factors of factor_dependent_jacobian (b and x
// distinct: Eigen's in-place permutation would allocate).
void solve_dependent(const Model& model, Data& data, const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  if (use_sparse(data, model.num_dependent(), kSparseNewtonFrom)) {
    x = b;
    data.sparse.newton_lu.solve(x.data());
  } else {
    x = data.dependent_lu.solve(b);
  }
}

[[noreturn]] void throw_singular_dependent(const Model& model, Data& data, double rcond) {
  throw Error(std::string(model.name()) + ": the Jacobian of the constraints in the dependent coordinates (" +
              dependent_names(model) + ") is singular (pivot ratio " + format_number(rcond) + ") at " +
              describe_configuration(model, data.q));
}

[[noreturn]] void throw_not_positive_definite(const Model& model, Data& data) {
  throw Error(std::string(model.name()) + ": the reduced mass matrix is not positive definite (a singular "
              "configuration of the loops) at " + describe_configuration(model, data.q));
}

// Forward dynamics of a model without reduced kernels: the augmented system
//   [M J^T; J 0] [qdd; mu] = [F + B u; gamma],  lambda = -mu.
void augmented_forward_dynamics(const Model& model, Data& data) {
  const ModelInfo& info = model.info();
  const int nq = info.num_coordinates, nd = info.num_dependent;
  compute_full_dynamics(model, data);
  data.augmented_rhs.head(nq) = data.forcing;
  data.augmented_rhs.head(nq).noalias() += data.input_matrix * data.u;
  data.augmented_rhs.tail(nd) = data.constraint_bias;
  double rcond;
  if (use_sparse(data, nq + nd, kSparseAugmentedFrom)) {
    SparseWorkspace::System& sys = augmented_system(model, data);
    gather(sys, data.mass_matrix.data(), nq * nq, data.constraint_jacobian.data());
    if (!data.sparse.augmented_lu.analyzed()) data.sparse.augmented_lu.analyze(sys.pattern);
    rcond = data.sparse.augmented_lu.factorize(sys.values.data()) ? data.sparse.augmented_lu.rcond() : 0.0;
    data.augmented_solution = data.augmented_rhs;
    if (rcond > 1e-14) data.sparse.augmented_lu.solve(data.augmented_solution.data());
  } else {
    data.augmented.topLeftCorner(nq, nq) = data.mass_matrix;
    data.augmented.topRightCorner(nq, nd) = data.constraint_jacobian.transpose();
    data.augmented.bottomLeftCorner(nd, nq) = data.constraint_jacobian;
    data.augmented.bottomRightCorner(nd, nd).setZero();
    data.augmented_lu.compute(data.augmented);
    const auto pivots = data.augmented_lu.matrixLU().diagonal().cwiseAbs();
    rcond = pivots.minCoeff() / pivots.maxCoeff();
    if (rcond > 1e-14) data.augmented_solution = data.augmented_lu.solve(data.augmented_rhs);
  }
  if (!(rcond > 1e-14))
    throw Error(std::string(info.name) + ": the augmented system [M J^T; J 0] is singular (pivot ratio " +
                format_number(rcond) + ": redundant constraints or a singular configuration of the loops) at " +
                describe_configuration(model, data.q));
  data.qdd = data.augmented_solution.head(nq);
  data.lambda = -data.augmented_solution.tail(nd);
  for (int k = 0; k < info.num_independent; ++k) data.qdd_independent[k] = data.qdd[info.independent_index[k]];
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

std::string describe_state(const Model& model, const Data& data) {
  const ModelInfo& info = model.info();
  std::string s = describe_configuration(model, data.q) + "; rates ";
  for (int i = 0; i < info.num_coordinates; ++i)
    s += (i ? ", " : "") + std::string(info.coordinates[i].name) + "' = " + format_number(data.qd[i]);
  if (info.num_inputs > 0) {
    s += "; inputs ";
    for (int j = 0; j < info.num_inputs; ++j)
      s += (j ? ", " : "") + std::string(info.inputs[j].name) + " = " + format_number(data.u[j]);
  }
  return s;
}

namespace {

// The first entry of `values` that is not finite, or -1.
int first_non_finite(const Eigen::VectorXd& values) {
  for (int i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i])) return i;
  return -1;
}

[[noreturn]] void throw_non_finite(const Model& model, const Data& data, const std::string& quantity, double value,
                                   double t) {
  throw Error(std::string(model.name()) + ": " + quantity + " is not finite (" + non_finite_text(value) + ")" +
              (std::isfinite(t) ? " at t = " + format_number(t) + " s" : std::string()) + " in the state " +
              describe_state(model, data));
}

}  // namespace

void check_finite_dynamics(const Model& model, const Data& data, double t) {
  const ModelInfo& info = model.info();
  struct Entry {
    const Eigen::VectorXd* values;
    const char* quantity;
    const char* suffix;
  };
  for (const Entry& e : {Entry{&data.u, "the input ", ""}, Entry{&data.q, "the coordinate ", ""},
                         Entry{&data.qd, "the rate ", "'"}, Entry{&data.qdd, "the acceleration ", "''"}}) {
    const int i = first_non_finite(*e.values);
    if (i < 0) continue;
    const char* name = e.values == &data.u ? info.inputs[i].name : info.coordinates[i].name;
    throw_non_finite(model, data, e.quantity + std::string(name) + e.suffix, (*e.values)[i], t);
  }
}

void check_finite_energy(const Model& model, const Data& data, double t) {
  const int i = first_non_finite(data.energy);
  if (i < 0) return;
  const int ns = model.num_segments();
  const std::string what = i < ns       ? "the kinetic energy of segment " + std::string(model.info().segments[i].name)
                           : i < 2 * ns ? "the potential energy of segment " + std::string(model.info().segments[i - ns].name)
                           : i == 2 * ns ? std::string("the kinetic energy")
                           : i == 2 * ns + 1 ? std::string("the potential energy")
                                             : std::string("the total energy");
  throw_non_finite(model, data, what, data.energy[i], t);
}

void check_finite_outputs(const Model& model, const Data& data, double t) {
  const int i = first_non_finite(data.outputs);
  if (i >= 0) throw_non_finite(model, data, "the output " + std::string(model.info().outputs[i].name), data.outputs[i], t);
}

void solve_positions(const Model& model, Data& data, const NewtonOptions& options) {
  check_data(model, data);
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
    // Pivot ratio of the LU factors: a cheap, allocation-free singularity test.
    const double rcond = factor_dependent_jacobian(model, data);
    if (!(rcond > 1e-13)) throw_singular_dependent(model, data, rcond);
    solve_dependent(model, data, data.constraints, data.newton_step);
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

// The walk of continue_positions from t = 0 to 1 along a path:
// close_at(t) closes the loops at t or throws Error. t = done / den, exact
// fractions (equal steps of 1 / n, halved by doubling den), so an unbroken
// walk visits t = s / n exactly. On failure data.q is restored to the last
// closed configuration.
template <class CloseAt>
ContinuationResult walk(Data& data, long long n, const ContinuationOptions& options, CloseAt close_at) {
  ContinuationResult result;
  Eigen::VectorXd good = data.q;
  long long den = n, done = 0, stride = 1;
  while (done < den) {
    const long long next = std::min(den, done + stride);
    try {
      close_at(static_cast<double>(next) / static_cast<double>(den));
      done = next;
      good = data.q;
      ++result.steps;
      if (options.grow) stride = std::min(2 * stride, den / n);
    } catch (const Error& e) {
      data.q = good;
      result.error = e.what();
      if (++result.failures > options.max_failures) return result;
      den *= 2, done *= 2;
    }
  }
  result.closed = true;
  result.error.clear();
  return result;
}

}  // namespace

ContinuationResult continue_positions(const Model& model, Data& data, const double* q_independent,
                                      const ContinuationOptions& options) {
  const ModelInfo& info = model.info();
  const int ni = info.num_independent;
  Eigen::VectorXd start(ni);
  double span = 0.0;
  for (int k = 0; k < ni; ++k) {
    start[k] = data.q[info.independent_index[k]];
    span = std::max(span, std::abs(q_independent[k] - start[k]));
  }
  const long long n =
      std::isfinite(options.max_step) ? std::max(1LL, static_cast<long long>(std::ceil(span / options.max_step))) : 1;
  return walk(data, n, options, [&](double t) {
    for (int k = 0; k < ni; ++k) data.q[info.independent_index[k]] = start[k] + t * (q_independent[k] - start[k]);
    solve_positions(model, data, options.newton);
  });
}

void assemble(const Model& model, Data& data, const double* q_independent, const NewtonOptions& options) {
  check_data(model, data);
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
    const long long steps = std::max(1LL, static_cast<long long>(std::ceil(parameter_span / 0.02)));
    const ContinuationResult walked = walk(data, steps, {.max_failures = 0}, [&](double t) {
      if (t < 1)
        solve_positions(model.with_parameter_values(defaults + t * (model.parameters() - defaults)), data, options);
      else
        solve_positions(model, data, options);
    });
    if (!walked.closed) throw Error(walked.error);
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
  std::vector<double> group_target(ni);
  for (size_t wrap = 0; wrap < targets.size(); ++wrap) {
    for (const auto& path : paths) {
      try {
        reference();
        for (const auto& group : path) {
          // The coordinates in `group` move to their targets, the others stay.
          for (int k = 0; k < ni; ++k) group_target[k] = data.q[info.independent_index[k]];
          for (int k : group) group_target[k] = targets[wrap][k];
          const ContinuationResult walked =
              continue_positions(model, data, group_target.data(), {.max_step = 0.1, .max_failures = 0, .newton = options});
          if (!walked.closed) throw Error(walked.error);
        }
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

void assemble(const Model& model, Data& data, std::span<const double> q_independent, const NewtonOptions& options) {
  if (q_independent.size() != static_cast<size_t>(model.num_independent()))
    throw Error(std::string(model.name()) + ": assemble needs " + std::to_string(model.num_independent()) +
                " independent coordinates, got " + std::to_string(q_independent.size()));
  assemble(model, data, q_independent.data(), options);
}

void solve_velocities(const Model& model, Data& data) {
  check_data(model, data);
  const ModelInfo& info = model.info();
  if (info.num_dependent == 0) return;
  if (!info.velocity_map) {
    // No reduced kernels: J_dep qd_dep = -J_ind qd_ind.
    info.constraint_jacobian(model.args(data.q.data()), data.constraint_jacobian.data());
    const double rcond = factor_dependent_jacobian(model, data);
    if (!(rcond > 1e-13)) throw_singular_dependent(model, data, rcond);
    data.dependent_rhs.setZero();
    for (int k = 0; k < info.num_independent; ++k)
      data.dependent_rhs -= data.constraint_jacobian.col(info.independent_index[k]) * data.qd[info.independent_index[k]];
    solve_dependent(model, data, data.dependent_rhs, data.newton_step);
    for (int r = 0; r < info.num_dependent; ++r) data.qd[info.dependent_index[r]] = data.newton_step[r];
    return;
  }
  info.velocity_map(model.args(data.q.data()), data.velocity_map.data());
  for (int r = 0; r < info.num_dependent; ++r) {
    double v = 0.0;
    for (int k = 0; k < info.num_independent; ++k) v += data.velocity_map(r, k) * data.qd[info.independent_index[k]];
    data.qd[info.dependent_index[r]] = v;
  }
}

void forward_dynamics(const Model& model, Data& data) {
  check_data(model, data);
  if (!model.info().reduced_dynamics) {
    augmented_forward_dynamics(model, data);
  } else {
    evaluate_reduced_dynamics(model, data);
    solve_accelerations(model, data);
  }
  check_finite_dynamics(model, data);
}

void evaluate_reduced_dynamics(const Model& model, Data& data) {
  check_data(model, data);
  const ModelInfo& info = model.info();
  const int nd = info.num_dependent, nu = info.num_inputs;
  if (!info.reduced_dynamics)
    throw Error(std::string(info.name) + ": no reduced kernels (its loops are too large for the symbolic reduction): "
                "use forward_dynamics, which solves the augmented system");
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
  check_data(model, data);
  const ModelInfo& info = model.info();
  data.rhs = data.reduced_forcing;
  data.rhs.noalias() += data.reduced_input_matrix * data.u;
  if (use_sparse(data, info.num_independent, kSparseMassFrom)) {
    SparseWorkspace::System& sys = mass_system(model, data);
    gather(sys, data.reduced_mass_matrix.data(), info.num_independent * info.num_independent, nullptr);
    if (!data.sparse.mass_llt.analyzed()) data.sparse.mass_llt.analyze(sys.pattern);
    if (!data.sparse.mass_llt.factorize(sys.values.data()) || !data.reduced_mass_matrix.allFinite())
      throw_not_positive_definite(model, data);
    data.sparse.mass_llt.solve(data.rhs.data(), data.qdd_independent.data());
  } else {
    data.reduced_llt.compute(data.reduced_mass_matrix);
    if (data.reduced_llt.info() != Eigen::Success || !data.reduced_mass_matrix.allFinite())
      throw_not_positive_definite(model, data);
    data.qdd_independent = data.reduced_llt.solve(data.rhs);
  }
  for (int k = 0; k < info.num_independent; ++k) data.qdd[info.independent_index[k]] = data.qdd_independent[k];
  for (int r = 0; r < info.num_dependent; ++r) {
    double a = data.acceleration_bias[r];
    for (int k = 0; k < info.num_independent; ++k) a += data.velocity_map(r, k) * data.qdd_independent[k];
    data.qdd[info.dependent_index[r]] = a;
  }
}

void compute_g_matrix(const Model& model, Data& data) {
  check_data(model, data);
  const ModelInfo& info = model.info();
  if (!info.reduced_mass_matrix) reduce_numerically(model, data);
  if (!info.reduced_mass_matrix || use_sparse(data, info.num_independent, kSparseMassFrom)) {
    // forward_dynamics did not leave dense factors of M_r.
    data.reduced_llt.compute(data.reduced_mass_matrix);
    if (data.reduced_llt.info() != Eigen::Success) throw_not_positive_definite(model, data);
  }
  data.g_matrix = data.reduced_llt.solve(data.reduced_input_matrix);
  data.drift = data.reduced_llt.solve(data.reduced_forcing);
}

void compute_full_dynamics(const Model& model, Data& data) {
  check_data(model, data);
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
  check_data(model, data);
  model.info().energy(model.args(data.q.data(), data.qd.data()), data.energy.data());
  check_finite_energy(model, data);
}

void compute_outputs(const Model& model, Data& data) {
  check_data(model, data);
  model.info().output_values(model.args(data.q.data(), data.qd.data(), data.qdd.data(), data.u.data()),
                       data.outputs.data());
  check_finite_outputs(model, data);
}

void reduce_numerically(const Model& model, Data& data) {
  check_data(model, data);
  const ModelInfo& info = model.info();
  const int nq = info.num_coordinates, ni = info.num_independent, nd = info.num_dependent;
  compute_full_dynamics(model, data);
  // N = [I; A] in coordinate order (A = -J_dep^-1 J_ind), M N and F - M b (b =
  // J_dep^-1 gamma in full coordinates).
  auto reduce = [&](auto& basis, auto& mass_basis, auto& forcing) {
    basis.setZero();
    forcing = data.forcing;
    for (int k = 0; k < ni; ++k) basis(info.independent_index[k], k) = 1.0;
    if (nd > 0) {
      const double rcond = factor_dependent_jacobian(model, data);
      if (!(rcond > 1e-13)) throw_singular_dependent(model, data, rcond);
      for (int k = 0; k < ni; ++k) {
        data.dependent_rhs = -data.constraint_jacobian.col(info.independent_index[k]);
        solve_dependent(model, data, data.dependent_rhs, data.newton_step);
        data.velocity_map.col(k) = data.newton_step;
      }
      solve_dependent(model, data, data.constraint_bias, data.acceleration_bias);
      for (int r = 0; r < nd; ++r) {
        basis.row(info.dependent_index[r]) = data.velocity_map.row(r);
        forcing.noalias() -= data.mass_matrix.col(info.dependent_index[r]) * data.acceleration_bias[r];
      }
    }
    mass_basis.noalias() = data.mass_matrix * basis;
    data.reduced_mass_matrix.noalias() = basis.transpose() * mass_basis;
    data.reduced_forcing.noalias() = basis.transpose() * forcing;
    data.reduced_input_matrix.noalias() = basis.transpose() * data.input_matrix;
  };
  // Without allocating where the augmented system's workspaces, (nq + nd)^2
  // and nq + nd (sized for models without reduced kernels; they hold nothing
  // between calls, augmented_lu keeps its own copy), are large enough: every
  // shipped or made model without reduced kernels (nq <= 4.2 nd).
  if (data.augmented.size() >= 2 * nq * ni && data.augmented_rhs.size() >= nq) {
    Eigen::Map<Eigen::MatrixXd> basis(data.augmented.data(), nq, ni), mass_basis(data.augmented.data() + nq * ni, nq, ni);
    Eigen::Map<Eigen::VectorXd> forcing(data.augmented_rhs.data(), nq);
    reduce(basis, mass_basis, forcing);
  } else {
    Eigen::MatrixXd basis(nq, ni), mass_basis(nq, ni);
    Eigen::VectorXd forcing(nq);
    reduce(basis, mass_basis, forcing);
  }
}

int constraint_rank(const Model& model, Data& data) {
  check_data(model, data);
  if (model.num_dependent() == 0) return 0;
  model.info().constraint_jacobian(model.args(data.q.data()), data.constraint_jacobian.data());
  return sparse_rank(data.constraint_jacobian);
}

double constraint_residual(const Model& model, Data& data) {
  check_data(model, data);
  return evaluate_constraints(model, data);
}

void assemble_state(const Model& model, Data& data, std::span<const double> q_independent,
                    std::span<const double> qd_independent) {
  if (qd_independent.size() != static_cast<size_t>(model.num_independent()))
    throw Error(std::string(model.name()) + ": " + std::to_string(qd_independent.size()) + " independent rates given, " +
                std::to_string(model.num_independent()) + " expected");
  try {
    assemble(model, data, q_independent);
  } catch (const Error& e) {
    const std::string changed = model.changed_parameters();
    throw Error(std::string(e.what()) + (changed.empty() ? "" : " (parameters changed: " + changed + ")"));
  }
  for (int k = 0; k < model.num_independent(); ++k) data.qd[model.info().independent_index[k]] = qd_independent[k];
  solve_velocities(model, data);
}

}  // namespace biodyn
