#include "muscle_collocation.hpp"

#include <cmath>
#include <string>

#include <unsupported/Eigen/AutoDiff>

#include "biodyn/error.hpp"

namespace biodyn::detail {
namespace {

// De Groote et al. 2016's curves (supplement S1-S4) as templates, so that
// Eigen's AutoDiff can differentiate them. The same published constants as
// biodyn/muscle.hpp's double versions, which the optimize tests compare
// these with (a solved problem's tendon forces against muscle::evaluate).
template <class T>
T gaussian(const T& l, double b1, double b2, double b3, double b4) {
  using std::exp;
  const T width = b3 + b4 * l;
  return b1 * exp(-0.5 * (l - b2) * (l - b2) / (width * width));
}

template <class T>
T active_force_length(const T& l) {
  return gaussian(l, 0.815, 1.055, 0.162, 0.063) + gaussian(l, 0.433, 0.717, -0.030, 0.200) +
         gaussian(l, 0.100, 1.000, 0.354, 0.000);
}

template <class T>
T passive_force_length(const T& l) {
  using std::exp;
  return (exp(4.0 * (l - 1.0) / 0.6) - 1.0) / (std::exp(4.0) - 1.0);
}

template <class T>
T force_velocity(const T& v) {
  using std::log;
  using std::sqrt;
  const T s = -8.149 * v - 0.374;
  return -0.318 * log(s + sqrt(s * s + 1.0)) + 0.886;
}

// F_T of a rigid tendon: F_max (a f_L f_V + f_PE) cos(alpha), the fibre at
// constant thickness l_opt sin(alpha_opt) along w = l - l_slack (as
// muscle::evaluate).
template <class T>
T rigid_tendon_force(const muscle::Parameters& p, const T& act, const T& length, const T& rate) {
  using std::sqrt;
  const double h = p.optimal_fiber_length * std::sin(p.pennation_angle);
  const T w = length - p.tendon_slack_length;
  const T fiber = sqrt(w * w + h * h);
  const T cos_alpha = w / fiber;
  const T l = fiber / p.optimal_fiber_length;
  const T v = rate * cos_alpha / (p.max_contraction_velocity * p.optimal_fiber_length);
  return p.max_isometric_force * (act * active_force_length(l) * force_velocity(v) + passive_force_length(l)) *
         cos_alpha;
}

template <class T>
T activation_rate(const muscle::Parameters& p, const T& e, const T& act) {
  using std::tanh;
  const T switching = 0.5 * tanh(muscle::kActivationSmoothing * (e - act));
  const T z = 0.5 + 1.5 * act;
  return (e - act) * ((0.5 + switching) / (p.activation_time * z) + (0.5 - switching) * z / p.deactivation_time);
}

// Value, gradient and Hessian of f at x by nested forward-mode AutoDiff.
template <int N, class F>
void second_order(const double* x, F f, double& value, Eigen::Matrix<double, N, 1>& gradient,
                  Eigen::Matrix<double, N, N>& hessian) {
  using Inner = Eigen::AutoDiffScalar<Eigen::Matrix<double, N, 1>>;
  using Outer = Eigen::AutoDiffScalar<Eigen::Matrix<Inner, N, 1>>;
  Outer v[N];
  for (int i = 0; i < N; ++i) {
    Eigen::Matrix<Inner, N, 1> d;
    for (int j = 0; j < N; ++j) d(j) = Inner(i == j ? 1.0 : 0.0, Eigen::Matrix<double, N, 1>::Zero());
    v[i] = Outer(Inner(x[i], Eigen::Matrix<double, N, 1>::Unit(i)), d);
  }
  const Outer r = f(v);
  value = r.value().value();
  gradient = r.value().derivatives();
  for (int j = 0; j < N; ++j) hessian.row(j) = r.derivatives()(j).derivatives().transpose();
  hessian = 0.5 * (hessian + hessian.transpose()).eval();
}

}  // namespace

MuscleCollocation::MuscleCollocation(const Model& model) : model_(model), nq_(model.info().num_coordinates) {
  const ModelInfo& info = model.info();
  const int nm = info.num_muscles;
  if (nm == 0) return;
  std::vector<double> columns(static_cast<size_t>(kNumMuscleParameters) * nm);
  info.muscle_parameters(model.args(nullptr), columns.data());
  for (int m = 0; m < nm; ++m) {
    if (info.muscles[m].compliant_tendon)
      throw Error(std::string("muscle '") + info.muscles[m].name +
                  "': optimize transcribes rigid tendons only (tendon: rigid); a compliant tendon's state is not "
                  "in the collocation yet");
    params_.push_back(muscle::Parameters::from_column(columns.data() + kNumMuscleParameters * m, false));
    inputs_.push_back(info.muscles[m].input);
  }
  work_.resize(nm);
  arms_.resize(nq_, nm);
  arms_plus_.resize(nq_ * nm);
  arms_minus_.resize(nq_ * nm);
  qh_.resize(nq_);
}

void MuscleCollocation::lengths(const double* q, double* l) const { model_.info().muscle_lengths(model_.args(q), l); }

void MuscleCollocation::rates(const double* q, const double* qd, double* ld) const {
  model_.info().muscle_velocities(model_.args(q, qd), ld);
}

void MuscleCollocation::arms(const double* q, double* out) const {
  model_.info().muscle_moment_arms(model_.args(q), out);
}

double MuscleCollocation::tendon_force(int m, double act, double length, double rate) const {
  return rigid_tendon_force(params_[m], act, length, rate);
}

double MuscleCollocation::activation_rate(int m, double e, double act) const {
  return detail::activation_rate(params_[m], e, act);
}

void MuscleCollocation::constraints(const double* q, const double* b, const double* u, double* g) const {
  const int nm = num_muscles();
  if (nm == 0) return;
  lengths(q, work_.data());
  for (int m = 0; m < nm; ++m) {
    const double* v = b + index(m, kExcitation);
    g[kRows * m + 0] = v[kLength] - work_[m];
    g[kRows * m + 1] = v[kActivationRate] - activation_rate(m, v[kExcitation], v[kActivation]);
    g[kRows * m + 2] = u[inputs_[m]] - tendon_force(m, v[kActivation], v[kLength], v[kLengthRate]);
  }
}

void MuscleCollocation::jacobian(const double* q, const double* b, int u0, int b0, const Add& add) const {
  const int nm = num_muscles();
  if (nm == 0) return;
  arms(q, arms_.data());
  for (int m = 0; m < nm; ++m) {
    const double* v = b + index(m, kExcitation);
    auto col = [&](Variable k) { return b0 + index(m, k); };
    // l - L(q): d/dq = -dL/dq = the moment arms.
    add(kRows * m, col(kLength), 1.0);
    for (int k = 0; k < nq_; ++k) add(kRows * m, k, arms_(k, m));
    // act' - f(e, act).
    double f;
    Eigen::Vector2d gf;
    Eigen::Matrix2d hf;
    const double ea[2] = {v[kExcitation], v[kActivation]};
    second_order<2>(ea, [&](const auto* x) { return detail::activation_rate(params_[m], x[0], x[1]); }, f, gf, hf);
    add(kRows * m + 1, col(kActivationRate), 1.0);
    add(kRows * m + 1, col(kExcitation), -gf[0]);
    add(kRows * m + 1, col(kActivation), -gf[1]);
    // F_T - F(act, l, l').
    double force;
    Eigen::Vector3d gF;
    Eigen::Matrix3d hF;
    const double x3[3] = {v[kActivation], v[kLength], v[kLengthRate]};
    second_order<3>(x3, [&](const auto* x) { return rigid_tendon_force(params_[m], x[0], x[1], x[2]); }, force, gF, hF);
    add(kRows * m + 2, u0 + inputs_[m], 1.0);
    add(kRows * m + 2, col(kActivation), -gF[0]);
    add(kRows * m + 2, col(kLength), -gF[1]);
    add(kRows * m + 2, col(kLengthRate), -gF[2]);
  }
}

void MuscleCollocation::hessian(const double* q, const double* b, const double* lambda, int b0, const Add& add) const {
  const int nm = num_muscles();
  if (nm == 0) return;
  // -lambda d^2L/dq^2 = lambda d(arms)/dq, by central differences of the
  // exact moment arms (the symmetric part), the full nq x nq block.
  Eigen::MatrixXd dl = Eigen::MatrixXd::Zero(nq_, nq_ * nm);  // column j*nm... per muscle blocks
  for (int j = 0; j < nq_; ++j) {
    const double step = 1e-6 * std::max(1.0, std::abs(q[j]));
    for (int k = 0; k < nq_; ++k) qh_[k] = q[k];
    qh_[j] = q[j] + step;
    arms(qh_.data(), arms_plus_.data());
    qh_[j] = q[j] - step;
    arms(qh_.data(), arms_minus_.data());
    for (int m = 0; m < nm; ++m)
      for (int i = 0; i < nq_; ++i)
        dl(i, m * nq_ + j) = (arms_plus_[m * nq_ + i] - arms_minus_[m * nq_ + i]) / (2 * step);
  }
  for (int m = 0; m < nm; ++m) {
    const double* v = b + index(m, kExcitation);
    auto col = [&](Variable k) { return b0 + index(m, k); };
    const double ll = lambda[kRows * m];
    for (int j = 0; j < nq_; ++j)
      for (int i = j; i < nq_; ++i) add(i, j, ll * 0.5 * (dl(i, m * nq_ + j) + dl(j, m * nq_ + i)));
    double f;
    Eigen::Vector2d gf;
    Eigen::Matrix2d hf;
    const double ea[2] = {v[kExcitation], v[kActivation]};
    second_order<2>(ea, [&](const auto* x) { return detail::activation_rate(params_[m], x[0], x[1]); }, f, gf, hf);
    const double la = lambda[kRows * m + 1];
    const Variable ev[2] = {kExcitation, kActivation};
    for (int j = 0; j < 2; ++j)
      for (int i = j; i < 2; ++i) add(col(ev[i]), col(ev[j]), -la * hf(i, j));
    double force;
    Eigen::Vector3d gF;
    Eigen::Matrix3d hF;
    const double x3[3] = {v[kActivation], v[kLength], v[kLengthRate]};
    second_order<3>(x3, [&](const auto* x) { return rigid_tendon_force(params_[m], x[0], x[1], x[2]); }, force, gF, hF);
    const double lf = lambda[kRows * m + 2];
    const Variable fv[3] = {kActivation, kLength, kLengthRate};
    for (int j = 0; j < 3; ++j)
      for (int i = j; i < 3; ++i) add(col(fv[i]), col(fv[j]), -lf * hF(i, j));
  }
}

}  // namespace biodyn::detail
