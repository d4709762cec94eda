#include "biodyn/simulate.hpp"

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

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

const char* integrator_name(Integrator integrator) {
  return integrator == Integrator::kAdams ? "adams" : "runge-kutta";
}

Integrator parse_integrator(const std::string& name) {
  if (name == "adams") return Integrator::kAdams;
  if (name == "runge-kutta") return Integrator::kRungeKutta;
  throw Error("unknown integrator '" + name + "' (expected adams or runge-kutta)");
}

// One of CVODE (Adams) or ARKODE (explicit Runge-Kutta), behind the few
// calls the simulator makes; their flags and modes have the same values
// (CV_NORMAL = ARK_NORMAL, CV_ROOT_RETURN = ARK_ROOT_RETURN, ...).
struct Simulator::Impl {
  SUNContext context = nullptr;
  void* cvode = nullptr;
  void* arkode = nullptr;  ///< ERKStep memory (Integrator::kRungeKutta)
  N_Vector y = nullptr;
  SUNNonlinearSolver solver = nullptr;
  // kRungeKutta: the ends of the last two accepted steps (ARKODE reports a
  // root after the step past it), where an event's refinement starts.
  double step_t[2] = {0, 0};
  N_Vector step_y[2] = {nullptr, nullptr};
  void* refiner = nullptr;  ///< a second ERKStep for refine_event
  long refiner_rhs_at_reset = 0;  ///< its right-hand sides before this run (rhs_evaluations counts the rest)
  long refiner_rhs() const {
    long n = 0;
    if (refiner) check(ERKStepGetNumRhsEvals(refiner, &n), "ERKStepGetNumRhsEvals");
    return n;
  }
  void record_step(double t, N_Vector y, bool restart) {
    std::swap(step_y[0], step_y[1]);
    step_t[0] = step_t[1];
    step_t[1] = t;
    N_VScale(1.0, y, step_y[1]);
    if (restart) {
      step_t[0] = t;
      N_VScale(1.0, y, step_y[0]);
    }
  }
  ~Impl() {
    for (N_Vector v : step_y)
      if (v) N_VDestroy(v);
    if (cvode) CVodeFree(&cvode);
    if (arkode) ERKStepFree(&arkode);
    if (refiner) ERKStepFree(&refiner);
    if (solver) SUNNonlinSolFree(solver);
    if (y) N_VDestroy(y);
    if (context) SUNContext_Free(&context);
  }
  std::string flag_name(int flag) const {
    char* name = arkode ? ERKStepGetReturnFlagName(flag) : CVodeGetReturnFlagName(flag);  // allocated by SUNDIALS
    const std::string text = name ? name : std::to_string(flag);
    std::free(name);
    return text;
  }
  // A setup call's flag: anything but success is a defect or an invalid
  // option, never ignored.
  void check(int flag, const char* call) const {
    if (flag < 0) throw Error(std::string("SUNDIALS: ") + call + " failed (" + flag_name(flag) + ")");
  }
  long counter(int (*cv)(void*, long*), int (*ark)(void*, long*), const char* call) const {
    long n = 0;
    check(arkode ? ark(arkode, &n) : cv(cvode, &n), call);
    return n;
  }
};

// Verner's 8-stage 6(5) pair: of ARKODE's explicit tables the fewest
// right-hand sides for a revolution of the cyclist at rtol 1e-8 with the
// event time within 1e-8 s (bench/simulate_bench; docs/performance.md).
constexpr ARKODE_ERKTableID kRungeKuttaTable = ARKODE_VERNER_8_5_6;

struct SimulatorAccess {
  static int rhs(realtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* s = static_cast<Simulator*>(user);
    try {
      s->evaluate(t, N_VGetArrayPointer(y), false);
    } catch (const std::exception& e) {
      s->failure_ = e.what();
      return -1;  // unrecoverable: the integrator stops and run() reports failure_
    }
    const ModelInfo& info = s->model_.info();
    const Simulator::StateLayout& layout = s->layout_;
    double* out = N_VGetArrayPointer(ydot);
    for (int k = 0; k < info.num_independent; ++k) {
      out[layout.q_independent + k] = s->data_.qd[info.independent_index[k]];
      out[layout.qd_independent + k] = s->data_.qdd_independent[k];
    }
    out[layout.work] = s->power_;
    if (layout.q_dependent >= 0)  // the velocity map: qd_dep = A qd_ind
      for (int r = 0; r < info.num_dependent; ++r) out[layout.q_dependent + r] = s->data_.qd[info.dependent_index[r]];
    if (layout.muscle_work >= 0) {
      out[layout.muscle_work] = s->muscle_power_;
      for (int k = 0; k < s->muscle_rates_.size(); ++k) out[layout.muscle_states + k] = s->muscle_rates_[k];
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
      s->evaluate(t, N_VGetArrayPointer(y));  // the loops closed: events on outputs as accurate as the state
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

  // After every accepted Runge-Kutta step: the projection, and the step
  // recorded for the refinement of events.
  static int accepted_step(realtype t, N_Vector y, void* user) {
    auto* s = static_cast<Simulator*>(user);
    try {
      if (s->layout_.q_dependent >= 0) s->project(t, N_VGetArrayPointer(y));
    } catch (const std::exception& e) {
      s->failure_ = e.what();
      return -1;  // ARK_POSTPROCESS_STEP_FAIL: run() reports failure_
    }
    s->impl_->record_step(t, y, false);
    return 0;
  }
};

Simulator::Simulator(const Model& model, const InputSchedule& inputs, SimulationOptions options)
    : model_(model), inputs_(inputs), options_(options), data_(model), impl_(std::make_unique<Impl>()) {
  if (!(options_.rtol > 0) || !(options_.atol > 0))
    throw Error(std::string(model.name()) + ": tolerances must be positive (rtol " + std::to_string(options_.rtol) +
                ", atol " + std::to_string(options_.atol) + ")");
  const ModelInfo& info = model.info();
  const int ni = info.num_independent, nd = info.num_dependent;
  const bool rk = options_.integrator == Integrator::kRungeKutta;
  // The state: [q_ind, qd_ind, work] and, where the Runge-Kutta integrator
  // carries them (reduced kernels give the velocity map), q_dep.
  layout_.q_independent = 0;
  layout_.qd_independent = ni;
  layout_.work = 2 * ni;
  layout_.size = 2 * ni + 1;
  if (rk && info.reduced_dynamics && nd > 0) {
    layout_.q_dependent = layout_.size;
    layout_.size += nd;
  }
  // With muscles: their work, then their states.
  muscle_rates_ = Eigen::VectorXd::Zero(muscle::num_states(info));
  if (info.num_muscles > 0) {
    layout_.muscle_work = layout_.size++;
    layout_.muscle_states = layout_.size;
    layout_.size += static_cast<int>(muscle_rates_.size());
  }
  accepted_y_ = Eigen::VectorXd::Zero(layout_.size);
  Impl& m = *impl_;
  if (SUNContext_Create(nullptr, &m.context) != 0) throw Error("SUNDIALS: cannot create a context");
  m.y = N_VNew_Serial(layout_.size, m.context);
  if (!m.y) throw Error("SUNDIALS: cannot create the state vector");
  N_VConst(0.0, m.y);
  if (rk) {
    m.arkode = ERKStepCreate(SimulatorAccess::rhs, 0.0, m.y, m.context);
    if (!m.arkode) throw Error("SUNDIALS: cannot create the integrator");
    m.check(ERKStepSetErrHandlerFn(
                m.arkode, [](int, const char*, const char*, char*, void*) {}, nullptr),  // run() reports errors
            "ERKStepSetErrHandlerFn");
    m.check(ERKStepSetUserData(m.arkode, this), "ERKStepSetUserData");
    m.check(ERKStepSStolerances(m.arkode, options_.rtol, options_.atol), "ERKStepSStolerances");
    m.check(ERKStepSetTableNum(m.arkode, kRungeKuttaTable), "ERKStepSetTableNum");
    m.check(ERKStepSetMaxNumSteps(m.arkode, options_.max_steps), "ERKStepSetMaxNumSteps");
    if (options_.max_step > 0) m.check(ERKStepSetMaxStep(m.arkode, options_.max_step), "ERKStepSetMaxStep");
    for (N_Vector& v : m.step_y) {
      v = N_VClone(m.y);
      if (!v) throw Error("SUNDIALS: cannot create the state vector");
    }
    m.check(ERKStepSetPostprocessStepFn(m.arkode, SimulatorAccess::accepted_step), "ERKStepSetPostprocessStepFn");
    return;
  }
  m.cvode = CVodeCreate(CV_ADAMS, m.context);
  if (!m.cvode) throw Error("SUNDIALS: cannot create the integrator");
  // Silenced first, so that a failed call below is reported once, by check.
  m.check(CVodeSetErrHandlerFn(
              m.cvode, [](int, const char*, const char*, char*, void*) {}, nullptr),  // run() reports errors
          "CVodeSetErrHandlerFn");
  m.check(CVodeInit(m.cvode, SimulatorAccess::rhs, 0.0, m.y), "CVodeInit");
  m.check(CVodeSetUserData(m.cvode, this), "CVodeSetUserData");
  m.check(CVodeSStolerances(m.cvode, options_.rtol, options_.atol), "CVodeSStolerances");
  // Mechanical systems at these tolerances are not stiff: Adams with
  // fixed-point iteration needs no Jacobian.
  m.solver = SUNNonlinSol_FixedPoint(m.y, 0, m.context);
  if (!m.solver) throw Error("SUNDIALS: cannot create the fixed-point solver");
  m.check(CVodeSetNonlinearSolver(m.cvode, m.solver), "CVodeSetNonlinearSolver");
  m.check(CVodeSetMaxNumSteps(m.cvode, options_.max_steps), "CVodeSetMaxNumSteps");
  if (options_.max_step > 0) m.check(CVodeSetMaxStep(m.cvode, options_.max_step), "CVodeSetMaxStep");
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
      event_state_index_.push_back(layout_.q_independent + static_cast<int>(found - ind));
  }
  events_on_state_ = !events_.empty() && event_state_index_.size() == events_.size();
  Impl& m = *impl_;
  const int n = static_cast<int>(events_.size());
  CVRootFn g = events_.empty() ? nullptr : SimulatorAccess::roots;
  m.check(m.arkode ? ERKStepRootInit(m.arkode, n, g) : CVodeRootInit(m.cvode, n, g), "RootInit");
  if (!events_.empty()) {
    std::vector<int> directions;
    for (const auto& e : events_) directions.push_back(e.direction);
    m.check(m.arkode ? ERKStepSetRootDirection(m.arkode, directions.data())
                     : CVodeSetRootDirection(m.cvode, directions.data()),
            "SetRootDirection");
  }
}

void Simulator::evaluate(double t, const double* y, bool close) {
  const ModelInfo& info = model_.info();
  const int ni = info.num_independent, nd = info.num_dependent;
  const StateLayout& L = layout_;
  if (L.q_dependent >= 0) {
    // Integrated with the velocity map (and projected at every accepted step).
    for (int r = 0; r < nd; ++r) data_.q[info.dependent_index[r]] = y[L.q_dependent + r];
  } else if (predictor_ready_) {
    // Predictor for the position solve, from the last evaluation: along the
    // motion the dependent coordinates follow q_dep(t + h) = q_dep + A qd_ind h
    // + b h^2 / 2 + O(h^3) (qdd_dep = A qdd_ind + b). With dq_ind = qd_ind s
    // + (the rest), q_dep += A dq_ind + b s^2 / 2 starts Newton within
    // O(h^3) of the solution on the trajectory (and on its branch).
    double along = 0.0, speed = 0.0;
    for (int k = 0; k < ni; ++k) {
      const double rate = data_.qd[info.independent_index[k]];
      along += rate * (y[L.q_independent + k] - data_.q[info.independent_index[k]]);
      speed += rate * rate;
    }
    const double s = speed > 0 ? along / speed : 0.0;
    for (int r = 0; r < nd; ++r) {
      double dq = 0.5 * data_.acceleration_bias[r] * s * s;
      for (int k = 0; k < ni; ++k)
        dq += data_.velocity_map(r, k) * (y[L.q_independent + k] - data_.q[info.independent_index[k]]);
      data_.q[info.dependent_index[r]] += dq;
    }
  }
  for (int k = 0; k < ni; ++k) {
    data_.q[info.independent_index[k]] = y[L.q_independent + k];
    data_.qd[info.independent_index[k]] = y[L.qd_independent + k];
  }
  if (close || L.q_dependent < 0) {
    predictor_ready_ = false;  // until A is evaluated at the new q
    solve_positions(model_, data_);
    ++loop_solves_;
  }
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
  for (int k = 0; k < ni; ++k) power_ += y[L.qd_independent + k] * data_.reduced_input_matrix.row(k).dot(data_.u);
  if (info.num_muscles > 0) muscle::use_excitations(model_, data_);
  check_finite_power(model_, data_, power_, t);
}

void Simulator::evaluate_muscles(const double* y) {
  if (layout_.muscle_work < 0) return;
  muscle_power_ = muscle::evaluate_muscles(model_, data_, y + layout_.muscle_states, muscle_rates_.data());
  muscle::use_tendon_forces(model_, data_);
}

void Simulator::set_muscle_states(std::span<const double> states) {
  if (states.size() != static_cast<size_t>(muscle_rates_.size()))
    throw Error(std::string(model_.name()) + ": the muscle states need " + std::to_string(muscle_rates_.size()) +
                " values (activations, then the compliant tendons' forces), got " + std::to_string(states.size()));
  if (states.empty()) return;
  double* y = N_VGetArrayPointer(impl_->y);
  std::copy(states.begin(), states.end(), y + layout_.muscle_states);
  Impl& m = *impl_;
  m.check(m.arkode ? ERKStepReInit(m.arkode, SimulatorAccess::rhs, t_, m.y) : CVodeReInit(m.cvode, t_, m.y), "ReInit");
  if (m.arkode) m.record_step(t_, m.y, true);
  evaluate(t_, y);
  std::memcpy(accepted_y_.data(), y, sizeof(double) * layout_.size);
}

void Simulator::project(double t, double* y) {
  const ModelInfo& info = model_.info();
  const int ni = info.num_independent, nd = info.num_dependent;
  for (int k = 0; k < ni; ++k) data_.q[info.independent_index[k]] = y[layout_.q_independent + k];
  for (int r = 0; r < nd; ++r) data_.q[info.dependent_index[r]] = y[layout_.q_dependent + r];
  solve_positions(model_, data_);
  ++loop_solves_;
  // The correction is the drift of one step off the loops, of the order of
  // its local error: in units of the error weights it stays below 1. Far
  // more means the velocity map was integrated where it does not hold.
  double worst = 0.0;
  for (int r = 0; r < nd; ++r) {
    const double q = data_.q[info.dependent_index[r]], integrated = y[layout_.q_dependent + r];
    worst = std::max(worst, std::abs(q - integrated) / (options_.rtol * std::abs(q) + options_.atol));
    y[layout_.q_dependent + r] = q;
  }
  largest_projection_ = std::max(largest_projection_, worst);
  if (!(worst <= kProjectionLimit)) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "%s: the loops drifted by %.3g times the tolerances in one step at t = %.9g s (a singular "
                  "configuration near?)",
                  model_.name(), worst, t);
    throw Error(std::string(buf) + " at " + describe_configuration(model_, data_.q));
  }
  accepted_q_ = data_.q;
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
  double* y = N_VGetArrayPointer(impl_->y);
  for (int k = 0; k < info.num_independent; ++k) {
    y[layout_.q_independent + k] = data_.q[info.independent_index[k]];
    y[layout_.qd_independent + k] = data_.qd[info.independent_index[k]];
  }
  y[layout_.work] = 0.0;
  if (layout_.q_dependent >= 0)
    for (int r = 0; r < info.num_dependent; ++r) y[layout_.q_dependent + r] = data_.q[info.dependent_index[r]];
  if (layout_.muscle_work >= 0) {
    // Activations at the excitations of t0, compliant tendons in equilibrium.
    if (info.reduced_dynamics) evaluate_reduced_dynamics(model_, data_);
    else solve_velocities(model_, data_);
    inputs_.evaluate(t0, model_, data_, data_.u.data());
    y[layout_.muscle_work] = 0.0;
    muscle::initial_states(model_, data_, y + layout_.muscle_states);
  }
  t_ = t0;
  fired_.clear();
  failure_.clear();
  loop_solves_ = 0;
  largest_projection_ = 0.0;
  Impl& m = *impl_;
  m.check(m.arkode ? ERKStepReInit(m.arkode, SimulatorAccess::rhs, t0, m.y) : CVodeReInit(m.cvode, t0, m.y), "ReInit");
  if (m.arkode) {
    m.record_step(t0, m.y, true);
    m.refiner_rhs_at_reset = m.refiner_rhs();
  }
  evaluate(t0, y);
  accepted_q_ = data_.q;
  std::memcpy(accepted_y_.data(), y, sizeof(double) * layout_.size);
}

double Simulator::work() const { return N_VGetArrayPointer(impl_->y)[layout_.work]; }

double Simulator::muscle_work() const {
  return layout_.muscle_work >= 0 ? N_VGetArrayPointer(impl_->y)[layout_.muscle_work] : 0.0;
}

long Simulator::steps() const { return impl_->counter(CVodeGetNumSteps, ERKStepGetNumSteps, "GetNumSteps"); }

long Simulator::rhs_evaluations() const {
  return impl_->counter(CVodeGetNumRhsEvals, ERKStepGetNumRhsEvals, "GetNumRhsEvals") + impl_->refiner_rhs() -
         impl_->refiner_rhs_at_reset;
}

// ARKODE locates a root on its interpolant, whose error (at the large steps
// of a high-order method) is far above the steps' own: the event time is
// refined by the secant method on the event function, each value from one
// step of the same Runge-Kutta method (a second ERKStep, so the integration
// goes on undisturbed) from the last accepted step before the root, the
// bracket [that step, the interpolated root] to start. t_ and the state y
// become those at the event.
void Simulator::refine_event(int event) {
  Impl& m = *impl_;
  if (!m.refiner) {
    m.refiner = ERKStepCreate(SimulatorAccess::rhs, 0.0, m.y, m.context);
    if (!m.refiner) throw Error("SUNDIALS: cannot create the integrator");
    m.check(ERKStepSetErrHandlerFn(
                m.refiner, [](int, const char*, const char*, char*, void*) {}, nullptr),
            "ERKStepSetErrHandlerFn");
    m.check(ERKStepSetUserData(m.refiner, this), "ERKStepSetUserData");
    m.check(ERKStepSetTableNum(m.refiner, kRungeKuttaTable), "ERKStepSetTableNum");
  }
  std::vector<double> g(events_.size());
  const auto value = [&](double t, N_Vector state) {
    if (SimulatorAccess::roots(t, state, g.data(), this) != 0) throw Error(failure_);
    return g[event];
  };
  const int from = m.step_t[1] < t_ ? 1 : 0;  // the last accepted step before the root
  const double t0 = m.step_t[from];
  const N_Vector y0 = m.step_y[from];
  const auto step_to = [&](double t) {
    m.check(ERKStepReset(m.refiner, t0, y0), "ERKStepReset");
    m.check(ERKStepSetFixedStep(m.refiner, t - t0), "ERKStepSetFixedStep");
    m.check(ERKStepSetStopTime(m.refiner, t), "ERKStepSetStopTime");
    realtype reached = t0;
    const int flag = ERKStepEvolve(m.refiner, t, m.y, &reached, ARK_ONE_STEP);
    if (flag < 0)
      throw Error(std::string(model_.name()) + ": locating the event '" + events_[event].name + "' failed (" +
                  m.flag_name(flag) + (failure_.empty() ? "" : ": " + failure_) + ")");
    return value(t, m.y);
  };
  double ta = t0, ga = value(t0, y0);
  double tb = t_, gb = step_to(tb);
  for (int iteration = 0; iteration < 8 && gb != 0.0 && gb != ga; ++iteration) {
    const double t = tb - gb * (tb - ta) / (gb - ga);
    if (!(t > t0) || std::abs(t - tb) <= 1e-14 * std::max(1.0, std::abs(tb))) break;
    ta = tb, ga = gb;
    tb = t, gb = step_to(tb);
  }
  t_ = tb;  // y holds the state of the last step_to, at tb
}

double Simulator::run(double t_end, double interval, const Observer& observe) {
  if (!(t_end > t_)) throw Error(std::string(model_.name()) + ": the end time must be after the start time");
  Impl& m = *impl_;
  m.check(m.arkode ? ERKStepSetStopTime(m.arkode, t_end) : CVodeSetStopTime(m.cvode, t_end), "SetStopTime");
  // Rows at output times come from ARKODE's Hermite interpolant: degree 5
  // keeps them as accurate as the steps (two more right-hand sides a step);
  // stepping alone needs it only to bracket events, which are then refined.
  if (m.arkode) m.check(ERKStepSetInterpolantDegree(m.arkode, interval > 0 ? 5 : 3), "ERKStepSetInterpolantDegree");
  double* y = N_VGetArrayPointer(m.y);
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
  const int mode = interval > 0 ? CV_NORMAL : CV_ONE_STEP;
  while (t_ < t_end) {
    // An output time within rounding of the end is the end (no row twice).
    const double target = interval > 0 && next < t_end - 1e-9 * interval ? next : t_end;
    realtype reached = t_;
    const int flag =
        m.arkode ? ERKStepEvolve(m.arkode, target, m.y, &reached, mode) : CVode(m.cvode, target, m.y, &reached, mode);
    if (flag < 0) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s: the integration failed at t = %.9g s (%s)", model_.name(), reached,
                    m.flag_name(flag).c_str());
      // The state at the last accepted step, its loops closed (Adams steps
      // and the projection keep it; Runge-Kutta steps without it do not).
      if (m.arkode && layout_.q_dependent < 0) {
        try {
          evaluate(t_, accepted_y_.data());
          accepted_q_ = data_.q;
        } catch (const std::exception&) {  // the last configuration that closed stays
        }
      }
      char accepted[64];
      std::snprintf(accepted, sizeof accepted, "last accepted state at t = %.9g s: ", t_);
      // When the dynamics failed, their own message names the configuration;
      // otherwise the integrator gave up (too many steps, repeated error or
      // convergence failures: usually a singular configuration near), and
      // the last accepted state says where.
      const bool dynamics_failed = flag == CV_RHSFUNC_FAIL || flag == CV_UNREC_RHSFUNC_ERR || flag == CV_RTFUNC_FAIL ||
                                   flag == CV_REPTD_RHSFUNC_ERR || (m.arkode && flag == ARK_POSTPROCESS_STEP_FAIL);
      throw Error(std::string(buf) + ": " +
                  (dynamics_failed && !failure_.empty()
                       ? failure_
                       : std::string(accepted) + describe_configuration(model_, accepted_q_) +
                             (failure_.empty() ? "" : "; the last failed evaluation: " + failure_)));
    }
    t_ = reached;
    std::memcpy(accepted_y_.data(), y, sizeof(double) * layout_.size);
    bool stop = false;
    if (flag == CV_ROOT_RETURN) {
      m.check(m.arkode ? ERKStepGetRootInfo(m.arkode, found.data()) : CVodeGetRootInfo(m.cvode, found.data()),
              "GetRootInfo");
      if (m.arkode) {
        const int first = static_cast<int>(std::find_if(found.begin(), found.end(), [](int f) { return f != 0; }) - found.begin());
        refine_event(first);
        std::memcpy(accepted_y_.data(), y, sizeof(double) * layout_.size);
      }
      for (size_t k = 0; k < events_.size(); ++k) {
        if (found[k] == 0) continue;
        fired_.push_back({static_cast<int>(k), t_});
        stop |= events_[k].terminal;
      }
    }
    const bool at_output = interval > 0 && t_ >= next - 1e-12 * std::max(1.0, std::abs(next));
    const bool last = stop || t_ >= t_end;
    // The full state (loops closed, dynamics) after every Adams step, as
    // the predictor of the next loop solve (the figures of the studies
    // depend on it to rounding); after Runge-Kutta steps only where someone
    // reads it.
    if (!m.arkode || last || (observe && (flag != CV_SUCCESS || interval <= 0 || at_output))) {
      evaluate(t_, y);
      accepted_q_ = data_.q;
      if (observe) notify();
    }
    if (at_output) next += interval;
    if (stop) break;
  }
  return t_;
}

}  // namespace biodyn
