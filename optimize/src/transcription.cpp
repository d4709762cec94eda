#include "transcription.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "biodyn/constraint_forces.hpp"
#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/finite.hpp"

namespace biodyn::detail {

void SparseAssembly::finish_structure() {
  std::map<std::pair<int, int>, int> unique;
  slot_.resize(rows_.size());
  unique_rows_.clear();
  unique_cols_.clear();
  for (size_t k = 0; k < rows_.size(); ++k) {
    auto [it, inserted] = unique.emplace(std::make_pair(rows_[k], cols_[k]), static_cast<int>(unique_rows_.size()));
    if (inserted) {
      unique_rows_.push_back(rows_[k]);
      unique_cols_.push_back(cols_[k]);
    }
    slot_[k] = it->second;
  }
  values_.assign(unique_rows_.size(), 0.0);
  structure_ = false;
}

Transcription::Transcription(const Model& model, const OptimalControlProblem& problem)
    : model_(model), problem_(problem), info_(model.info()), muscles_(model) {
  validate(model, problem);
  if (!info_.implicit_residual)
    throw Error(std::string("model ") + info_.name +
                " was generated without the optimal-control kernels (regenerate it with biodyn-gen --optimal-control yes)");
  nq_ = info_.num_coordinates;
  ni_ = info_.num_independent;
  nd_ = info_.num_dependent;
  nu_ = info_.num_inputs;
  ny_ = info_.num_outputs;
  b0_ = nq_ + 2 * ni_ + nu_;
  nb_ = muscles_.block_size();
  nz_ = b0_ + nb_;
  muscle_of_input_.assign(nu_, -1);
  for (int m = 0; m < muscles_.num_muscles(); ++m) muscle_of_input_[muscles_.input(m)] = m;
  b_ = Eigen::VectorXd::Zero(std::max(nb_, 1));
  const bool simpson = problem_.transcription == OptimalControlProblem::Transcription::kHermiteSimpson;
  points_ = simpson ? 2 * problem_.intervals + 1 : problem_.intervals + 1;
  num_variables_ = points_ * nz_ + (problem_.free_duration ? 1 : 0);
  q_ = Eigen::VectorXd::Zero(nq_);
  qd_ = Eigen::VectorXd::Zero(nq_);
  qdd_ = Eigen::VectorXd::Zero(nq_);
  u_ = Eigen::VectorXd::Zero(nu_);
  outputs_.resize(std::max(ny_, 1));
  jacobian_values_.resize(std::max({info_.residual_jacobian_nnz, info_.output_jacobian_nnz, 1}));
  hessian_values_.resize(std::max({info_.lagrangian_hessian_nnz, info_.output_hessian_nnz, 1}));
  output_weights_ = Eigen::VectorXd::Zero(std::max(ny_, 1));
  multipliers_ = Eigen::VectorXd::Zero(ni_ + nd_);
  phi_jacobian_.resize(std::max(nd_, 1), nq_);
  work_.resize(std::max(ni_ + nd_, 1));
  if (problem_.effort_weights.size() == 0) problem_.effort_weights = Eigen::VectorXd::Zero(nu_);
  // A guess over time (a simulation, an earlier solution) brings its duration.
  if (problem_.free_duration && !problem_.guess.phase && !problem_.guess.times.empty())
    problem_.duration = std::clamp(problem_.guess.times.back(), problem_.duration_bounds.lower,
                                   problem_.duration_bounds.upper);

  build_defects();
  residual_row0_ = 0;
  defect_row0_ = points_ * (ni_ + nd_);
  periodic_row0_ = defect_row0_ + static_cast<int>(defects_.size() - problem_.periodic.size());
  path_row0_ = defect_row0_ + static_cast<int>(defects_.size());
  muscle_row0_ = path_row0_ + points_ * static_cast<int>(problem_.path.size());
  num_constraints_ = muscle_row0_ + points_ * muscles_.rows();

  // Typical sizes for scaling, from the guess and the finite bounds.
  const std::vector<double> x0 = initial_guess();
  typical_ = Eigen::VectorXd::Ones(nz_);
  for (int p = 0; p < points_; ++p)
    for (int k = 0; k < nz_; ++k) typical_[k] = std::max(typical_[k], std::abs(x0[z_index(p, k)]));
  for (int k = 0; k < nu_ && !problem_.input_bounds.empty(); ++k) {
    const Bounds& b = problem_.input_bounds[k];
    for (double v : {b.lower, b.upper})
      if (std::isfinite(v)) typical_[input_column(k)] = std::max(typical_[input_column(k)], std::abs(v));
  }
  jacobian(x0.data(), true);
  multipliers_.setZero();
  std::vector<double> lambda(num_constraints_, 0.0);
  hessian(x0.data(), 1.0, lambda.data(), true);
}

void Transcription::build_defects() {
  const int n = problem_.intervals;
  const bool simpson = problem_.transcription == OptimalControlProblem::Transcription::kHermiteSimpson;
  auto q = [&](int p, int i) { return z_index(p, info_.independent_index[i]); };
  auto v = [&](int p, int i) { return z_index(p, nq_ + i); };
  auto a = [&](int p, int i) { return z_index(p, nq_ + ni_ + i); };
  defects_.clear();
  for (int k = 0; k < n; ++k) {
    for (int level = 0; level < 2; ++level) {  // (q, qd) then (qd, a)
      auto x = [&](int p, int i) { return level == 0 ? q(p, i) : v(p, i); };
      auto dx = [&](int p, int i) { return level == 0 ? v(p, i) : a(p, i); };
      for (int i = 0; i < ni_; ++i) {
        if (!simpson) {
          const int p0 = k, p1 = k + 1;
          defects_.push_back({{{x(p1, i), 1}, {x(p0, i), -1}}, {{dx(p0, i), -0.5}, {dx(p1, i), -0.5}}, 0});
          continue;
        }
        const int p0 = 2 * k, pm = 2 * k + 1, p1 = 2 * k + 2;
        // Hermite interpolation at the midpoint, then Simpson's rule.
        defects_.push_back(
            {{{x(pm, i), 1}, {x(p0, i), -0.5}, {x(p1, i), -0.5}}, {{dx(p0, i), -0.125}, {dx(p1, i), 0.125}}, 0});
        defects_.push_back({{{x(p1, i), 1}, {x(p0, i), -1}},
                            {{dx(p0, i), -1.0 / 6}, {dx(pm, i), -4.0 / 6}, {dx(p1, i), -1.0 / 6}},
                            0});
      }
    }
  }
  // Muscles: (activation, its rate) and (length, its rate), as (q, qd).
  for (int k = 0; k < n; ++k)
    for (int m = 0; m < muscles_.num_muscles(); ++m)
      for (auto [xv, dv] : {std::pair{MuscleCollocation::kActivation, MuscleCollocation::kActivationRate},
                            std::pair{MuscleCollocation::kLength, MuscleCollocation::kLengthRate}}) {
        const int x = b0_ + MuscleCollocation::index(m, xv), dx = b0_ + MuscleCollocation::index(m, dv);
        if (!simpson) {
          defects_.push_back({{{z_index(k + 1, x), 1}, {z_index(k, x), -1}}, {{z_index(k, dx), -0.5}, {z_index(k + 1, dx), -0.5}}, 0});
          continue;
        }
        const int p0 = 2 * k, pm = 2 * k + 1, p1 = 2 * k + 2;
        defects_.push_back({{{z_index(pm, x), 1}, {z_index(p0, x), -0.5}, {z_index(p1, x), -0.5}},
                            {{z_index(p0, dx), -0.125}, {z_index(p1, dx), 0.125}},
                            0});
        defects_.push_back({{{z_index(p1, x), 1}, {z_index(p0, x), -1}},
                            {{z_index(p0, dx), -1.0 / 6}, {z_index(pm, dx), -4.0 / 6}, {z_index(p1, dx), -1.0 / 6}},
                            0});
      }
  // A periodic problem has periodic activations (the lengths follow the
  // coordinates): act(T) = act(0).
  if (!problem_.periodic.empty())
    for (int m = 0; m < muscles_.num_muscles(); ++m) {
      const int x = b0_ + MuscleCollocation::index(m, MuscleCollocation::kActivation);
      defects_.push_back({{{z_index(points_ - 1, x), 1}, {z_index(0, x), -1}}, {}, 0});
    }
  for (const auto& c : problem_.periodic) {
    int k = 0;
    switch (c.variable.kind) {
      case PointVariable::Kind::kCoordinate: k = c.variable.index; break;
      case PointVariable::Kind::kRate: k = nq_ + model_.independent_position(info_.coordinates[c.variable.index].name); break;
      case PointVariable::Kind::kInput: k = input_column(c.variable.index); break;
    }
    defects_.push_back({{{z_index(points_ - 1, k), 1}, {z_index(0, k), -1}}, {}, -c.offset});
  }
}

double Transcription::quadrature(int point) const {
  const int n = problem_.intervals;
  if (problem_.transcription == OptimalControlProblem::Transcription::kTrapezoidal)
    return (point == 0 || point == points_ - 1) ? 0.5 / n : 1.0 / n;
  if (point % 2 == 1) return 4.0 / (6 * n);
  return (point == 0 || point == points_ - 1) ? 1.0 / (6 * n) : 2.0 / (6 * n);
}

void Transcription::load(const double* x, int point) {
  const double* z = x + z_index(point, 0);
  for (int k = 0; k < nq_; ++k) q_[k] = z[k];
  for (int i = 0; i < ni_; ++i) {
    qd_[info_.independent_index[i]] = z[nq_ + i];
    qdd_[info_.independent_index[i]] = z[nq_ + ni_ + i];
  }
  for (int k = 0; k < nu_; ++k) u_[k] = z[nq_ + 2 * ni_ + k];
  for (int k = 0; k < nb_; ++k) b_[k] = z[b0_ + k];
}

KernelArgs Transcription::args(const double* lambda) const {
  KernelArgs a = model_.args(q_.data(), qd_.data(), qdd_.data(), u_.data());
  a.lambda = lambda;
  return a;
}

double Transcription::integrand(int point, double duration, Eigen::VectorXd* gradient, Eigen::MatrixXd* hessian) {
  const int u0 = nq_ + 2 * ni_;
  double value = 0;
  if (gradient) gradient->setZero(nz_);
  if (hessian) hessian->setZero(nz_, nz_);
  for (int k = 0; k < nu_; ++k) {
    const double w = problem_.effort_weights[k];
    value += w * u_[k] * u_[k];
    if (gradient) (*gradient)[u0 + k] += 2 * w * u_[k];
    if (hessian) (*hessian)(u0 + k, u0 + k) += 2 * w;
  }
  if (!problem_.tracking.empty()) {
    info_.reduced_outputs(args(), outputs_.data());
    if (gradient || hessian) info_.output_jacobian(args(), jacobian_values_.data());
    const double s = phase(point);
    for (const auto& t : problem_.tracking) {
      const double e = outputs_[t.output] - t.reference.at(t.reference.phase ? s : s * duration);
      value += t.weight * e * e;
      if (!gradient && !hessian) continue;
      Eigen::VectorXd dy = Eigen::VectorXd::Zero(nz_);
      for (int k = 0; k < info_.output_jacobian_nnz; ++k)
        if (info_.output_jacobian_rows[k] == t.output) dy[info_.output_jacobian_cols[k]] += jacobian_values_[k];
      if (gradient) *gradient += 2 * t.weight * e * dy;
      // Gauss-Newton part here; the curvature of y comes from output_hessian.
      if (hessian) *hessian += 2 * t.weight * dy * dy.transpose();
    }
  }
  if (problem_.activation_weight > 0) {
    // Effort on activations: integral of w sum_m act_m^p.
    const double w = problem_.activation_weight, e = problem_.activation_exponent;
    for (int m = 0; m < muscles_.num_muscles(); ++m) {
      const int k = MuscleCollocation::index(m, MuscleCollocation::kActivation);
      const double act = b_[k];
      value += w * std::pow(act, e);
      if (gradient) (*gradient)[b0_ + k] += w * e * std::pow(act, e - 1);
      if (hessian) (*hessian)(b0_ + k, b0_ + k) += w * e * (e - 1) * std::pow(act, e - 2);
    }
  }
  if (!problem_.user_terms.empty()) {
    Eigen::VectorXd z(nz_);
    for (int k = 0; k < nq_; ++k) z[k] = q_[k];
    for (int i = 0; i < ni_; ++i) {
      z[nq_ + i] = qd_[info_.independent_index[i]];
      z[nq_ + ni_ + i] = qdd_[info_.independent_index[i]];
    }
    for (int k = 0; k < nu_; ++k) z[u0 + k] = u_[k];
    for (const auto& term : problem_.user_terms) {
      Eigen::VectorXd g = Eigen::VectorXd::Zero(nz_);
      Eigen::MatrixXd h = Eigen::MatrixXd::Zero(nz_, nz_);
      value += term.weight * term.integrand(phase(point), z.data(), gradient ? g.data() : nullptr,
                                            hessian ? h.data() : nullptr);
      if (gradient) *gradient += term.weight * g;
      if (hessian) *hessian += term.weight * h;
    }
  }
  return value;
}

double Transcription::objective(const double* x) {
  const double duration = this->duration(x);
  double sum = 0;
  for (int p = 0; p < points_; ++p) {
    load(x, p);
    sum += quadrature(p) * integrand(p, duration, nullptr, nullptr);
  }
  return problem_.final_time_weight * duration + duration * sum;
}

void Transcription::objective_gradient(const double* x, double* gradient) {
  const double duration = this->duration(x);
  std::fill(gradient, gradient + num_variables_, 0.0);
  double sum = 0;
  Eigen::VectorXd g;
  for (int p = 0; p < points_; ++p) {
    load(x, p);
    const double w = quadrature(p);
    sum += w * integrand(p, duration, &g, nullptr);
    for (int k = 0; k < nz_; ++k) gradient[z_index(p, k)] = duration * w * g[k];
  }
  if (problem_.free_duration) gradient[num_variables_ - 1] = problem_.final_time_weight + sum;
}

void Transcription::constraints(const double* x, double* g) {
  const double h = duration(x) / problem_.intervals;
  for (int p = 0; p < points_; ++p) {
    load(x, p);
    double* row = g + residual_row0_ + p * (ni_ + nd_);
    info_.implicit_residual(args(), row);
    if (nd_ > 0) info_.constraints(args(), row + ni_);
  }
  for (size_t r = 0; r < defects_.size(); ++r) {
    const Linear& d = defects_[r];
    double fixed = d.constant, scaled = 0;
    for (const auto& [j, c] : d.fixed) fixed += c * x[j];
    for (const auto& [j, c] : d.scaled) scaled += c * x[j];
    g[defect_row0_ + r] = fixed + h * scaled;
  }
  if (!problem_.path.empty()) {
    for (int p = 0; p < points_; ++p) {
      load(x, p);
      info_.reduced_outputs(args(), outputs_.data());
      for (size_t c = 0; c < problem_.path.size(); ++c)
        g[path_row0_ + p * problem_.path.size() + c] = outputs_[problem_.path[c].output];
    }
  }
  for (int p = 0; p < points_ && nb_ > 0; ++p) {
    load(x, p);
    muscles_.constraints(q_.data(), b_.data(), u_.data(), g + muscle_row0_ + p * muscles_.rows());
  }
}

SparseAssembly& Transcription::jacobian(const double* x, bool structure) {
  const double duration = this->duration(x), h = duration / problem_.intervals;
  const int t_col = num_variables_ - 1;
  jacobian_.begin(structure);
  for (int p = 0; p < points_; ++p) {
    load(x, p);
    const int row0 = residual_row0_ + p * (ni_ + nd_);
    info_.residual_jacobian(args(), jacobian_values_.data());
    for (int k = 0; k < info_.residual_jacobian_nnz; ++k)
      jacobian_.add(row0 + info_.residual_jacobian_rows[k], z_index(p, info_.residual_jacobian_cols[k]),
                    jacobian_values_[k]);
    if (nd_ > 0) {
      info_.constraint_jacobian(args(), phi_jacobian_.data());
      for (int c = 0; c < nq_; ++c)
        for (int j = 0; j < nd_; ++j) jacobian_.add(row0 + ni_ + j, z_index(p, c), phi_jacobian_(j, c));
    }
  }
  for (size_t r = 0; r < defects_.size(); ++r) {
    const Linear& d = defects_[r];
    const int row = defect_row0_ + static_cast<int>(r);
    double scaled = 0;
    for (const auto& [j, c] : d.fixed) jacobian_.add(row, j, c);
    for (const auto& [j, c] : d.scaled) {
      jacobian_.add(row, j, h * c);
      scaled += c * x[j];
    }
    if (problem_.free_duration && !d.scaled.empty()) jacobian_.add(row, t_col, scaled / problem_.intervals);
  }
  if (!problem_.path.empty()) {
    for (int p = 0; p < points_; ++p) {
      load(x, p);
      info_.output_jacobian(args(), jacobian_values_.data());
      for (size_t c = 0; c < problem_.path.size(); ++c) {
        const int row = path_row0_ + p * static_cast<int>(problem_.path.size()) + static_cast<int>(c);
        for (int k = 0; k < info_.output_jacobian_nnz; ++k)
          if (info_.output_jacobian_rows[k] == problem_.path[c].output)
            jacobian_.add(row, z_index(p, info_.output_jacobian_cols[k]), jacobian_values_[k]);
      }
    }
  }
  for (int p = 0; p < points_ && nb_ > 0; ++p) {
    load(x, p);
    const int row0 = muscle_row0_ + p * muscles_.rows();
    muscles_.jacobian(q_.data(), b_.data(), nq_ + 2 * ni_, b0_,
                      [&](int r, int c, double v) { jacobian_.add(row0 + r, z_index(p, c), v); });
  }
  if (structure) jacobian_.finish_structure();
  return jacobian_;
}

SparseAssembly& Transcription::hessian(const double* x, double sigma, const double* lambda, bool structure) {
  const double duration = this->duration(x);
  const int t_col = num_variables_ - 1;
  const bool objective_curvature = problem_.effort_weights.cwiseAbs().sum() > 0 || !problem_.tracking.empty() ||
                                   !problem_.user_terms.empty() || problem_.activation_weight > 0;
  const bool output_curvature = ny_ > 0 && (!problem_.path.empty() || !problem_.tracking.empty());
  hessian_.begin(structure);
  auto add = [&](int a, int b, double v) { hessian_.add(std::max(a, b), std::min(a, b), v); };
  Eigen::VectorXd g;
  Eigen::MatrixXd hl;
  for (int p = 0; p < points_; ++p) {
    load(x, p);
    const double* m = lambda + residual_row0_ + p * (ni_ + nd_);
    info_.lagrangian_hessian(args(m), hessian_values_.data());
    for (int k = 0; k < info_.lagrangian_hessian_nnz; ++k)
      add(z_index(p, info_.lagrangian_hessian_rows[k]), z_index(p, info_.lagrangian_hessian_cols[k]),
          hessian_values_[k]);
    const double w = quadrature(p);
    if (objective_curvature) integrand(p, duration, &g, &hl);  // also leaves the outputs in outputs_
    if (output_curvature) {
      output_weights_.setZero();
      for (size_t c = 0; c < problem_.path.size(); ++c)
        output_weights_[problem_.path[c].output] += lambda[path_row0_ + p * problem_.path.size() + c];
      for (const auto& t : problem_.tracking) {
        const double s = phase(p);
        const double e = outputs_[t.output] - t.reference.at(t.reference.phase ? s : s * duration);
        output_weights_[t.output] += sigma * duration * w * 2 * t.weight * e;
      }
      info_.output_hessian(args(output_weights_.data()), hessian_values_.data());
      for (int k = 0; k < info_.output_hessian_nnz; ++k)
        add(z_index(p, info_.output_hessian_rows[k]), z_index(p, info_.output_hessian_cols[k]), hessian_values_[k]);
    }
    if (nb_ > 0)
      muscles_.hessian(q_.data(), b_.data(), lambda + muscle_row0_ + p * muscles_.rows(), b0_,
                       [&](int r, int c, double v) { add(z_index(p, r), z_index(p, c), v); });
    if (objective_curvature) {
      // The whole lower triangle of the point block without the muscles:
      // small (<= ~20), and its pattern must not depend on the values.
      for (int c = 0; c < b0_; ++c)
        for (int r = c; r < b0_; ++r) add(z_index(p, r), z_index(p, c), sigma * duration * w * hl(r, c));
      // The muscle block enters the objective through the activations alone.
      for (int m = 0; m < muscles_.num_muscles(); ++m) {
        const int k = b0_ + MuscleCollocation::index(m, MuscleCollocation::kActivation);
        add(z_index(p, k), z_index(p, k), sigma * duration * w * hl(k, k));
      }
      if (problem_.free_duration)
        for (int k = 0; k < nz_; ++k) add(t_col, z_index(p, k), sigma * w * g[k]);
    }
  }
  if (problem_.free_duration) {
    for (size_t r = 0; r < defects_.size(); ++r)
      for (const auto& [j, c] : defects_[r].scaled)
        add(t_col, j, lambda[defect_row0_ + r] * c / problem_.intervals);
  }
  if (structure) hessian_.finish_structure();
  return hessian_;
}

void Transcription::scaling(const double* x, double* x_scaling, double* g_scaling) {
  for (int p = 0; p < points_; ++p)
    for (int k = 0; k < nz_; ++k) x_scaling[z_index(p, k)] = 1.0 / typical_[k];
  if (problem_.free_duration) x_scaling[num_variables_ - 1] = 1.0 / std::max(1.0, problem_.duration);
  std::vector<double> largest(num_constraints_, 0.0);
  const SparseAssembly& j = jacobian(x, false);
  for (int k = 0; k < j.nonzeros(); ++k) {
    const int r = j.rows()[k];
    largest[r] = std::max(largest[r], std::abs(j.values()[k]) / x_scaling[j.cols()[k]]);
  }
  for (int r = 0; r < num_constraints_; ++r) g_scaling[r] = 1.0 / std::max(1.0, largest[r]);
}

void Transcription::bounds(double* xl, double* xu, double* gl, double* gu) const {
  for (int p = 0; p < points_; ++p) {
    for (int k = 0; k < nz_; ++k) xl[z_index(p, k)] = -kInfinity, xu[z_index(p, k)] = kInfinity;
    auto set = [&](int k, const Bounds& b) { xl[z_index(p, k)] = b.lower, xu[z_index(p, k)] = b.upper; };
    for (int k = 0; k < nq_ && !problem_.coordinate_bounds.empty(); ++k) set(k, problem_.coordinate_bounds[k]);
    for (int i = 0; i < ni_ && !problem_.rate_bounds.empty(); ++i)
      set(nq_ + i, problem_.rate_bounds[info_.independent_index[i]]);
    for (int k = 0; k < nu_ && !problem_.input_bounds.empty(); ++k) set(input_column(k), problem_.input_bounds[k]);
    for (int m = 0; m < muscles_.num_muscles(); ++m) {  // excitations and activations within [0, 1]
      for (auto v : {MuscleCollocation::kExcitation, MuscleCollocation::kActivation}) {
        const int k = z_index(p, b0_ + MuscleCollocation::index(m, v));
        xl[k] = std::max(xl[k], 0.0), xu[k] = std::min(xu[k], 1.0);
      }
    }
  }
  auto fix = [&](int p, const OptimalControlProblem::Condition& c) {
    int k = c.variable.index;
    if (c.variable.kind == PointVariable::Kind::kRate)
      k = nq_ + model_.independent_position(info_.coordinates[c.variable.index].name);
    if (c.variable.kind == PointVariable::Kind::kInput) k = input_column(k);
    xl[z_index(p, k)] = xu[z_index(p, k)] = c.value;
  };
  for (const auto& c : problem_.initial) fix(0, c);
  for (const auto& c : problem_.final) fix(points_ - 1, c);
  if (problem_.free_duration) {
    xl[num_variables_ - 1] = problem_.duration_bounds.lower;
    xu[num_variables_ - 1] = problem_.duration_bounds.upper;
  }
  for (int r = 0; r < path_row0_; ++r) gl[r] = gu[r] = 0;
  for (int p = 0; p < points_; ++p)
    for (size_t c = 0; c < problem_.path.size(); ++c) {
      gl[path_row0_ + p * problem_.path.size() + c] = problem_.path[c].bounds.lower;
      gu[path_row0_ + p * problem_.path.size() + c] = problem_.path[c].bounds.upper;
    }
  for (int r = muscle_row0_; r < num_constraints_; ++r) gl[r] = gu[r] = 0;  // the muscles' equalities
}

std::vector<double> Transcription::interpolate_guess(int point, double duration) const {
  const auto& guess = problem_.guess;
  auto column = [&](PointVariable::Kind kind, int index) {
    for (size_t c = 0; c < guess.columns.size(); ++c)
      if (guess.columns[c].kind == kind && guess.columns[c].index == index) return static_cast<int>(c);
    return -1;
  };
  auto table = [&](int c, double s) {  // s: phase
    const double t = guess.phase ? s : s * duration;
    const auto& ts = guess.times;
    if (t <= ts.front()) return guess.rows.front()[c];
    if (t >= ts.back()) return guess.rows.back()[c];
    const size_t k = std::upper_bound(ts.begin(), ts.end(), t) - ts.begin() - 1;
    const double f = (t - ts[k]) / (ts[k + 1] - ts[k]);
    return guess.rows[k][c] + f * (guess.rows[k + 1][c] - guess.rows[k][c]);
  };
  auto condition = [](const std::vector<OptimalControlProblem::Condition>& list, PointVariable::Kind kind, int index,
                      double& value) {
    for (const auto& c : list)
      if (c.variable.kind == kind && c.variable.index == index) return value = c.value, true;
    return false;
  };
  // Coordinate i at phase s: the guess table, else the straight line between
  // the initial and final values (a periodic offset gives the final one).
  auto coordinate = [&](int i, double s) {
    using K = PointVariable::Kind;
    if (const int c = column(K::kCoordinate, i); c >= 0) return table(c, s);
    double a = 0, b = 0, v0 = 0;
    const bool has_a = condition(problem_.initial, K::kCoordinate, i, a);
    // With a fixed initial rate the path bends to start at that rate (from
    // rest: constant acceleration), so the guess satisfies the first defects.
    const bool has_v0 = info_.coordinates[i].independent && condition(problem_.initial, K::kRate, i, v0);
    auto line = [&](double from, double to) {
      return has_v0 ? from + v0 * duration * s + (to - from - v0 * duration) * s * s : from + (to - from) * s;
    };
    bool has_b = condition(problem_.final, K::kCoordinate, i, b);
    for (const auto& pc : problem_.periodic)
      if (pc.variable.kind == K::kCoordinate && pc.variable.index == i && !has_b) {
        if (!has_a) a = has_b ? b - pc.offset : info_.coordinates[i].guess;
        return line(a, a + pc.offset);
      }
    if (has_a && has_b) return line(a, b);
    if (has_a) return a;
    if (has_b) return b;
    return info_.coordinates[i].guess;
  };
  const double ds = 1e-4;
  auto slope = [&](auto f, double s) {
    const double lo = std::max(0.0, s - ds), hi = std::min(1.0, s + ds);
    return (f(hi) - f(lo)) / ((hi - lo) * duration);
  };
  const double s = phase(point);
  std::vector<double> z(nz_, 0.0);
  for (int k = 0; k < nq_; ++k) z[k] = coordinate(k, s);
  for (int i = 0; i < ni_; ++i) {
    const int qi = info_.independent_index[i];
    auto rate = [&](double t) {
      if (const int c = column(PointVariable::Kind::kRate, qi); c >= 0) return table(c, t);
      return slope([&](double r) { return coordinate(qi, r); }, t);
    };
    z[nq_ + i] = rate(s);
    z[nq_ + ni_ + i] = slope(rate, s);
  }
  for (int k = 0; k < nu_; ++k) {
    const int c = column(PointVariable::Kind::kInput, k);
    double v = c >= 0 ? table(c, s) : 0.0;
    if (!problem_.input_bounds.empty())
      v = std::clamp(v, problem_.input_bounds[k].lower, problem_.input_bounds[k].upper);
    if (muscle_of_input_[k] >= 0) v = std::clamp(v, 0.0, 1.0);  // an excitation
    z[input_column(k)] = v;
  }
  return z;
}

std::vector<double> Transcription::initial_guess() const {
  std::vector<double> x(num_variables_, 0.0);
  Data data(model_);
  bool guessed_inputs = false;
  for (const auto& c : problem_.guess.columns) guessed_inputs = guessed_inputs || c.kind == PointVariable::Kind::kInput;
  for (int p = 0; p < points_; ++p) {
    const std::vector<double> z = interpolate_guess(p, problem_.duration);
    Eigen::VectorXd qi(ni_);
    for (int i = 0; i < ni_; ++i) qi[i] = z[info_.independent_index[i]];
    try {
      if (p == 0) {
        assemble(model_, data, qi.data());
      } else {
        for (int i = 0; i < ni_; ++i) data.q[info_.independent_index[i]] = qi[i];
        solve_positions(model_, data);
      }
    } catch (const Error& e) {
      throw Error("initial guess at t = " + std::to_string(phase(p) * problem_.duration) + " s: " + e.what());
    }
    std::copy(z.begin(), z.end(), x.begin() + z_index(p, 0));
    for (int k = 0; k < nq_; ++k) x[z_index(p, k)] = data.q[k];
    // Inputs the guess does not give: the least-norm ones that make the
    // residual vanish (M_r a - F_r = B_r u), within their bounds.
    if (nu_ > 0 && !guessed_inputs) {
      for (int i = 0; i < ni_; ++i) data.qd[info_.independent_index[i]] = z[nq_ + i];
      solve_velocities(model_, data);
      const KernelArgs a = model_.args(data.q.data(), data.qd.data());
      Eigen::MatrixXd mr(ni_, ni_), br(ni_, nu_);
      Eigen::VectorXd fr(ni_), acc(ni_);
      info_.reduced_mass_matrix(a, mr.data());
      info_.reduced_forcing(a, fr.data());
      info_.reduced_input_matrix(a, br.data());
      for (int i = 0; i < ni_; ++i) acc[i] = z[nq_ + ni_ + i];
      const Eigen::VectorXd u = br.completeOrthogonalDecomposition().solve(mr * acc - fr);
      for (int k = 0; k < nu_; ++k) {
        double v = u[k];
        if (!problem_.input_bounds.empty())
          v = std::clamp(v, problem_.input_bounds[k].lower, problem_.input_bounds[k].upper);
        x[z_index(p, nq_ + 2 * ni_ + k)] = v;
      }
    }
    // Muscles: lengths and their rates from the guessed motion; the
    // activations that give the tendon forces above (F is affine in the
    // activation), or the guessed excitations; excitation = activation, so
    // the activations rest.
    if (nb_ > 0) {
      for (int i = 0; i < ni_; ++i) data.qd[info_.independent_index[i]] = z[nq_ + i];
      solve_velocities(model_, data);
      Eigen::VectorXd l(muscles_.num_muscles()), ld(muscles_.num_muscles());
      muscles_.lengths(data.q.data(), l.data());
      muscles_.rates(data.q.data(), data.qd.data(), ld.data());
      for (int m = 0; m < muscles_.num_muscles(); ++m) {
        auto at = [&](MuscleCollocation::Variable v) -> double& { return x[z_index(p, b0_ + MuscleCollocation::index(m, v))]; };
        const int u = nq_ + 2 * ni_ + muscles_.input(m);
        double act = z[input_column(muscles_.input(m))];
        if (!guessed_inputs) {
          const double passive = muscles_.tendon_force(m, 0.0, l[m], ld[m]);
          const double active = muscles_.tendon_force(m, 1.0, l[m], ld[m]) - passive;
          act = active > 0 ? std::clamp((x[z_index(p, u)] - passive) / active, 0.02, 1.0) : 0.02;
        }
        at(MuscleCollocation::kExcitation) = act;
        at(MuscleCollocation::kActivation) = act;
        at(MuscleCollocation::kActivationRate) = 0;
        at(MuscleCollocation::kLength) = l[m];
        at(MuscleCollocation::kLengthRate) = ld[m];
        x[z_index(p, u)] = muscles_.tendon_force(m, act, l[m], ld[m]);
      }
    }
    // A guess Ipopt cannot start from (a huge rate makes the inputs overflow):
    // z = [q (nq), qd_ind (ni), a = qdd_ind (ni), u (nu)].
    for (int k = 0; k < nz_; ++k) {
      const double v = x[z_index(p, k)];
      if (std::isfinite(v)) continue;
      const std::string name =
          k >= b0_ ? std::string(info_.inputs[muscles_.input((k - b0_) / MuscleCollocation::kVariables)].name) +
                         " (muscle state)"
          : k < nq_ ? std::string(info_.coordinates[k].name)
          : k < nq_ + ni_ ? std::string(info_.coordinates[info_.independent_index[k - nq_]].name) + "'"
          : k < nq_ + 2 * ni_ ? std::string(info_.coordinates[info_.independent_index[k - nq_ - ni_]].name) + "''"
                              : std::string(info_.inputs[k - nq_ - 2 * ni_].name);
      throw Error("initial guess at t = " + std::to_string(phase(p) * problem_.duration) + " s: " + name +
                  " is not finite (" + non_finite_text(v) + ")");
    }
  }
  if (problem_.free_duration) x[num_variables_ - 1] = problem_.duration;
  return x;
}

OptimalControlSolution Transcription::unpack(const double* x) const {
  OptimalControlSolution s;
  s.duration = duration(x);
  s.q.resize(points_, nq_);
  s.qd.resize(points_, nq_);
  s.qdd.resize(points_, nq_);
  s.u.resize(points_, nu_);
  s.outputs.resize(points_, ny_);
  s.constraint_forces.resize(points_, nd_);
  Data forces(model_);
  s.activations.resize(points_, muscles_.num_muscles());
  s.tendon_forces.resize(points_, muscles_.num_muscles());
  Eigen::MatrixXd a_map(std::max(nd_, 1), ni_);
  Eigen::VectorXd bias(std::max(nd_, 1)), y(std::max(ny_, 1));
  auto& self = const_cast<Transcription&>(*this);  // the point buffers only
  for (int p = 0; p < points_; ++p) {
    self.load(x, p);
    s.times.push_back(phase(p) * s.duration);
    Eigen::VectorXd qd = qd_, qdd = qdd_;
    if (nd_ > 0) {
      info_.velocity_map(args(), a_map.data());
      Eigen::VectorXd vi(ni_), ai(ni_);
      for (int i = 0; i < ni_; ++i) vi[i] = qd_[info_.independent_index[i]], ai[i] = qdd_[info_.independent_index[i]];
      for (int r = 0; r < nd_; ++r) qd[info_.dependent_index[r]] = a_map.row(r).dot(vi);
      info_.acceleration_bias(model_.args(q_.data(), qd.data()), bias.data());
      for (int r = 0; r < nd_; ++r) qdd[info_.dependent_index[r]] = a_map.row(r).dot(ai) + bias[r];
    }
    s.q.row(p) = q_.transpose();
    s.qd.row(p) = qd.transpose();
    s.qdd.row(p) = qdd.transpose();
    s.u.row(p) = u_.transpose();
    for (int m = 0; m < muscles_.num_muscles(); ++m) {  // users see a muscle's excitation as its input
      s.u(p, muscles_.input(m)) = b_[MuscleCollocation::index(m, MuscleCollocation::kExcitation)];
      s.activations(p, m) = b_[MuscleCollocation::index(m, MuscleCollocation::kActivation)];
      s.tendon_forces(p, m) = u_[muscles_.input(m)];
    }
    if (ny_ > 0) {
      info_.reduced_outputs(args(), y.data());
      s.outputs.row(p) = y.head(ny_).transpose();
    }
    if (nd_ > 0) {
      forces.q = q_, forces.qd = qd, forces.qdd = qdd, forces.u = u_;
      compute_constraint_forces(model_, forces);
      s.constraint_forces.row(p) = forces.lambda.transpose();
    }
  }
  return s;
}

}  // namespace biodyn::detail
