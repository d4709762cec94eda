#include "biodyn/simulate.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/finite.hpp"
#include "biodyn/muscle.hpp"

namespace biodyn {

// ----- schedules -------------------------------------------------------------

void InputSchedule::evaluate(double t, const Model& model, const Data& data, std::span<double> u) const {
  if (u.size() != static_cast<size_t>(model.num_inputs()))
    throw Error(std::string(model.name()) + ": the inputs need " + std::to_string(model.num_inputs()) +
                " values, got room for " + std::to_string(u.size()));
  evaluate(t, model, data, u.data());
}

void ConstantInputs::evaluate(double, const Model& model, const Data&, double* u) const {
  for (int j = 0; j < model.num_inputs(); ++j) u[j] = u_[j];
}

namespace {

// Second derivatives of the interpolating cubic spline at the breaks: natural
// (zero at both ends) or, for period > 0, periodic (the curve closes over
// breaks.front() + period with continuous slope and curvature).
std::vector<double> spline_curvature(const std::vector<double>& x, const std::vector<double>& y, double period) {
  const int n = static_cast<int>(x.size());
  std::vector<double> m(n, 0.0);
  if (n < 3 && period <= 0) return m;  // a straight line
  auto h = [&](int k) { return k + 1 < n ? x[k + 1] - x[k] : x[0] + period - x[n - 1]; };
  auto slope = [&](int k) { return ((k + 1 < n ? y[k + 1] : y[0]) - y[k]) / h(k); };
  const bool periodic = period > 0;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < n; ++k) {
    if (!periodic && (k == 0 || k == n - 1)) {
      a(k, k) = 1.0;
      continue;
    }
    const int prev = (k + n - 1) % n, next = (k + 1) % n;
    a(k, prev) += h(prev);
    a(k, k) += 2.0 * (h(prev) + h(k));
    a(k, next) += h(k);
    rhs[k] = 6.0 * (slope(k) - slope(prev));
  }
  const Eigen::VectorXd solution = a.partialPivLu().solve(rhs);
  for (int k = 0; k < n; ++k) m[k] = solution[k];
  return m;
}

}  // namespace

ScheduledInputs::ScheduledInputs(const Model& model, std::vector<InputChannel> channels, std::vector<Feedback> feedback)
    : channels_(std::move(channels)), feedback_(std::move(feedback)) {
  const std::string name = model.name();
  for (const auto& c : channels_) {
    if (c.input < 0 || c.input >= model.num_inputs()) throw Error(name + ": input schedule: no input " + std::to_string(c.input));
    const std::string what = name + ": input schedule for " + model.info().inputs[c.input].name;
    if (c.breaks.empty() || c.values.size() != c.breaks.size())
      throw Error(what + ": needs as many values as breakpoints (" + std::to_string(c.breaks.size()) + " breakpoints, " +
                  std::to_string(c.values.size()) + " values)");
    for (size_t k = 1; k < c.breaks.size(); ++k)
      if (!(c.breaks[k] > c.breaks[k - 1]))
        throw Error(what + ": breakpoints must increase, but " + std::to_string(c.breaks[k]) + " follows " +
                    std::to_string(c.breaks[k - 1]));
    if (c.variable == InputChannel::Variable::kCoordinate && (c.coordinate < 0 || c.coordinate >= model.num_coordinates()))
      throw Error(name + ": input schedule: no coordinate " + std::to_string(c.coordinate));
    if (c.period < 0) throw Error(what + ": the period must be positive (or 0: not periodic)");
    if (c.period > 0 && !(c.breaks.back() - c.breaks.front() < c.period))
      throw Error(what + ": breakpoints span " + std::to_string(c.breaks.back() - c.breaks.front()) +
                  ", not less than the period " + std::to_string(c.period));
    curvature_.push_back(c.shape == InputChannel::Shape::kCubicSpline ? spline_curvature(c.breaks, c.values, c.period)
                                                                       : std::vector<double>());
  }
  for (const auto& f : feedback_) {
    if (f.input < 0 || f.input >= model.num_inputs() || f.coordinate < 0 || f.coordinate >= model.num_coordinates())
      throw Error(name + ": feedback: input or coordinate out of range");
  }
}

double ScheduledInputs::channel_value(size_t index, double x) const {
  const InputChannel& c = channels_[index];
  const auto& b = c.breaks;
  const auto& y = c.values;
  const size_t n = b.size();
  const bool periodic = c.period > 0;
  if (periodic) x = b.front() + std::fmod(std::fmod(x - b.front(), c.period) + c.period, c.period);
  // Index of the first breakpoint > x: x lies in segment k - 1.
  const size_t k = static_cast<size_t>(std::upper_bound(b.begin(), b.end(), x) - b.begin());
  if (c.shape == InputChannel::Shape::kPiecewiseConstant) return y[k == 0 ? (periodic ? n - 1 : 0) : k - 1];
  if (!periodic && (k == 0 || k == n)) return k == 0 ? y.front() : y.back();
  if (n == 1) return y.front();
  // The segment [x0, x1] from break i to break i + 1 (the last one wraps).
  const size_t i = k - 1, j = k < n ? k : 0;
  const double x0 = b[i], x1 = k < n ? b[k] : b.front() + c.period;
  const double h = x1 - x0, s = x - x0, r = x1 - x;
  if (c.shape == InputChannel::Shape::kLinear) return (r * y[i] + s * y[j]) / h;
  const auto& m = curvature_[index];
  return (r * r * r * m[i] + s * s * s * m[j]) / (6.0 * h) + (y[i] / h - m[i] * h / 6.0) * r +
         (y[j] / h - m[j] * h / 6.0) * s;
}

void ScheduledInputs::evaluate(double t, const Model& model, const Data& data, double* u) const {
  for (int j = 0; j < model.num_inputs(); ++j) u[j] = 0.0;
  for (size_t k = 0; k < channels_.size(); ++k) {
    const InputChannel& c = channels_[k];
    u[c.input] += channel_value(k, c.variable == InputChannel::Variable::kTime ? t : data.q[c.coordinate]);
  }
  for (const auto& f : feedback_)
    u[f.input] += -f.kp * (data.q[f.coordinate] - f.target) - f.kd * data.qd[f.coordinate];
}

FeedbackLinearization::FeedbackLinearization(const Model& model, ReferenceFunction reference, Eigen::VectorXd kp,
                                             Eigen::VectorXd kd)
    : reference_(std::move(reference)), kp_(std::move(kp)), kd_(std::move(kd)) {
  const int ni = model.num_independent();
  if (kp_.size() != ni || kd_.size() != ni)
    throw Error(std::string(model.name()) + ": feedback linearisation needs " + std::to_string(ni) +
                " gains kp and kd (one per independent coordinate), got " + std::to_string(kp_.size()) + " and " +
                std::to_string(kd_.size()));
  if (!model.info().reduced_dynamics)
    throw Error(std::string(model.name()) + ": feedback linearisation needs the reduced kernels (its loops are too "
                "large for the symbolic reduction)");
  r_ = {Eigen::VectorXd::Zero(ni), Eigen::VectorXd::Zero(ni), Eigen::VectorXd::Zero(ni)};
  v_.resize(ni);
}

void FeedbackLinearization::evaluate(double t, const Model& model, const Data& data, double* u) const {
  const ModelInfo& info = model.info();
  const int ni = info.num_independent;
  reference_(t, r_);
  for (int k = 0; k < ni; ++k) {
    const int i = info.independent_index[k];
    v_[k] = r_.qdd[k] - kd_[k] * (data.qd[i] - r_.qd[k]) - kp_[k] * (data.q[i] - r_.q[k]);
  }
  // M_r v = F_r + B_r u: u = B_r^+ (M_r v - F_r), the same as G^+ (v - f)
  // (G = M_r^-1 B_r has the rank of B_r, and M_r is invertible), minimum norm.
  v_ = data.reduced_mass_matrix * v_ - data.reduced_forcing;
  g_ = data.reduced_input_matrix;
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(g_);
  if (cod.rank() < ni)
    throw Error(std::string(info.name) + ": feedback linearisation: the g-matrix has rank " +
                std::to_string(cod.rank()) + " < " + std::to_string(ni) + " at " +
                describe_configuration(model, data.q));
  Eigen::Map<Eigen::VectorXd>(u, model.num_inputs()) = cod.solve(v_);
}

// ----- simulator -------------------------------------------------------------

namespace {

void check_finite_power(const Model& model, const Data& data, double power, double t) {
  if (std::isfinite(power)) return;
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s: the power of the inputs and loads is not finite (%s) at t = %.9g s", model.name(),
                non_finite_text(power).c_str(), t);
  throw Error(std::string(buf) + " in the state " + describe_state(model, data));
}

}  // namespace

struct Simulator::Impl {
  SUNContext context = nullptr;
  void* cvode = nullptr;
  N_Vector y = nullptr;
  SUNNonlinearSolver solver = nullptr;
  int size = 0;
  ~Impl() {
    if (cvode) CVodeFree(&cvode);
    if (solver) SUNNonlinSolFree(solver);
    if (y) N_VDestroy(y);
    if (context) SUNContext_Free(&context);
  }
};

struct SimulatorAccess {
  static int rhs(realtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* s = static_cast<Simulator*>(user);
    try {
      s->evaluate(t, N_VGetArrayPointer(y));
    } catch (const std::exception& e) {
      s->failure_ = e.what();
      return -1;  // unrecoverable: CVODE stops and run() reports failure_
    }
    const int ni = s->model_.num_independent();
    double* out = N_VGetArrayPointer(ydot);
    const ModelInfo& info = s->model_.info();
    for (int k = 0; k < ni; ++k) {
      out[k] = s->data_.qd[info.independent_index[k]];
      out[ni + k] = s->data_.qdd_independent[k];
    }
    out[2 * ni] = s->power_;
    if (s->model_.info().num_muscles > 0) {
      out[s->muscle_offset_] = s->muscle_power_;
      for (int k = 0; k < s->muscle_rates_.size(); ++k) out[s->muscle_offset_ + 1 + k] = s->muscle_rates_[k];
    }
    return 0;
  }

  static int roots(realtype t, N_Vector y, realtype* g, void* user) {
    auto* s = static_cast<Simulator*>(user);
    if (s->events_on_state_) {
      // Every event is on an independent coordinate: the state has it.
      const double* state = N_VGetArrayPointer(y);
      for (size_t k = 0; k < s->events_.size(); ++k)
        g[k] = state[s->event_state_index_[k]] - s->events_[k].value;
      return 0;
    }
    try {
      s->evaluate(t, N_VGetArrayPointer(y));
      if (s->outputs_needed_) compute_outputs(s->model_, s->data_);
    } catch (const std::exception& e) {
      s->failure_ = e.what();
      return -1;
    }
    for (size_t k = 0; k < s->events_.size(); ++k) {
      const Event& e = s->events_[k];
      g[k] = (e.source == Event::Source::kCoordinate ? s->data_.q[e.index] : s->data_.outputs[e.index]) - e.value;
    }
    return 0;
  }
};

namespace {

// A CVODE or SUNDIALS setup call's flag: anything but success is a defect or
// an invalid option, never ignored.
void check_cvode(int flag, const char* call) {
  if (flag >= 0) return;
  char* name = CVodeGetReturnFlagName(flag);  // allocated by SUNDIALS
  const std::string text = name ? name : std::to_string(flag);
  std::free(name);
  throw Error(std::string("SUNDIALS: ") + call + " failed (" + text + ")");
}

}  // namespace

Simulator::Simulator(const Model& model, const InputSchedule& inputs, SimulationOptions options)
    : model_(model), inputs_(inputs), options_(options), data_(model), impl_(std::make_unique<Impl>()) {
  if (!(options_.rtol > 0) || !(options_.atol > 0))
    throw Error(std::string(model.name()) + ": tolerances must be positive (rtol " + std::to_string(options_.rtol) +
                ", atol " + std::to_string(options_.atol) + ")");
  // The one place that sizes the state: [q_ind, qd_ind, work] and, with
  // muscles, [muscle work, muscle states].
  muscle_offset_ = 2 * model.num_independent() + 1;
  muscle_rates_ = Eigen::VectorXd::Zero(muscle::num_states(model.info()));
  impl_->size = muscle_offset_ + (model.info().num_muscles > 0 ? 1 + static_cast<int>(muscle_rates_.size()) : 0);
  if (SUNContext_Create(nullptr, &impl_->context) != 0) throw Error("SUNDIALS: cannot create a context");
  impl_->y = N_VNew_Serial(impl_->size, impl_->context);
  impl_->cvode = CVodeCreate(CV_ADAMS, impl_->context);
  if (!impl_->y || !impl_->cvode) throw Error("SUNDIALS: cannot create the integrator");
  N_VConst(0.0, impl_->y);
  // Silenced first, so that a failed call below is reported once, by check_cvode.
  check_cvode(CVodeSetErrHandlerFn(
                  impl_->cvode, [](int, const char*, const char*, char*, void*) {}, nullptr),  // run() reports errors
              "CVodeSetErrHandlerFn");
  check_cvode(CVodeInit(impl_->cvode, SimulatorAccess::rhs, 0.0, impl_->y), "CVodeInit");
  check_cvode(CVodeSetUserData(impl_->cvode, this), "CVodeSetUserData");
  check_cvode(CVodeSStolerances(impl_->cvode, options_.rtol, options_.atol), "CVodeSStolerances");
  // Mechanical systems at these tolerances are not stiff: Adams with
  // fixed-point iteration needs no Jacobian.
  impl_->solver = SUNNonlinSol_FixedPoint(impl_->y, 0, impl_->context);
  if (!impl_->solver) throw Error("SUNDIALS: cannot create the fixed-point solver");
  check_cvode(CVodeSetNonlinearSolver(impl_->cvode, impl_->solver), "CVodeSetNonlinearSolver");
  check_cvode(CVodeSetMaxNumSteps(impl_->cvode, options_.max_steps), "CVodeSetMaxNumSteps");
  if (options_.max_step > 0) check_cvode(CVodeSetMaxStep(impl_->cvode, options_.max_step), "CVodeSetMaxStep");
}

Simulator::~Simulator() = default;

void Simulator::set_events(std::vector<Event> events) {
  for (const auto& e : events) {
    const int limit = e.source == Event::Source::kCoordinate ? model_.num_coordinates() : model_.num_outputs();
    if (e.index < 0 || e.index >= limit) throw Error(std::string(model_.name()) + ": event '" + e.name + "' has no such coordinate or output");
  }
  events_ = std::move(events);
  outputs_needed_ = std::any_of(events_.begin(), events_.end(), [](const Event& e) { return e.source == Event::Source::kOutput; });
  event_state_index_.clear();
  for (const auto& e : events_) {
    const int* ind = model_.info().independent_index;
    const int* found = std::find(ind, ind + model_.num_independent(), e.index);
    if (e.source == Event::Source::kCoordinate && found != ind + model_.num_independent())
      event_state_index_.push_back(static_cast<int>(found - ind));
  }
  events_on_state_ = !events_.empty() && event_state_index_.size() == events_.size();
  check_cvode(CVodeRootInit(impl_->cvode, static_cast<int>(events_.size()),
                            events_.empty() ? nullptr : SimulatorAccess::roots),
              "CVodeRootInit");
  if (!events_.empty()) {
    std::vector<int> directions;
    for (const auto& e : events_) directions.push_back(e.direction);
    check_cvode(CVodeSetRootDirection(impl_->cvode, directions.data()), "CVodeSetRootDirection");
  }
}

void Simulator::evaluate(double t, const double* y) {
  const ModelInfo& info = model_.info();
  const int ni = info.num_independent, nd = info.num_dependent;
  // Predictor for the position solve, from the last evaluation: along the
  // motion the dependent coordinates follow q_dep(t + h) = q_dep + A qd_ind h
  // + b h^2 / 2 + O(h^3) (qdd_dep = A qdd_ind + b). With dq_ind = qd_ind s
  // + (the rest), q_dep += A dq_ind + b s^2 / 2 starts Newton within
  // O(h^3) of the solution on the trajectory (and on its branch).
  if (predictor_ready_) {
    double along = 0.0, speed = 0.0;
    for (int k = 0; k < ni; ++k) {
      const double rate = data_.qd[info.independent_index[k]];
      along += rate * (y[k] - data_.q[info.independent_index[k]]);
      speed += rate * rate;
    }
    const double s = speed > 0 ? along / speed : 0.0;
    for (int r = 0; r < nd; ++r) {
      double dq = 0.5 * data_.acceleration_bias[r] * s * s;
      for (int k = 0; k < ni; ++k) dq += data_.velocity_map(r, k) * (y[k] - data_.q[info.independent_index[k]]);
      data_.q[info.dependent_index[r]] += dq;
    }
  }
  for (int k = 0; k < ni; ++k) {
    data_.q[info.independent_index[k]] = y[k];
    data_.qd[info.independent_index[k]] = y[ni + k];
  }
  predictor_ready_ = false;  // until A is evaluated at the new q
  solve_positions(model_, data_);
  if (!info.reduced_dynamics) {
    // Large loops without reduced kernels: the dependent rates and the
    // augmented system numerically, the power from the full kernels.
    solve_velocities(model_, data_);
    inputs_.evaluate(t, model_, data_, data_.u.data());
    evaluate_muscles(y);
    forward_dynamics(model_, data_);
    const KernelArgs args = model_.args(data_.q.data(), data_.qd.data());
    info.input_matrix(args, data_.input_matrix.data());
    info.passive_forces(args, data_.passive_forces.data());
    data_.passive_forces.noalias() += data_.input_matrix * data_.u;
    power_ = data_.qd.dot(data_.passive_forces);
    if (info.num_muscles > 0) muscle::use_excitations(model_, data_);
    check_finite_power(model_, data_, power_, t);
    return;
  }
  evaluate_reduced_dynamics(model_, data_);  // also the dependent rates, for feedback inputs
  predictor_ready_ = true;
  inputs_.evaluate(t, model_, data_, data_.u.data());
  evaluate_muscles(y);
  solve_accelerations(model_, data_);
  check_finite_dynamics(model_, data_, t);
  // Power of the inputs and the passive loads: qd . (B u + Q_p), with
  // qd . B u = qd_ind . B_r u.
  power_ = data_.passive_power;
  for (int k = 0; k < ni; ++k) power_ += y[ni + k] * data_.reduced_input_matrix.row(k).dot(data_.u);
  if (info.num_muscles > 0) muscle::use_excitations(model_, data_);
  check_finite_power(model_, data_, power_, t);
}

// With muscles: their forces from the state (and the excitations just
// evaluated into data_.u), and the tendon forces into data_.u for the
// dynamics (evaluate puts the excitations back).
void Simulator::evaluate_muscles(const double* y) {
  if (model_.info().num_muscles == 0) return;
  muscle_power_ = muscle::evaluate_muscles(model_, data_, y + muscle_offset_ + 1, muscle_rates_.data());
  muscle::use_tendon_forces(model_, data_);
}

void Simulator::set_muscle_states(std::span<const double> states) {
  if (states.size() != static_cast<size_t>(muscle_rates_.size()))
    throw Error(std::string(model_.name()) + ": the muscle states need " + std::to_string(muscle_rates_.size()) +
                " values (activations, then the compliant tendons' forces), got " + std::to_string(states.size()));
  double* y = N_VGetArrayPointer(impl_->y);
  std::copy(states.begin(), states.end(), y + muscle_offset_ + 1);
  check_cvode(CVodeReInit(impl_->cvode, t_, impl_->y), "CVodeReInit");
  evaluate(t_, y);
}

void Simulator::reset(double t0, const double* q_independent, const double* qd_independent) {
  assemble(model_, data_, q_independent);
  const ModelInfo& info = model_.info();
  for (int k = 0; k < info.num_independent; ++k) data_.qd[info.independent_index[k]] = qd_independent[k];
  reset_from_data(t0);
}

void Simulator::reset(double t0, std::span<const double> q_independent, std::span<const double> qd_independent) {
  const size_t ni = static_cast<size_t>(model_.num_independent());
  if (q_independent.size() != ni || qd_independent.size() != ni)
    throw Error(std::string(model_.name()) + ": the simulator starts from " + std::to_string(ni) +
                " independent coordinates and rates, got " + std::to_string(q_independent.size()) + " and " +
                std::to_string(qd_independent.size()));
  reset(t0, q_independent.data(), qd_independent.data());
}

void Simulator::reset_from_data(double t0) {
  predictor_ready_ = false;  // data_ may have been replaced
  const ModelInfo& info = model_.info();
  const int ni = info.num_independent;
  double* y = N_VGetArrayPointer(impl_->y);
  for (int k = 0; k < ni; ++k) {
    y[k] = data_.q[info.independent_index[k]];
    y[ni + k] = data_.qd[info.independent_index[k]];
  }
  y[2 * ni] = 0.0;
  if (info.num_muscles > 0) {
    // Activations at the excitations of t0, compliant tendons in equilibrium.
    if (info.reduced_dynamics) evaluate_reduced_dynamics(model_, data_);
    else solve_velocities(model_, data_);
    inputs_.evaluate(t0, model_, data_, data_.u.data());
    y[muscle_offset_] = 0.0;
    muscle::initial_states(model_, data_, y + muscle_offset_ + 1);
  }
  t_ = t0;
  fired_.clear();
  failure_.clear();
  check_cvode(CVodeReInit(impl_->cvode, t0, impl_->y), "CVodeReInit");
  evaluate(t0, y);
  accepted_q_ = data_.q;
}

double Simulator::work() const { return N_VGetArrayPointer(impl_->y)[2 * model_.num_independent()]; }

double Simulator::muscle_work() const {
  return model_.info().num_muscles > 0 ? N_VGetArrayPointer(impl_->y)[muscle_offset_] : 0.0;
}

long Simulator::steps() const {
  long n = 0;
  check_cvode(CVodeGetNumSteps(impl_->cvode, &n), "CVodeGetNumSteps");
  return n;
}

long Simulator::rhs_evaluations() const {
  long n = 0;
  check_cvode(CVodeGetNumRhsEvals(impl_->cvode, &n), "CVodeGetNumRhsEvals");
  return n;
}

double Simulator::run(double t_end, double interval, const Observer& observe) {
  if (!(t_end > t_)) throw Error(std::string(model_.name()) + ": the end time must be after the start time");
  check_cvode(CVodeSetStopTime(impl_->cvode, t_end), "CVodeSetStopTime");
  double* y = N_VGetArrayPointer(impl_->y);
  // An observer's error (a non-finite energy or output, a refused row) says when.
  const auto notify = [&] {
    try {
      observe(t_, data_);
    } catch (const Error& e) {
      const std::string what = e.what();
      if (what.find("at t = ") != std::string::npos) throw;
      char at[64];
      std::snprintf(at, sizeof at, " at t = %.9g s", t_);
      throw Error(what + at);
    }
  };
  if (observe) notify();
  double next = interval > 0 ? t_ + interval : t_end;
  std::vector<int> found(events_.size());
  while (t_ < t_end) {
    // An output time within rounding of the end is the end (no row twice).
    const double target = interval > 0 && next < t_end - 1e-9 * interval ? next : t_end;
    realtype reached = t_;
    const int flag = CVode(impl_->cvode, target, impl_->y, &reached, interval > 0 ? CV_NORMAL : CV_ONE_STEP);
    if (flag < 0) {
      char* flag_name = CVodeGetReturnFlagName(flag);  // allocated by SUNDIALS
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s: the integration failed at t = %.9g s (%s)", model_.name(), reached,
                    flag_name);
      std::free(flag_name);
      char accepted[64];
      std::snprintf(accepted, sizeof accepted, "last accepted state at t = %.9g s: ", t_);
      // When the dynamics failed, their own message names the configuration;
      // otherwise CVODE gave up (too many steps, repeated error or
      // convergence failures: usually a singular configuration near), and
      // the last accepted state says where.
      const bool dynamics_failed = flag == CV_RHSFUNC_FAIL || flag == CV_UNREC_RHSFUNC_ERR || flag == CV_RTFUNC_FAIL ||
                                   flag == CV_REPTD_RHSFUNC_ERR;
      throw Error(std::string(buf) + ": " +
                  (dynamics_failed && !failure_.empty()
                       ? failure_
                       : std::string(accepted) + describe_configuration(model_, accepted_q_) +
                             (failure_.empty() ? "" : "; the last failed evaluation: " + failure_)));
    }
    t_ = reached;
    evaluate(t_, y);
    accepted_q_ = data_.q;
    bool stop = false;
    if (flag == CV_ROOT_RETURN) {
      check_cvode(CVodeGetRootInfo(impl_->cvode, found.data()), "CVodeGetRootInfo");
      for (size_t k = 0; k < events_.size(); ++k) {
        if (found[k] == 0) continue;
        fired_.push_back({static_cast<int>(k), t_});
        stop |= events_[k].terminal;
      }
    }
    if (observe && (flag != CV_SUCCESS || interval <= 0 || t_ >= next - 1e-12 * std::max(1.0, std::abs(next)) || t_ >= t_end))
      notify();
    if (interval > 0 && t_ >= next - 1e-12 * std::max(1.0, std::abs(next))) next += interval;
    if (stop) break;
  }
  return t_;
}

}  // namespace biodyn
