// Time integration of a model with SUNDIALS: the state is the independent
// coordinates and their rates plus the work done by the inputs and passive
// loads (and, with the Runge-Kutta integrator, the dependent coordinates,
// integrated with the velocity map and projected onto the loops after every
// accepted step); inputs come from schedules, and events (a coordinate or
// output reaching a value) are located by the integrator's rootfinding.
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

/// The integrator (docs/simulation.md):
/// - kAdams: CVODE's variable-order Adams method with fixed-point iteration;
///   the loops are closed by Newton at every right-hand side.
/// - kRungeKutta: ARKODE's explicit Verner 8-stage 6(5) pair; a model
///   with reduced kernels integrates its dependent coordinates with the
///   velocity map (one kernel call per right-hand side) and projects them
///   onto the loops after every accepted step. Far less work per step for
///   systems of a few states.
enum class Integrator { kAdams, kRungeKutta };

struct SimulationOptions {
  double rtol = 1e-8;
  double atol = 1e-10;
  double max_step = 0;  ///< s; 0: no limit
  long max_steps = 200000;
  Integrator integrator = Integrator::kAdams;
};

/// "adams" or "runge-kutta" (the CLI's --integrator); parse_integrator is
/// its inverse and throws Error naming the value otherwise.
const char* integrator_name(Integrator integrator);
Integrator parse_integrator(const std::string& name);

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
  const SimulationOptions& options() const { return options_; }
  long steps() const;
  long rhs_evaluations() const;
  /// Newton solves of the loops since reset: at every right-hand side
  /// (kAdams) or after every accepted step and at events on outputs
  /// (kRungeKutta).
  long loop_solves() const { return loop_solves_; }
  /// The largest correction of the projection onto the loops since reset,
  /// in units of the error weights rtol |q| + atol (kRungeKutta; 0
  /// otherwise). A step whose correction exceeds kProjectionLimit fails.
  double largest_projection() const { return largest_projection_; }
  static constexpr double kProjectionLimit = 100.0;

  /// Where the integrator's state vector keeps what (offsets into it; -1:
  /// not in the state). The one place that sizes the state.
  struct StateLayout {
    int q_independent = 0;  ///< ni coordinates
    int qd_independent = 0; ///< ni rates
    int work = 0;           ///< 1: the work of the inputs and passive loads
    int q_dependent = -1;   ///< nd coordinates (kRungeKutta with reduced kernels)
    int muscle_work = -1;   ///< 1: the muscles' work on the skeleton (models with muscles)
    int muscle_states = -1; ///< muscle::num_states: activations, then compliant tendons' forces
    int size = 0;
  };
  const StateLayout& layout() const { return layout_; }

 private:
  struct Impl;
  friend struct SimulatorAccess;  // the CVODE callbacks
  // Sets data_ from the integrator state y, closing the loops by Newton
  // (always when the dependent coordinates are not in the state; with
  // `close` from their integrated values otherwise), evaluates the inputs
  // and the dynamics; the power of inputs and loads into power_.
  void evaluate(double t, const double* y, bool close = true);
  // With muscles: their forces and state rates from y (and the excitations
  // just evaluated into data_.u); the tendon forces into data_.u for the
  // dynamics (evaluate puts the excitations back afterwards).
  void evaluate_muscles(const double* y);
  double muscle_power_ = 0;
  Eigen::VectorXd muscle_rates_;
  // Copies y's coordinates into data_.q and closes the loops.
  void close_loops(const double* y);
  // After an accepted Runge-Kutta step: the dependent coordinates of y
  // projected onto the loops (Error when the correction exceeds the
  // tolerances: the velocity map was integrated through a singularity).
  void project(double t, double* y);
  // kRungeKutta: the time of the event found by ARKODE's rootfinding made
  // as accurate as the steps (t_ and the state there).
  void refine_event(int event);
  double power_ = 0;
  long loop_solves_ = 0;
  double largest_projection_ = 0.0;
  StateLayout layout_;
  bool predictor_ready_ = false;  ///< data_.velocity_map belongs to data_.q

  const Model model_;  ///< a copy: the caller's may be a temporary
  const InputSchedule& inputs_;
  SimulationOptions options_;
  Data data_;
  Eigen::VectorXd accepted_q_;  ///< coordinates at the last accepted step, for error messages
  Eigen::VectorXd accepted_y_;  ///< the integrator state there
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
