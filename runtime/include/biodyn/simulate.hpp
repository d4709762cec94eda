// Time integration of a model with SUNDIALS CVODE: the state is the
// independent coordinates and their rates (plus the work done by the inputs
// and passive loads), the dependent coordinates are solved at every
// evaluation so the loops never drift, inputs come from schedules, and events
// (a coordinate or output reaching a value) are located by CVODE's
// rootfinding.
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "biodyn/model.hpp"

namespace biodyn {

/// Inputs as a function of time and state.
class InputSchedule {
 public:
  virtual ~InputSchedule() = default;
  /// Writes model.num_inputs() values (N m) into `u`. data.q and data.qd are
  /// consistent (loops closed) when this is called.
  virtual void evaluate(double t, const Model& model, const Data& data, double* u) const = 0;
  /// The same into `u`, whose size is checked (model.num_inputs(); Error
  /// otherwise). Subclasses override the pointer form.
  void evaluate(double t, const Model& model, const Data& data, std::span<double> u) const;
};

/// u = constant.
class ConstantInputs : public InputSchedule {
 public:
  explicit ConstantInputs(Eigen::VectorXd u) : u_(std::move(u)) {}
  using InputSchedule::evaluate;
  void evaluate(double, const Model&, const Data&, double* u) const override;

 private:
  Eigen::VectorXd u_;
};

/// One input as a function of a variable: piecewise constant (bang-bang,
/// switched at breakpoints) or tabulated, with linear or cubic-spline
/// interpolation; the variable is time (s) or a coordinate (rad or m),
/// optionally periodic. A periodic table closes over the period (the last
/// value joins the first at breaks.front() + period; a periodic spline has
/// continuous first and second derivatives there too); a table that is not
/// periodic holds its end values beyond its ends (a natural spline inside).
struct InputChannel {
  enum class Variable { kTime, kCoordinate };
  enum class Shape { kPiecewiseConstant, kLinear, kCubicSpline };
  int input = 0;         ///< index into u
  Variable variable = Variable::kTime;
  int coordinate = -1;   ///< index into q for kCoordinate
  Shape shape = Shape::kPiecewiseConstant;
  double period = 0;     ///< > 0: the variable is taken modulo period from breaks.front()
  /// kPiecewiseConstant: values[k] holds from breaks[k] to breaks[k+1]
  /// (values has breaks.size() entries; the last holds beyond the last
  /// break, the first before the first). kLinear, kCubicSpline: values at
  /// breaks.
  std::vector<double> breaks, values;
};

/// Channels for some inputs, PD feedback for others, the rest zero.
class ScheduledInputs : public InputSchedule {
 public:
  /// PD feedback u = -kp (q[coordinate] - target) - kd qd[coordinate].
  struct Feedback {
    int input, coordinate;
    double kp, kd, target;
  };
  /// Throws Error naming the input for breakpoints that do not increase,
  /// tables that do not match them or span more than their period.
  ScheduledInputs(const Model& model, std::vector<InputChannel> channels, std::vector<Feedback> feedback = {});
  using InputSchedule::evaluate;
  void evaluate(double t, const Model& model, const Data& data, double* u) const override;
  /// The value of channel k at x (time or coordinate).
  double channel_value(size_t k, double x) const;

 private:
  std::vector<InputChannel> channels_;
  std::vector<std::vector<double>> curvature_;  ///< spline second derivatives at the breaks
  std::vector<Feedback> feedback_;
};

/// Feedback linearisation: the minimum-norm inputs u = G^+ (v - f) (G = M_r^-1
/// B_r, f = M_r^-1 F_r) that give the independent coordinates the
/// accelerations v = qdd_ref - kd (qd - qd_ref) - kp (q - q_ref), for a
/// reference (q_ref, qd_ref, qdd_ref)(t) in the independent coordinates.
/// It reads the reduced matrices of the Data it is given, which the
/// Simulator evaluates at the current state before the inputs. Throws Error
/// where G has rank below ni (the accelerations cannot all be set), and for
/// models without reduced kernels.
class FeedbackLinearization : public InputSchedule {
 public:
  struct Reference {
    Eigen::VectorXd q, qd, qdd;  ///< ni each
  };
  using ReferenceFunction = std::function<void(double t, Reference& reference)>;
  /// kp, kd: ni gains (1/s^2, 1/s) on the tracking errors.
  FeedbackLinearization(const Model& model, ReferenceFunction reference, Eigen::VectorXd kp, Eigen::VectorXd kd);
  using InputSchedule::evaluate;
  void evaluate(double t, const Model& model, const Data& data, double* u) const override;

 private:
  ReferenceFunction reference_;
  Eigen::VectorXd kp_, kd_;
  mutable Reference r_;
  mutable Eigen::VectorXd v_;
  mutable Eigen::MatrixXd g_;
};

/// u from a C++ callback.
class CallbackInputs : public InputSchedule {
 public:
  using Function = std::function<void(double t, const Model&, const Data&, double* u)>;
  explicit CallbackInputs(Function f) : f_(std::move(f)) {}
  using InputSchedule::evaluate;
  void evaluate(double t, const Model& model, const Data& data, double* u) const override { f_(t, model, data, u); }

 private:
  Function f_;
};

/// A coordinate or output reaching a value.
struct Event {
  enum class Source { kCoordinate, kOutput };
  std::string name;
  Source source = Source::kCoordinate;
  int index = 0;       ///< into q or the outputs
  double value = 0;    ///< rad, m or the output's unit
  int direction = 0;   ///< +1 rising only, -1 falling only, 0 both
  bool terminal = true;
};

struct SimulationOptions {
  double rtol = 1e-8;
  double atol = 1e-10;
  double max_step = 0;  ///< s; 0: no limit
  long max_steps = 200000;
};

struct EventRecord {
  int event;  ///< index into the simulator's events
  double t;
};

class Simulator {
 public:
  /// Throws Error for tolerances <= 0. The simulator keeps a copy of
  /// `model` (a pointer and the parameter values), so a temporary such as
  /// model.with_parameter(...) is safe; `inputs` must outlive it.
  Simulator(const Model& model, const InputSchedule& inputs, SimulationOptions options = {});
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  void set_events(std::vector<Event> events);
  const std::vector<Event>& events() const { return events_; }

  /// Starts at time t0 from the independent coordinates and rates (ni each);
  /// the loops are closed by assemble() and the dependent rates follow.
  void reset(double t0, const double* q_independent, const double* qd_independent);
  /// The same with the sizes checked (ni each; Error otherwise).
  void reset(double t0, std::span<const double> q_independent, std::span<const double> qd_independent);
  /// The same from a full, consistent state already in data(): keeps its
  /// branch (for a second run continuing the first).
  void reset_from_data(double t0);

  /// Called with the time and the full state (q, qd, qdd, u, energies are
  /// not computed: call compute_energy or compute_outputs as needed).
  using Observer = std::function<void(double t, Data& data)>;

  /// Integrates until t_end or a terminal event. `observe` is called at t0,
  /// at every multiple of `interval` (0: every internal step), at events and
  /// at the end. Returns the time reached. Throws Error naming the time and
  /// state when the dynamics fail (a loop cannot close, a singular
  /// configuration) or CVODE gives up.
  double run(double t_end, double interval, const Observer& observe);

  double time() const { return t_; }
  const Model& model() const { return model_; }
  Data& data() { return data_; }
  /// Work done by the inputs and passive loads since reset (J), the muscles'
  /// included.
  double work() const;
  /// Work done by the muscles on the skeleton since reset (J): the integral
  /// of the musculotendon powers -F_T dL/dt (0 without muscles).
  double muscle_work() const;
  /// Replaces the muscle states (biodyn/muscle.hpp: activations, then the
  /// normalised tendon forces of the compliant muscles) at the current time;
  /// reset starts them at the excitations and the static equilibrium.
  /// Throws Error for a size other than muscle::num_states.
  void set_muscle_states(std::span<const double> states);
  const std::vector<EventRecord>& fired() const { return fired_; }
  long steps() const;
  long rhs_evaluations() const;

 private:
  struct Impl;
  friend struct SimulatorAccess;  // the CVODE callbacks
  // Sets data_ from the integrator state y (closing the loops), evaluates
  // the inputs and the dynamics; the power of inputs and loads into power_.
  void evaluate(double t, const double* y);
  void evaluate_muscles(const double* y);
  double power_ = 0;
  // Muscles: the state holds [q_ind, qd_ind, work, muscle work, muscle
  // states] (the last two only with muscles), from muscle_offset_ on.
  int muscle_offset_ = 0;
  double muscle_power_ = 0;
  Eigen::VectorXd muscle_rates_;
  bool predictor_ready_ = false;  ///< data_.velocity_map belongs to data_.q

  const Model model_;  ///< a copy: the caller's may be a temporary
  const InputSchedule& inputs_;
  SimulationOptions options_;
  Data data_;
  Eigen::VectorXd accepted_q_;  ///< coordinates at the last accepted step, for error messages
  std::vector<Event> events_;
  std::vector<EventRecord> fired_;
  bool outputs_needed_ = false;
  bool events_on_state_ = false;       ///< all events on independent coordinates
  std::vector<int> event_state_index_;  ///< their positions in the state
  double t_ = 0;
  std::string failure_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace biodyn
