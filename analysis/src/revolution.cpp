#include "biodyn/analysis/revolution.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#if BIODYN_HAVE_NLOPT
#include <nlopt.hpp>
#endif

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/analysis/cycling.hpp"
#include "biodyn/analysis/nlopt_status.hpp"
#include "biodyn/analysis/report.hpp"

namespace biodyn::studies {
namespace {

constexpr double kTwoPi = 2 * kPi;
// Windows narrower than this (or this close to a whole turn) are constant:
// the schedule has no breakpoints to order.
constexpr double kDegenerateWindow = 1e-9;  // rad
// Restarts per run: a revolution crosses at most 8 switches; a crank that
// rocks back and forth across one is stopped here or by the time limit.
constexpr int kMaxSegments = 200;
// A crank held at a switch crosses it ever faster: this many segments in a
// row shorter than kShortSegment end the run as stalled.
constexpr int kStalledSegments = 5;
constexpr double kShortSegment = 1e-6;  // s
// A start this close to a switch is on it.
constexpr double kOnSwitch = 1e-9;  // rad

// Into [0, 2 pi) (also wrap_turn).
double wrap(double angle) { return angle - kTwoPi * std::floor(angle / kTwoPi); }

// The channel of one input: `shift` (rad) moves a window, `sign` flips the
// torque (the right leg's two conventions); a single switch is never shifted.
InputChannel joint_channel(int input, int crank_q, const Joint& j, double shift, double sign, double torque) {
  InputChannel c;
  c.input = input;
  c.variable = InputChannel::Variable::kCoordinate;
  c.coordinate = crank_q;
  c.shape = InputChannel::Shape::kPiecewiseConstant;
  if (!j.periodic) {
    // Two values need two breakpoints; the first lies out of reach, so the
    // first value holds everywhere below theta_s.
    c.breaks = {j.theta_s - 1e6, j.theta_s};
    c.values = {sign * j.before * torque, -sign * j.before * torque};
    return c;
  }
  c.period = kTwoPi;
  const double width = j.off - j.on;
  if (width <= kDegenerateWindow) {
    c.breaks = {j.on + shift};
    c.values = {-sign * torque};
  } else if (width >= kTwoPi - kDegenerateWindow) {
    c.breaks = {j.on + shift};
    c.values = {sign * torque};
  } else {
    c.breaks = {j.on + shift, j.off + shift};
    c.values = {sign * torque, -sign * torque};
  }
  return c;
}

#if BIODYN_HAVE_NLOPT
struct SearchContext {
  const Objective* f;
  Minimum* best;
  std::string failure;
};

double search_objective(unsigned n, const double* x, double*, void* context) {
  auto& c = *static_cast<SearchContext*>(context);
  const std::vector<double> v(x, x + n);
  double value;
  try {
    value = (*c.f)(v);
  } catch (const std::exception& e) {
    // NLopt would swallow the message: keep it and stop.
    c.failure = e.what();
    throw nlopt::forced_stop();
  }
  ++c.best->evaluations;
  if (value < c.best->value) c.best->value = value, c.best->x = v;
  return value;
}
#endif

std::string sign_text(double v) { return v > 0 ? "+" : "-"; }

}  // namespace

double wrap_turn(double angle) { return wrap(angle); }
double first_at_or_after(double angle, double from) { return from + wrap(angle - from); }

// As the extremal_angles study: a sweep of the crank samples the rates
// d(angle)/d(theta4) from the velocity map, and each sign change is refined
// by TOMS 748 with the loops closed from the sample before it.
TurningPoints turning_points(const Model& model) {
  constexpr int kSteps = 360;
  const int crank_q = model.coordinate_index("theta4");
  const int theta1 = model.coordinate_index("theta1_l"), theta2 = model.coordinate_index("theta2_l");
  Data data(model);
  // Rates of theta1_l and of the knee angle theta1_l + pi - theta2_l, per
  // unit crank rate, at data.q (consistent).
  auto rates = [&]() {
    data.qd.setZero();
    data.qd[crank_q] = 1.0;
    solve_velocities(model, data);
    return std::array<double, 2>{data.qd[theta1], data.qd[theta1] - data.qd[theta2]};
  };
  std::vector<Eigen::VectorXd> samples(kSteps + 1);
  std::vector<std::array<double, 2>> sampled(kSteps + 1);
  sweep_crank(model, data, Eigen::VectorXd::Zero(1), kSteps, kTwoPi, [&](int step, double) {
    samples[step] = data.q;
    sampled[step] = rates();
  });
  double found[2][2];  // [hip, knee][min, max]
  const char* const names[2] = {"theta1_l", "the knee angle"};
  for (int k = 0; k < 2; ++k) {
    int minima = 0, maxima = 0;
    for (int i = 0; i < kSteps; ++i) {
      const double a = sampled[i][k], b = sampled[i + 1][k];
      if ((a < 0) == (b < 0)) continue;
      const bool minimum = a < 0;  // the angle stops falling and rises
      const double lo = kTwoPi * i / kSteps, hi = kTwoPi * (i + 1) / kSteps;
      const double crank = refine_root(
          [&](double theta4) {
            data.q = samples[i];
            data.q[crank_q] = theta4;
            try {
              solve_positions(model, data);
            } catch (const Error& e) {
              throw Error("learning: " + at_crank_angle(model, theta4, e));
            }
            return rates()[k];
          },
          lo, hi, a, b, 1e-12);
      found[k][minimum ? 0 : 1] = wrap(crank);
      ++(minimum ? minima : maxima);
    }
    if (minima != 1 || maxima != 1)
      throw Error("learning: " + std::string(names[k]) + " has " + std::to_string(minima) + " minima and " +
                  std::to_string(maxima) + " maxima over a revolution" +
                  (model.changed_parameters().empty() ? "" : " with " + model.changed_parameters()) +
                  "; the switch rule needs one of each");
  }
  return {found[0][0], found[0][1], found[1][0], found[1][1]};
}

namespace {

// The four hip and knee channels of a schedule (the right leg shifted or
// opposite).
std::vector<InputChannel> schedule_channels(const Model& model, const Schedule& schedule, double torque) {
  const int crank_q = model.coordinate_index("theta4");
  const bool shifted = schedule.right == RightLeg::kShifted;
  if (shifted && !(schedule.hip.periodic && schedule.knee.periodic))
    throw Error("learning: a single switch cannot be shifted half a turn for the right leg");
  const double right_shift = shifted ? kPi : 0.0, right_sign = shifted ? 1.0 : -1.0;
  return {joint_channel(model.input_index("u_hl"), crank_q, schedule.hip, 0.0, 1.0, torque),
          joint_channel(model.input_index("u_hr"), crank_q, schedule.hip, right_shift, right_sign, torque),
          joint_channel(model.input_index("u_kl"), crank_q, schedule.knee, 0.0, 1.0, torque),
          joint_channel(model.input_index("u_kr"), crank_q, schedule.knee, right_shift, right_sign, torque)};
}

// The switch angles of the channels: periodic (mod 2 pi) and single (absolute).
struct SwitchAngles {
  std::vector<double> periodic, single;
  explicit SwitchAngles(const std::vector<InputChannel>& channels) {
    for (const auto& c : channels) {
      if (c.period > 0 && c.breaks.size() > 1)
        for (double b : c.breaks) periodic.push_back(wrap(b));
      if (c.period == 0) single.push_back(c.breaks.back());
    }
  }
  // The switch angles beyond x, strictly, one either way (+-infinity if none).
  double above(double x) const {
    double best = INFINITY;
    for (double s : periodic) {
      const double w = wrap(s - x);
      best = std::min(best, x + (w > 0 ? w : kTwoPi));
    }
    for (double s : single)
      if (s > x) best = std::min(best, s);
    return best;
  }
  double below(double x) const {
    double best = -INFINITY;
    for (double s : periodic) {
      const double w = wrap(x - s);
      best = std::max(best, x - (w > 0 ? w : kTwoPi));
    }
    for (double s : single)
      if (s < x) best = std::max(best, s);
    return best;
  }
  // The switch within kOnSwitch of `start`, or NaN.
  double on(double start) const {
    double on_switch = NAN;
    for (double s : periodic)
      if (std::abs(std::remainder(s - start, kTwoPi)) < kOnSwitch) on_switch = start + std::remainder(s - start, kTwoPi);
    for (double s : single)
      if (std::abs(s - start) < kOnSwitch) on_switch = s;
    return on_switch;
  }
};

}  // namespace

namespace {

// The inputs of the run in progress: the Simulator keeps a reference to its
// inputs, so each run's schedule is swapped in here.
class CurrentInputs : public InputSchedule {
 public:
  using InputSchedule::evaluate;
  void evaluate(double t, const Model& model, const Data& data, double* u) const override {
    inputs_->evaluate(t, model, data, u);
  }
  void set(const InputSchedule& inputs) { inputs_ = &inputs; }

 private:
  const InputSchedule* inputs_ = nullptr;
};

// The crank turned back (RunOptions::stop_when_turned_back): thrown by the
// observer to end Simulator::run at that step.
struct TurnedBack {};

}  // namespace

struct Revolver::Impl {
  explicit Impl(const Model& m) : model(m) {}
  const Model model;  // a copy, as the Simulator's
  CurrentInputs inputs;
  std::map<double, std::unique_ptr<Simulator>> simulators;  // by rtol
  // The last start: its independent coordinates and every coordinate with
  // the loops closed (assemble is deterministic, so reusing it changes nothing).
  Eigen::VectorXd assembled_from, assembled;

  Simulator& simulator(double rtol) {
    auto& sim = simulators[rtol];
    if (!sim) sim = std::make_unique<Simulator>(model, inputs, SimulationOptions{rtol, rtol * 1e-2});
    return *sim;
  }
  // From rest at the independent coordinates q0.
  void start(Simulator& sim, const Eigen::VectorXd& q0) {
    if (assembled_from.size() != q0.size() || assembled_from != q0) {
      const Eigen::VectorXd rest = Eigen::VectorXd::Zero(q0.size());
      assembled_from.resize(0);  // until the loops have closed
      sim.reset(0.0, q0.data(), rest.data());
      assembled_from = q0;
      assembled = sim.data().q;
      return;
    }
    sim.data().q = assembled;
    sim.data().qd.setZero();
    sim.reset_from_data(0.0);
  }
};

Revolver::Revolver(const Model& model) : impl_(std::make_unique<Impl>(model)) {}
Revolver::~Revolver() = default;
const Model& Revolver::model() const { return impl_->model; }

Revolution revolve_from(const Model& model, const Schedule& schedule, const Eigen::VectorXd& q0,
                        const std::vector<ScheduledInputs::Feedback>& feedback, const RunOptions& options,
                        std::vector<Sample>* trajectory) {
  return Revolver(model).revolve_from(schedule, q0, feedback, options, trajectory);
}

Revolution Revolver::revolve(const Schedule& schedule, double start, const RunOptions& options,
                             std::vector<Sample>* trajectory) {
  return revolve_from(schedule, Eigen::VectorXd::Constant(1, start), {}, options, trajectory);
}

// The integration loop keeps its restart state (the switches watched either
// way, the run of short segments) in one place, so it stays one function.
Revolution Revolver::revolve_from(const Schedule& schedule, const Eigen::VectorXd& q0,
                                  const std::vector<ScheduledInputs::Feedback>& feedback, const RunOptions& options,
                                  std::vector<Sample>* trajectory) {
  const Model& model = impl_->model;
  const int crank_q = model.coordinate_index("theta4");
  const int crank_position = model.independent_position("theta4");
  const double start = q0[crank_position];
  const std::vector<InputChannel> channels = schedule_channels(model, schedule, options.torque);
  const SwitchAngles switches(channels);
  const ScheduledInputs inputs(model, channels, feedback);
  impl_->inputs.set(inputs);
  Simulator& sim = impl_->simulator(options.rtol);
  impl_->start(sim, q0);
  const auto switch_above = [&](double x) { return switches.above(x); };
  const auto switch_below = [&](double x) { return switches.below(x); };
  Revolution r;
  r.reached = start;
  // The switches watched in the first segment; afterwards the one just
  // crossed is watched behind the crank (it may come back over it) and the
  // next beyond it ahead. Switches closer together than kOnSwitch count as one.
  double next = switch_above(start), previous = switch_below(start);
  const double on_switch = switches.on(start);
  if (!std::isnan(on_switch)) {
    // From rest on a switch whose torques push the crank back onto it from
    // both sides, it stays there (a sliding mode, which an integrator would
    // chatter through at ever smaller steps); otherwise it leaves the way its
    // acceleration points.
    Data probe = sim.data();
    auto acceleration = [&](double offset) {
      probe.q[crank_q] = start + offset;  // the schedules read only the crank angle
      inputs.evaluate(0.0, model, probe, probe.u.data());
      probe.q[crank_q] = start;
      forward_dynamics(model, probe);
      return probe.qdd_independent[crank_position];
    };
    const double above = acceleration(+2 * kOnSwitch), below = acceleration(-2 * kOnSwitch);
    r.stalled = above < 0 && below > 0;
    if (r.stalled) return r;
    if (above >= 0) {
      previous = on_switch;
      next = switch_above(on_switch + kOnSwitch);
    } else {
      next = on_switch;
      previous = switch_below(on_switch - kOnSwitch);
    }
  }
  const int num_segments = model.num_segments();
  auto total_energy = [&](Data& data) {
    compute_energy(model, data);
    return data.energy[2 * num_segments + 2];
  };
  const double energy0 = total_energy(sim.data());
  double work = 0;
  const double goal = start + kTwoPi;
  int short_segments = 0;  // in a row
  const auto observe = [&](double t, Data& data) {
    r.reached = std::max(r.reached, data.q[crank_q]);
    if (options.stop_when_turned_back && t > 0 && !(data.qd[crank_q] > 0)) throw TurnedBack{};
    if (trajectory)
      trajectory->push_back(
          {t, data.q[crank_q], data.qd[crank_q], std::vector<double>(data.u.data(), data.u.data() + data.u.size()), data.q});
  };
  while (true) {
    std::vector<Event> events = {{"revolution", Event::Source::kCoordinate, crank_q, goal, +1, true}};
    const int next_event = std::isfinite(next) ? static_cast<int>(events.size()) : -1;
    if (next_event >= 0) events.push_back({"next switch", Event::Source::kCoordinate, crank_q, next, +1, true});
    const int previous_event = std::isfinite(previous) ? static_cast<int>(events.size()) : -1;
    if (previous_event >= 0)
      events.push_back({"previous switch", Event::Source::kCoordinate, crank_q, previous, -1, true});
    sim.set_events(std::move(events));
    if (r.segments > 0) sim.reset_from_data(r.time);  // a fresh start past the discontinuity
    ++r.segments;
    const double segment_start = r.time;
    try {
      r.time = sim.run(options.time_limit, 0.0, observe);
    } catch (const Error&) {
      if (!options.tolerate_failures) throw;
      // A search can propose anything: a run CVODE gives up on counts as
      // not finishing, from where it got to.
      r.failed = true;
      break;
    } catch (const TurnedBack&) {
      r.time = sim.time();
      r.turned_back = true;
      work += sim.work();
      break;
    }
    work += sim.work();
    // Torques that push the crank back toward a switch from both sides hold
    // it there (a sliding mode): ever shorter segments that never end.
    short_segments = r.time - segment_start < kShortSegment ? short_segments + 1 : 0;
    const auto& fired = sim.fired();
    const auto has = [&](int event) {
      return std::any_of(fired.begin(), fired.end(), [event](const EventRecord& e) { return e.event == event; });
    };
    const bool done = has(0);
    if (done || fired.empty() || r.time >= options.time_limit || r.segments >= kMaxSegments ||
        short_segments >= kStalledSegments) {
      r.completed = done;
      r.stalled = short_segments >= kStalledSegments;
      break;
    }
    if (has(next_event)) {
      previous = next;
      next = switch_above(previous + kOnSwitch);
    } else {
      next = previous;
      previous = switch_below(next - kOnSwitch);
    }
  }
  r.work = work;
  r.energy_residual = total_energy(sim.data()) - energy0 - work;
  return r;
}

// bicycle_1dof: from rest at the crank angle `start` (rad).
Revolution revolve(const Model& model, const Schedule& schedule, double start, const RunOptions& options,
                   std::vector<Sample>* trajectory) {
  return Revolver(model).revolve(schedule, start, options, trajectory);
}

// A table's status cell: "completed", or why not and how far the crank got
// from `start` (rad); the time cell beside it is then empty.
std::string status_text(const Revolution& r, double start) {
  if (r.completed) return "completed";
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s after %.1f deg",
                r.failed ? "integration failed" : r.stalled ? "stalled" : r.turned_back ? "turned back" : "time limit",
                (r.reached - start) * 180 / kPi);
  return buf;
}

// The objective: the revolution time, or, for a run that does not finish in
// the time limit, the limit plus 1 s per radian still to go, so a search
// is led toward schedules that get further.
double cost(const Revolution& r, double start, const RunOptions& options) {
  return r.completed ? r.time : options.time_limit + (start + kTwoPi - r.reached);
}

Minimum minimize(const Objective& f, const std::vector<double>& x0, const std::vector<double>& lower,
                 const std::vector<double>& upper, double step, int max_evaluations) {
#if BIODYN_HAVE_NLOPT
  Minimum best;
  SearchContext context{&f, &best, ""};
  nlopt::opt opt(nlopt::LN_BOBYQA, static_cast<unsigned>(x0.size()));
  opt.set_min_objective(search_objective, &context);
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
  opt.set_initial_step(step);
  opt.set_xtol_abs(rad(1e-4));
  opt.set_maxeval(max_evaluations);
  std::vector<double> x = x0;
  for (size_t k = 0; k < x.size(); ++k) x[k] = std::clamp(x[k], lower[k], upper[k]);
  double value;
  try {
    best.status = run_nlopt(opt, x, value);  // the best point so far is kept, whatever stopped the search
  } catch (const nlopt::forced_stop&) {
    throw Error("learning: " + context.failure);
  }
  return best;
#else
  (void)f, (void)x0, (void)lower, (void)upper, (void)step, (void)max_evaluations;
  throw Error("study learning needs NLopt (install libnlopt-cxx-dev and reconfigure)");
#endif
}

nlohmann::ordered_json joint_json(const Joint& j) {
  nlohmann::ordered_json out;
  if (j.periodic) {
    out["extension_from"] = wrap(j.on);
    out["extension_to"] = wrap(j.off);
  } else {
    out["switch"] = wrap(j.theta_s);
    out["before"] = sign_text(j.before);
  }
  return out;
}

Joint joint_option(const StudyArgs& args, const std::string& joint, double start_deg) {
  const auto has = [&](const char* suffix) { return args.options.count(joint + suffix) > 0; };
  const auto value = [&](const char* suffix) { return option(args, joint + suffix, 0); };
  const bool as_window = has("_on") || has("_off"), as_switch = has("_switch") || has("_before");
  if (as_window && as_switch)
    throw Error("learning: give " + joint + "_on and " + joint + "_off (a window) or " + joint + "_switch and " + joint +
                "_before (one switch), not both");
  if (as_window) {
    if (!has("_on") || !has("_off")) throw Error("learning: " + joint + "_on and " + joint + "_off go together");
    const double on = value("_on"), off = value("_off");
    if (!(off > on && off - on <= 360))
      throw Error("learning: switch angles out of order: " + joint + "_off = " + number(off) + " deg must be after " +
                  joint + "_on = " + number(on) + " deg and at most 360 deg after it");
    return window(rad(on), rad(off));
  }
  if (as_switch) {
    if (!has("_switch") || !has("_before"))
      throw Error("learning: " + joint + "_switch and " + joint + "_before go together");
    const double at = value("_switch"), before = value("_before");
    if (before != 1 && before != -1)
      throw Error("learning: " + joint + "_before must be +1 or -1 (the torque before the switch, in units of the bound; got " +
                  number(before) + ")");
    if (!(at >= start_deg && at <= start_deg + 360))
      throw Error("learning: switch angles out of order: " + joint + "_switch = " + number(at) +
                  " deg must lie from start = " + number(start_deg) + " deg to start + 360 deg");
    return single_switch(rad(at), static_cast<int>(before));
  }
  throw Error("learning: a schedule needs " + joint + "_on and " + joint + "_off, or " + joint + "_switch and " + joint +
              "_before (deg; biodyn studies lists the options)");
}

nlohmann::ordered_json revolution_json(const Revolution& r) {
  nlohmann::ordered_json j;
  j["completed"] = r.completed;
  j["time"] = r.time;
  j["reached"] = r.reached;
  j["work"] = r.work;
  j["energy_residual"] = r.energy_residual;
  j["segments"] = r.segments;
  return j;
}

std::map<std::string, std::string> revolution_units() {
  return {{"theta4_0", "rad"},  {"extension_from", "rad"}, {"extension_to", "rad"},  {"switch", "rad"},
          {"time", "s"},        {"search_time", "s"},      {"work", "J"},            {"energy_residual", "J"},
          {"reached", "rad"},   {"perturbation_1deg_min_change", "s"},               {"torque", "N m"},
          {"rtol", "1"},        {"search_rtol", "1"},      {"final_rtol", "1"},      {"wall_time", "s"}};
}

RunOptions search_options(const RunOptions& final) {
  RunOptions search = final;
  search.rtol = std::max(final.rtol, 1e-8);
  search.tolerate_failures = true;
  search.stop_when_turned_back = true;
  return search;
}

RunOptions final_options(const StudyArgs& args, const std::string& study, double torque, double time_limit) {
  RunOptions final;
  final.torque = option(args, "torque", torque);
  final.time_limit = option(args, "time_limit", time_limit);
  final.rtol = option(args, "rtol", 1e-10);
  if (!(final.torque > 0) || !std::isfinite(final.torque))
    throw Error(study + ": torque must be positive (got " + number(final.torque) + " N m)");
  if (!(final.time_limit > 0) || !std::isfinite(final.time_limit))
    throw Error(study + ": time_limit must be positive (got " + number(final.time_limit) + " s)");
  if (!(final.rtol >= 1e-13 && final.rtol <= 1e-4))
    throw Error(study + ": rtol must be from 1e-13 to 1e-4 (got " + number(final.rtol) + ")");
  return final;
}

}  // namespace biodyn::studies
