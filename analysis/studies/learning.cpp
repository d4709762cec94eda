// Learning to pedal (seed 001, sections 2.3 and 2.4, Appendix C): minimum
// time for one revolution of bicycle_1dof from rest with bang-bang hip and
// knee torques of +-U, switched by crank angle.
//
// Why bang-bang at the extremal angles is the optimum: with one degree of
// freedom the kinetic energy at a crank angle is the work done so far minus
// the rise in potential energy, and the crank rate there is
// sqrt(2 T / M_r(theta4)). The torques' work per unit crank angle is
// sum u_j d(c_j)/d(theta4), c_j the angle u_j is conjugate to (theta1 for a
// hip, the knee angle for a knee; shared/spec/models.md section 2), so
// u_j = U sign(d c_j / d theta4) maximises the energy, hence the rate, at
// every crank angle, and minimises the time to any later angle while the
// crank turns forward. A hip torque therefore switches where theta1 is
// extremal and a knee torque where the knee angle is (the seed's Appendix C;
// Ref. 6 had switched the hips with the knees, at pi/2 - eta and
// 3 pi/2 - eta). +U extends: it drives theta1 or the knee angle up.
//
// Schedules: each joint of the left leg either applies +U on a window
// [on, off) of the crank angle (mod 2 pi) and -U elsewhere, or switches once,
// at theta_s, from one polarity to the other. The right leg does the same
// half a turn later (its own turning points, "shifted"), or applies the
// opposite torque at the same crank angle ("opposite", the seed's convention
// for one switch).
//
// Cases (the seed's section 2.4):
//   analytic: the rule above, hip windows [theta1 min, theta1 max), knee
//     windows [knee min, knee max), right leg shifted;
//   analytic_ref6: the uncorrected rule of Ref. 6, hip windows equal to the
//     knee windows;
//   case1a: one switch per revolution at theta_s, hip and knee together (the
//     polarity before it searched too), right leg opposite;
//   case1b: hip and knee together, switched at theta_s and theta_s + 180 deg,
//     the legs in antiphase (the other reading of the seed's Case 1);
//   case2: one switch each for hip and knee, polarities searched, right leg
//     opposite;
//   case3: two switches each for hip and knee (windows), right leg shifted;
//   case3_opposite: the same with the right leg opposite.
//
// Each revolution is integrated by the Simulator with the inputs from
// ScheduledInputs (piecewise constant in theta4) and a terminal event at
// theta4_0 + 2 pi. CVODE is restarted at every switch (terminal events at
// the nearest switch angles either way), so each stretch it integrates is
// smooth and the revolution time is a smooth function of the switch angles,
// which the derivative-free optimiser (NLopt BOBYQA) needs.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#if BIODYN_HAVE_NLOPT
#include <nlopt.hpp>
#endif

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/io.hpp"
#include "biodyn/simulate.hpp"
#include "biodyn/analysis/cycling.hpp"
#include "biodyn/analysis/nlopt_status.hpp"
#include "biodyn/analysis/study.hpp"

namespace biodyn::studies {
namespace {

constexpr double kPi = 3.14159265358979323846;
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

std::string number(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Into [0, 2 pi).
double wrap(double angle) { return angle - kTwoPi * std::floor(angle / kTwoPi); }
// angle + 2 pi k, the smallest such value >= from.
double first_at_or_after(double angle, double from) { return from + wrap(angle - from); }

// ----- where the joints of the left leg turn ----------------------------------

// Crank angles (rad, in [0, 2 pi)) where theta1_l and the knee angle of the
// left leg are extremal; the right leg's are these plus pi.
struct TurningPoints {
  double hip_min, hip_max;
  double knee_min, knee_max;
};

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

// ----- schedules and one revolution ----------------------------------------

// One joint's torque against the crank angle, in units of the bound U:
// periodic, +1 on the window [on, off) (mod 2 pi) and -1 elsewhere; or one
// switch at theta_s from `before` to -`before`, not periodic, as the seed
// writes it ("U1 for theta4 <= theta_s, U2 for theta4 > theta_s"), so a crank
// that rolls back below its start keeps U1 and meets no second switch there.
struct Joint {
  bool periodic = true;
  double on = 0, off = 0;  // rad, periodic: on <= off <= on + 2 pi
  double theta_s = 0;      // rad, one switch
  int before = +1;
};

Joint window(double on, double off) { return {true, on, off, 0.0, +1}; }
Joint single_switch(double theta_s, int before) { return {false, 0.0, 0.0, theta_s, before}; }

// The right leg does what the left does half a turn later (its own turning
// points), or the opposite of the left at the same crank angle (the seed's
// convention for a single switch, and identical to "shifted" for a window
// of exactly half a turn).
enum class RightLeg { kShifted, kOpposite };

struct Schedule {
  Joint hip, knee;  // the left leg's
  RightLeg right = RightLeg::kShifted;
};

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

struct Sample {
  double t, theta4, rate;  // s, rad, rad/s
  std::vector<double> u;   // every input, in the model's order (N m)
  Eigen::VectorXd q;       // every coordinate (rad)
};

struct Revolution {
  bool completed = false;
  double time = 0;             // s: to theta4_0 + 2 pi, or where the run stopped
  double reached = 0;          // rad: the largest crank angle reached
  double work = 0;             // J: of the torques
  double energy_residual = 0;  // J: E(end) - E(0) - work
  int segments = 0;            // integrations between switches
  bool stalled = false;        // held at a switch
  bool failed = false;         // the integration gave up (searches only)
};

struct RunOptions {
  double torque = 20;     // N m
  double rtol = 1e-8;
  double time_limit = 2;  // s
  bool tolerate_failures = false;
};

// The time for one revolution from rest at the independent coordinates
// `q0` (rad; the crank angle theta4 among them), with the hip and knee
// torques from `schedule` and the inputs in `feedback` (the ankles of
// bicycle_3dof) from PD feedback. `trajectory`, if given, receives every
// internal step.
Revolution revolve_from(const Model& model, const Schedule& schedule, const Eigen::VectorXd& q0,
                        const std::vector<ScheduledInputs::Feedback>& feedback, const RunOptions& options,
                        std::vector<Sample>* trajectory = nullptr) {
  const int crank_q = model.coordinate_index("theta4");
  const int crank_position = model.independent_position("theta4");
  const double start = q0[crank_position];
  const bool shifted = schedule.right == RightLeg::kShifted;
  if (shifted && !(schedule.hip.periodic && schedule.knee.periodic))
    throw Error("learning: a single switch cannot be shifted half a turn for the right leg");
  const double right_shift = shifted ? kPi : 0.0, right_sign = shifted ? 1.0 : -1.0;
  const std::vector<InputChannel> channels = {
      joint_channel(model.input_index("u_hl"), crank_q, schedule.hip, 0.0, 1.0, options.torque),
      joint_channel(model.input_index("u_hr"), crank_q, schedule.hip, right_shift, right_sign, options.torque),
      joint_channel(model.input_index("u_kl"), crank_q, schedule.knee, 0.0, 1.0, options.torque),
      joint_channel(model.input_index("u_kr"), crank_q, schedule.knee, right_shift, right_sign, options.torque)};
  std::vector<double> periodic_switches, switches;  // mod 2 pi; absolute
  for (const auto& c : channels) {
    if (c.period > 0 && c.breaks.size() > 1)
      for (double b : c.breaks) periodic_switches.push_back(wrap(b));
    if (c.period == 0) switches.push_back(c.breaks.back());
  }
  const ScheduledInputs inputs(model, channels, feedback);
  Simulator sim(model, inputs, {options.rtol, options.rtol * 1e-2});
  const Eigen::VectorXd rest = Eigen::VectorXd::Zero(q0.size());
  sim.reset(0.0, q0.data(), rest.data());
  // The switch angles beyond x, strictly, one either way (+-infinity if none).
  auto switch_above = [&](double x) {
    double best = INFINITY;
    for (double s : periodic_switches) {
      const double w = wrap(s - x);
      best = std::min(best, x + (w > 0 ? w : kTwoPi));
    }
    for (double s : switches)
      if (s > x) best = std::min(best, s);
    return best;
  };
  auto switch_below = [&](double x) {
    double best = -INFINITY;
    for (double s : periodic_switches) {
      const double w = wrap(x - s);
      best = std::max(best, x - (w > 0 ? w : kTwoPi));
    }
    for (double s : switches)
      if (s < x) best = std::max(best, s);
    return best;
  };
  Revolution r;
  r.reached = start;
  // The switches watched in the first segment; afterwards the one just
  // crossed is watched behind the crank (it may come back over it) and the
  // next beyond it ahead. Switches closer together than kOnSwitch count as one.
  double next = switch_above(start), previous = switch_below(start);
  double on_switch = NAN;
  for (double s : periodic_switches)
    if (std::abs(std::remainder(s - start, kTwoPi)) < kOnSwitch) on_switch = start + std::remainder(s - start, kTwoPi);
  for (double s : switches)
    if (std::abs(s - start) < kOnSwitch) on_switch = s;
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
                   std::vector<Sample>* trajectory = nullptr) {
  return revolve_from(model, schedule, Eigen::VectorXd::Constant(1, start), {}, options, trajectory);
}

// A table's status cell: "completed", or why not and how far the crank got
// from `start` (rad); the time cell beside it is then empty.
std::string status_text(const Revolution& r, double start) {
  if (r.completed) return "completed";
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s after %.1f deg", r.failed ? "integration failed" : r.stalled ? "stalled" : "time limit",
                (r.reached - start) * 180 / kPi);
  return buf;
}

// The objective: the revolution time, or, for a run that does not finish in
// the time limit, the limit plus 1 s per radian still to go, so a search
// is led toward schedules that get further.
double cost(const Revolution& r, double start, const RunOptions& options) {
  return r.completed ? r.time : options.time_limit + (start + kTwoPi - r.reached);
}

// ----- the search -------------------------------------------------------------

struct Minimum {
  std::vector<double> x;
  double value = INFINITY;
  int evaluations = 0;
  std::string status;  // NLopt's (run_nlopt)
};

using Objective = std::function<double(const std::vector<double>&)>;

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

// BOBYQA from x0 in the box [lower, upper]: derivative-free, with a
// quadratic model that suits the smooth, flat valley of the revolution time
// around its minimum. The switch angles are wanted to 1e-4 deg.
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

// ----- the cases ----------------------------------------------------------------

struct Problem {
  const Model& model;
  TurningPoints turning;
  RunOptions search, final;
};

using MakeSchedule = std::function<Schedule(const std::vector<double>&)>;

struct Result {
  std::string name;
  double start = 0;       // rad
  std::vector<double> x;  // rad, the switch angles the case searches
  std::vector<double> lower, upper;  // rad, where they may lie
  MakeSchedule make;
  Schedule schedule;
  double search_value = 0;  // s, the objective at the search tolerance
  Revolution final;         // at the final tolerance
  int evaluations = 0;         // at the search tolerance
  int polish_evaluations = 0;  // at the final tolerance
  std::string search_status = "none", polish_status = "none";  // NLopt's, of the searches that gave x
  // s: the smallest change of the revolution time when one switch angle
  // moves by +-1 deg (final tolerance); >= 0 at a local minimum.
  double perturbation = NAN;
};

double evaluate(const Problem& p, const Schedule& s, double start, const RunOptions& options) {
  return cost(revolve(p.model, s, start, options), start, options);
}

// A scan of one switch angle at lo + k spacing inside [lo, hi] (the time
// can have several local minima over a turn), then BOBYQA from the best
// within one spacing of it.
Minimum search_one(const std::function<double(double)>& f, double lo, double hi, double spacing) {
  double best_x = lo, best = INFINITY;
  int count = 0;
  for (double x = lo; x <= hi + 1e-12; x += spacing, ++count) {
    const double v = f(x);
    if (v < best) best = v, best_x = x;
  }
  Minimum m = minimize([&](const std::vector<double>& x) { return f(x[0]); }, {best_x},
                       {std::max(lo, best_x - spacing)}, {std::min(hi, best_x + spacing)}, spacing / 4, 200);
  m.evaluations += count;
  if (best < m.value) m.value = best, m.x = {best_x};
  return m;
}

// The search's optimum polished at the final tolerance, then evaluated
// there. The revolution time is flat near its minimum (a switch moved by
// 1 deg costs about 1e-6 s for case 3), and at the search tolerance the
// integration error, about 5e-8 s, leaves the angles uncertain by tenths of
// a degree; at 1e-10 that drops to hundredths.
Result finish(const Problem& p, Result r, bool polish = true) {
  if (polish) {
    RunOptions options = p.final;
    options.tolerate_failures = true;
    std::vector<double> lower, upper;
    for (size_t k = 0; k < r.x.size(); ++k) {
      lower.push_back(r.lower.empty() ? r.x[k] - rad(5) : std::max(r.lower[k], r.x[k] - rad(5)));
      upper.push_back(r.upper.empty() ? r.x[k] + rad(5) : std::min(r.upper[k], r.x[k] + rad(5)));
    }
    const Minimum m = minimize([&](const std::vector<double>& x) { return evaluate(p, r.make(x), r.start, options); },
                               r.x, lower, upper, rad(1), 100 * static_cast<int>(r.x.size()));
    r.x = m.x;
    r.polish_evaluations = m.evaluations;
    r.polish_status = m.status;
  }
  r.schedule = r.make(r.x);
  r.final = revolve(p.model, r.schedule, r.start, p.final);
  return r;
}

// The analytic rule, corrected (hips at their own turning points) or as in
// Ref. 6 (hips with the knees); no search.
Result analytic(const Problem& p, double start, bool corrected) {
  const TurningPoints& tp = p.turning;
  Result r;
  r.name = corrected ? "analytic" : "analytic_ref6";
  r.start = start;
  const double hip_min = corrected ? tp.hip_min : tp.knee_min, hip_max = corrected ? tp.hip_max : tp.knee_max;
  r.x = {hip_min, first_at_or_after(hip_max, hip_min), tp.knee_min, first_at_or_after(tp.knee_max, tp.knee_min)};
  r.make = [](const std::vector<double>& x) {
    return Schedule{window(x[0], x[1]), window(x[2], x[3]), RightLeg::kShifted};
  };
  r.evaluations = 1;
  r.search_value = evaluate(p, r.make(r.x), start, p.search);
  return finish(p, r, false);
}

constexpr double kScanSpacing = 10 * kPi / 180;

// Case 1, first reading: hip and knee of a leg switch together, once, at
// theta_s in [start, start + 2 pi]; the polarity before the switch (the same
// for hip and knee) is searched too.
Result case1a(const Problem& p, double start) {
  Result best;
  best.name = "case1a";
  best.start = start;
  best.search_value = INFINITY;
  for (int before : {+1, -1}) {
    const MakeSchedule make = [before](const std::vector<double>& x) {
      const Joint j = single_switch(x[0], before);
      return Schedule{j, j, RightLeg::kOpposite};
    };
    const Minimum m = search_one([&](double x) { return evaluate(p, make({x}), start, p.search); }, start,
                                 start + kTwoPi, kScanSpacing);
    best.evaluations += m.evaluations;
    if (m.value < best.search_value) best.search_value = m.value, best.x = m.x, best.make = make, best.search_status = m.status;
  }
  best.lower = {start};
  best.upper = {start + kTwoPi};
  return finish(p, best);
}

// Case 1, second reading: hip and knee switch together at theta_s and
// theta_s + pi (extension from theta_s), the legs in antiphase.
Result case1b(const Problem& p, double start) {
  Result r;
  r.name = "case1b";
  r.start = start;
  r.make = [](const std::vector<double>& x) {
    const Joint j = window(x[0], x[0] + kPi);
    return Schedule{j, j, RightLeg::kShifted};
  };
  const Minimum m = search_one([&](double x) { return evaluate(p, r.make({x}), start, p.search); }, 0.0,
                               kTwoPi - kScanSpacing, kScanSpacing);
  r.x = {wrap(m.x[0])};
  r.search_value = m.value;
  r.evaluations = m.evaluations;
  r.search_status = m.status;
  return finish(p, r);
}

// Case 2: one switch each for hip and knee, anywhere in the revolution, each
// with its own polarity before the switch (four combinations searched).
Result case2(const Problem& p, double start, const Result& synchronised) {
  const TurningPoints& tp = p.turning;
  Result best;
  best.name = "case2";
  best.start = start;
  best.search_value = INFINITY;
  for (int hip_before : {+1, -1}) {
    for (int knee_before : {+1, -1}) {
      const MakeSchedule make = [hip_before, knee_before](const std::vector<double>& x) {
        return Schedule{single_switch(x[0], hip_before), single_switch(x[1], knee_before), RightLeg::kOpposite};
      };
      // From each joint's first turning point past which its polarity is
      // wrong, and, for equal polarities, from case 1a's switch.
      std::vector<std::vector<double>> guesses = {
          {first_at_or_after(hip_before > 0 ? tp.hip_max : tp.hip_min, start),
           first_at_or_after(knee_before > 0 ? tp.knee_max : tp.knee_min, start)}};
      if (hip_before == knee_before && synchronised.schedule.hip.before == hip_before)
        guesses.push_back({synchronised.x[0], synchronised.x[0]});
      for (const auto& guess : guesses) {
        const Minimum m =
            minimize([&](const std::vector<double>& x) { return evaluate(p, make(x), start, p.search); }, guess,
                     {start, start}, {start + kTwoPi, start + kTwoPi}, kScanSpacing, 300);
        best.evaluations += m.evaluations;
        if (m.value < best.search_value)
          best.search_value = m.value, best.x = m.x, best.make = make, best.search_status = m.status;
      }
    }
  }
  best.lower = {start, start};
  best.upper = {start + kTwoPi, start + kTwoPi};
  return finish(p, best);
}

// Case 3: two switches each for hip and knee (extension windows). The
// search starts from case 1b's synchronised optimum and has to separate hip
// from knee: the learning step the seed describes. The right leg is shifted
// (case3), or opposite (case3_opposite: the convention the seed states for
// its repeat of Case 3 with the three degree-of-freedom model, section 3.6),
// which makes each switch serve the left leg's turning point and the right
// leg's at once.
Result case3(const Problem& p, double start, const Result& synchronised, RightLeg right) {
  Result r;
  r.name = right == RightLeg::kShifted ? "case3" : "case3_opposite";
  r.start = start;
  r.make = [right](const std::vector<double>& x) { return Schedule{window(x[0], x[1]), window(x[2], x[3]), right}; };
  const double on = synchronised.x[0];
  const std::vector<double> guess = {on, on + kPi, on, on + kPi};
  std::vector<double> lower, upper;
  for (double x : guess) lower.push_back(x - kPi / 2), upper.push_back(x + kPi / 2);
  const Minimum m = minimize([&](const std::vector<double>& x) { return evaluate(p, r.make(x), start, p.search); },
                             guess, lower, upper, kScanSpacing, 600);
  r.x = m.x;
  r.search_value = m.value;
  r.evaluations = m.evaluations;
  r.search_status = m.status;
  return finish(p, r);
}

// Every switch angle moved by +-1 deg at the final tolerance.
void check_perturbations(const Problem& p, Result& r) {
  r.perturbation = INFINITY;
  const double base = cost(r.final, r.start, p.final);
  for (size_t k = 0; k < r.x.size(); ++k) {
    for (double sign : {-1.0, 1.0}) {
      std::vector<double> x = r.x;
      x[k] += sign * rad(1.0);
      r.perturbation = std::min(r.perturbation, evaluate(p, r.make(x), r.start, p.final) - base);
    }
  }
}

// ----- output -------------------------------------------------------------------

std::string sign_text(double v) { return v > 0 ? "+" : "-"; }

nlohmann::ordered_json joint_json(const Joint& j) {
  nlohmann::ordered_json out;
  if (j.periodic) {
    out["extension_from_deg"] = deg(wrap(j.on));
    out["extension_to_deg"] = deg(wrap(j.off));
  } else {
    out["switch_deg"] = deg(wrap(j.theta_s));
    out["before"] = sign_text(j.before);
  }
  return out;
}

nlohmann::ordered_json to_json(const Result& r) {
  nlohmann::ordered_json j;
  j["theta4_0_deg"] = std::round(deg(r.start) * 1e9) / 1e9;
  j["hip"] = joint_json(r.schedule.hip);
  j["knee"] = joint_json(r.schedule.knee);
  j["right_leg"] = r.schedule.right == RightLeg::kShifted ? "shifted" : "opposite";
  j["completed"] = r.final.completed;
  j["time_s"] = r.final.time;
  j["search_time_s"] = r.search_value;
  j["evaluations"] = r.evaluations;
  j["polish_evaluations"] = r.polish_evaluations;
  j["search_status"] = r.search_status;
  j["polish_status"] = r.polish_status;
  j["work_J"] = r.final.work;
  j["energy_residual_J"] = r.final.energy_residual;
  if (!std::isnan(r.perturbation)) j["perturbation_1deg_min_change_s"] = r.perturbation;
  return j;
}

std::string fixed(double v, int digits) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// CSV cells of one joint: switch 1, switch 2 (deg, in [0, 360)), the torque
// after switch 1 (in units of U).
std::string joint_cells(const Joint& j) {
  if (j.periodic) return fixed(deg(wrap(j.on)), 4) + "," + fixed(deg(wrap(j.off)), 4) + ",+1";
  return fixed(deg(wrap(j.theta_s)), 4) + ",," + (j.before > 0 ? "-1" : "+1");
}

// ----- one given schedule (--set start=...,hip_on=...) ---------------------------

const std::vector<std::string> kScheduleKeys = {"start",       "hip_on",     "hip_off",     "hip_switch",
                                                "hip_before",  "knee_on",    "knee_off",    "knee_switch",
                                                "knee_before", "right_opposite"};

bool schedule_given(const StudyArgs& args) {
  for (const auto& key : kScheduleKeys)
    if (args.options.count(key)) return true;
  return false;
}

// A joint from the options `<joint>_on`, `<joint>_off` (deg: a window of
// extension torque) or `<joint>_switch`, `<joint>_before` (deg, +-1: one
// switch); errors name the options.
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

void run_schedule(const StudyArgs& args, const Model& model, const RunOptions& options, StudyOutput& out) {
  const double start_deg = option(args, "start", 0);
  if (!std::isfinite(start_deg)) throw Error("learning: start must be a number of degrees");
  Schedule schedule{joint_option(args, "hip", start_deg), joint_option(args, "knee", start_deg), RightLeg::kShifted};
  const bool single = !schedule.hip.periodic || !schedule.knee.periodic;
  const double opposite = option(args, "right_opposite", single ? 1 : 0);
  if (opposite != 0 && opposite != 1) throw Error("learning: right_opposite must be 0 or 1 (got " + number(opposite) + ")");
  if (single && opposite == 0)
    throw Error("learning: a single switch needs right_opposite=1 (the right leg cannot be shifted half a turn)");
  schedule.right = opposite == 1 ? RightLeg::kOpposite : RightLeg::kShifted;
  std::vector<Sample> trajectory;
  const Revolution r = revolve(model, schedule, rad(start_deg), options, &trajectory);
  CsvWriter csv(out.path("schedule.csv"), {"t_s", "theta4_deg", "theta4_rate_rad_per_s", "u_hl", "u_hr", "u_kl", "u_kr"});
  for (const Sample& p : trajectory) csv.row({p.t, deg(p.theta4), p.rate, p.u[0], p.u[1], p.u[2], p.u[3]});
  csv.close();
  out.summary["model"] = model.name();
  out.summary["parameters"] =
      model.changed_parameters().empty() ? "defaults (upright, Table A.1)" : model.changed_parameters();
  out.summary["torque_N_m"] = options.torque;
  out.summary["rtol"] = options.rtol;
  out.summary["theta4_0_deg"] = start_deg;
  out.summary["hip"] = joint_json(schedule.hip);
  out.summary["knee"] = joint_json(schedule.knee);
  out.summary["right_leg"] = schedule.right == RightLeg::kShifted ? "shifted" : "opposite";
  out.summary["completed"] = r.completed;
  out.summary["stalled"] = r.stalled;
  out.summary["time_s"] = r.time;
  out.summary["reached_deg"] = deg(r.reached);
  out.summary["segments"] = r.segments;
  out.summary["work_J"] = r.work;
  out.summary["energy_residual_J"] = r.energy_residual;
}

// ----- the study ------------------------------------------------------------------

// Seed 001, Tables 2.2 to 2.4 (upright, 20 N m). Table 2.3 prints the knee
// row with the crank angles of Table 2.1's hip extrema (112, 292) and the hip
// row with the knee's (85, 265), as does Table 2.4 (knee 122, 297; hip 85,
// 265): the labels are swapped against the seed's own text and Appendix C.
nlohmann::ordered_json seed_tables() {
  nlohmann::ordered_json seed;
  seed["table_2_2_case1"] = {{"theta_s_deg", {98, 278}}, {"time_s", 0.44},
                             {"theta4_0_ranges", {"pi/2 - eta to theta_h_min", "theta_h_max to 3 pi/2 - eta"}}};
  seed["table_2_3_case2"] = {{"theta_s_knee_deg", {112, 112, 292, 292}},
                             {"theta_s_hip_deg", {85, 265, 265, 85}},
                             {"time_s", {0.435, 0.432, 0.431, 0.434}},
                             {"theta4_0_ranges",
                              {"theta_h_max to pi/2 - eta", "pi/2 - eta to theta_h_min", "theta_h_min to 3 pi/2 - eta",
                               "3 pi/2 - eta to theta_h_max"}}};
  seed["table_2_4_case3"] = {{"theta_s_knee_deg", {122, 297}}, {"theta_s_hip_deg", {85, 265}}, {"time_s", 0.420}};
  return seed;
}

const char* const kCaseDocs[][2] = {
    {"analytic", "section 2.3 with Appendix C: hip +U from theta1 min to max, knee +U from knee min to max, right leg half a turn later"},
    {"analytic_ref6", "the uncorrected rule of Ref. 6: hips switched with the knees, at pi/2 - eta and 3 pi/2 - eta"},
    {"case1a", "Case 1, one synchronised switch per revolution at theta_s (hip and knee together), right leg opposite"},
    {"case1b", "Case 1, synchronised switches at theta_s and theta_s + 180 deg, legs in antiphase"},
    {"case2", "Case 2, one switch each for hip and knee, right leg opposite"},
    {"case3", "Case 3, two switches each for hip and knee, right leg half a turn later"},
    {"case3_opposite", "Case 3, two switches each for hip and knee, right leg opposite (the seed's section 3.6 convention)"}};

// The options torque, time_limit and rtol of the final runs, checked.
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

void run(const StudyArgs& args, StudyOutput& out) {
  std::vector<std::string> keys = {"torque", "starts", "time_limit", "rtol"};
  keys.insert(keys.end(), kScheduleKeys.begin(), kScheduleKeys.end());
  allow_options(args, "learning", keys);
  const auto wall_start = std::chrono::steady_clock::now();
  const RunOptions final = final_options(args, "learning", 20, 2);
  const Model model = configured_model("bicycle_1dof", args);
  if (schedule_given(args)) {
    if (args.options.count("starts")) throw Error("learning: starts is for the search, not for a given schedule");
    run_schedule(args, model, final, out);
    return;
  }
  const double starts_option = option(args, "starts", 12);
  if (!(starts_option >= 1 && starts_option <= 360) || starts_option != std::floor(starts_option))
    throw Error("learning: starts must be a whole number from 1 to 360 (got " + number(starts_option) + ")");
  const int starts = static_cast<int>(starts_option);
  RunOptions search = final;
  search.rtol = std::max(final.rtol, 1e-8);
  search.tolerate_failures = true;
  const Problem problem{model, turning_points(model), search, final};

  std::vector<std::vector<Result>> results;  // [start][case]
  for (int k = 0; k < starts; ++k) {
    const double start = kTwoPi * k / starts;
    std::vector<Result> row;
    row.push_back(analytic(problem, start, true));
    row.push_back(analytic(problem, start, false));
    row.push_back(case1a(problem, start));
    row.push_back(case1b(problem, start));
    row.push_back(case2(problem, start, row[2]));
    row.push_back(case3(problem, start, row[3], RightLeg::kShifted));
    row.push_back(case3(problem, start, row[3], RightLeg::kOpposite));
    for (auto& r : row)
      if (r.name != "analytic_ref6") check_perturbations(problem, r);
    results.push_back(row);
  }
  const size_t num_cases = results[0].size();

  // The optima, one row per start and case.
  std::ostringstream table;
  table << "case,theta4_0_deg,hip_switch1_deg,hip_switch2_deg,hip_after_switch1,knee_switch1_deg,knee_switch2_deg,"
           "knee_after_switch1,right_leg,time_s,status\n";
  for (const auto& row : results)
    for (const auto& r : row)
      table << r.name << "," << fixed(deg(r.start), 4) << "," << joint_cells(r.schedule.hip) << ","
            << joint_cells(r.schedule.knee) << ","
            << (r.schedule.right == RightLeg::kShifted ? "shifted" : "opposite") << ","
            << (r.final.completed ? fixed(r.final.time, 9) : "") << "," << status_text(r.final, r.start) << "\n";
  const std::string optima_path = out.path("optima.csv");
  write_file_atomic(optima_path, table.str());

  // Revolution time against the starting angle, one column per case (empty
  // where the revolution does not complete: gnuplot skips the point; the
  // optima table says why).
  std::ostringstream times;
  times << "theta4_0_deg";
  for (const auto& r : results[0]) times << "," << r.name << "_s";
  times << "\n";
  for (const auto& row : results) {
    times << fixed(deg(row[0].start), 4);
    for (const auto& r : row) times << "," << (r.final.completed ? fixed(r.final.time, 9) : "");
    times << "\n";
  }
  const std::string times_path = out.path("times.csv");
  write_file_atomic(times_path, times.str());

  // The fastest start of case 3: every case's motion from there.
  size_t case3 = 0;
  while (results[0][case3].name != "case3") ++case3;
  size_t best_start = 0;
  for (size_t k = 0; k < results.size(); ++k)
    if (results[k][case3].final.time < results[best_start][case3].final.time) best_start = k;
  const std::string trajectories_path = out.path("trajectories.csv");
  {
    std::ostringstream csv;
    csv << "case,t_s,theta4_deg,theta4_rate_rad_per_s,u_hl,u_hr,u_kl,u_kr\n";
    for (const auto& r : results[best_start]) {
      std::vector<Sample> samples;
      revolve(model, r.schedule, r.start, final, &samples);
      for (const Sample& p : samples)
        csv << r.name << "," << fixed(p.t, 7) << "," << fixed(deg(p.theta4), 5) << "," << fixed(p.rate, 5) << ","
            << p.u[0] << "," << p.u[1] << "," << p.u[2] << "," << p.u[3] << "\n";
    }
    write_file_atomic(trajectories_path, csv.str());
  }

  // Summary: each case per start, its best and worst start, beside the seed.
  nlohmann::ordered_json cases;
  for (size_t c = 0; c < num_cases; ++c) {
    nlohmann::ordered_json entry, list = nlohmann::ordered_json::array();
    entry["doc"] = kCaseDocs[c][1];
    double best = INFINITY, worst = -INFINITY, worst_perturbation = INFINITY;
    int incomplete = 0, not_converged = 0;
    size_t best_k = 0;
    for (size_t k = 0; k < results.size(); ++k) {
      const Result& r = results[k][c];
      list.push_back(to_json(r));
      for (const std::string& st : {r.search_status, r.polish_status})
        if (st != "none" && !nlopt_converged(st)) ++not_converged;
      if (!r.final.completed) {
        ++incomplete;
        continue;
      }
      if (r.final.time < best) best = r.final.time, best_k = k;
      worst = std::max(worst, r.final.time);
      if (!std::isnan(r.perturbation)) worst_perturbation = std::min(worst_perturbation, r.perturbation);
    }
    entry["best"] = to_json(results[best_k][c]);
    if (incomplete < static_cast<int>(results.size())) entry["time_range_s"] = {best, worst};
    entry["starts_not_completing"] = incomplete;
    // Searches (and polishes) stopped by their evaluation limit or by roundoff.
    entry["searches_not_converged"] = not_converged;
    if (std::isfinite(worst_perturbation)) entry["smallest_perturbation_change_s"] = worst_perturbation;
    entry["per_start"] = list;
    cases[results[0][c].name] = entry;
  }
  const TurningPoints& tp = problem.turning;
  out.summary["model"] = model.name();
  out.summary["parameters"] =
      model.changed_parameters().empty() ? "defaults (upright, Table A.1)" : model.changed_parameters();
  out.summary["seed_conditions"] = model.changed_parameters().empty() && final.torque == 20;
  out.summary["torque_N_m"] = final.torque;
  out.summary["starts"] = starts;
  out.summary["search_rtol"] = search.rtol;
  out.summary["final_rtol"] = final.rtol;
  out.summary["polarity"] = "+U extends: drives theta1 (hip) or the knee angle up (u_h conjugate to theta1, u_k to the knee angle)";
  out.summary["turning_points_deg"] = {{"theta1_l_min", deg(tp.hip_min)},
                                       {"theta1_l_max", deg(tp.hip_max)},
                                       {"knee_l_min", deg(tp.knee_min)},
                                       {"knee_l_max", deg(tp.knee_max)}};
  out.summary["cases"] = cases;
  out.summary["seed"] = seed_tables();

  // Plots: time against the starting angle; the motion from the best start.
  const char* const styles[] = {"lw 3 lc rgb 'black'", "lw 2 dt 2 lc rgb 'gray40'",     "lw 2 lc rgb 'orange'",
                                "lw 2 lc rgb 'red'",   "lw 2 lc rgb 'blue'",           "lw 2 dt 3 lc rgb 'dark-green'",
                                "lw 2 lc rgb 'purple'"};
  std::ostringstream plot;
  plot << "set title 'bicycle_1dof: one revolution from rest, bang-bang hip and knee torques of " << number(final.torque)
       << " N m" << (model.changed_parameters().empty() ? "" : " (" + model.changed_parameters() + ")") << "'\n"
       << "set xlabel 'starting crank angle theta4_0 [deg]'\nset ylabel 'revolution time [s]'\nset grid\n"
       << "set xrange [0:360]\nset xtics 30\nset key outside right\nset datafile separator ','\n"
       << "plot ";
  for (size_t c = 0; c < num_cases; ++c)
    plot << (c ? ", \\\n     " : "") << gnuplot_string(times_path) << " skip 1 using 1:" << c + 2 << " with linespoints pt 7 "
         << styles[c] << " title '" << results[0][c].name << "'";
  if (out.summary["seed_conditions"].get<bool>())
    plot << ", \\\n     0.44 with lines dt 4 lc rgb 'orange' title 'seed case 1 (0.44)', \\\n"
         << "     0.433 with lines dt 4 lc rgb 'blue' title 'seed case 2 (0.431-0.435)', \\\n"
         << "     0.420 with lines dt 4 lc rgb 'dark-green' title 'seed case 3 (0.420)'";
  plot << "\n";
  render_plot(out.path("times.png"), plot.str(), 1200, 650);

  std::ostringstream motion;
  motion << "set multiplot layout 2,1 title 'from rest at theta4_0 = " << number(deg(results[best_start][0].start))
         << " deg (the fastest start of case 3)'\nset grid\nset key outside right\nset datafile separator ','\n"
         << "set xlabel 'time [s]'\nset ylabel 'crank angle travelled [deg]'\nset ytics 45\n"
         << "plot ";
  for (size_t c = 0; c < num_cases; ++c)
    motion << (c ? ", \\\n     " : "") << gnuplot_string(trajectories_path) << " skip 1 using 2:(strcol(1) eq '"
           << results[0][c].name << "' ? $3 - " << deg(results[best_start][0].start) << " : NaN) with lines "
           << styles[c] << " title '" << results[0][c].name << "'";
  motion << "\nset xlabel 'crank angle travelled [deg]'\nset ylabel 'crank rate [rad/s]'\nset xtics 45\nset ytics auto\n"
         << "plot ";
  for (size_t c = 0; c < num_cases; ++c)
    motion << (c ? ", \\\n     " : "") << gnuplot_string(trajectories_path) << " skip 1 using ($3 - "
           << deg(results[best_start][0].start) << "):(strcol(1) eq '" << results[0][c].name
           << "' ? $4 : NaN) with lines " << styles[c] << " title '" << results[0][c].name << "'";
  motion << "\nunset multiplot\n";
  render_plot(out.path("motion.png"), motion.str(), 1200, 900);
  out.summary["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
}

// ----- bicycle_3dof: PD ankles, bang-bang hips and knees (seed 001, Table 3.1) ----
//
// Section 3.6 repeats Case 3 with the three degree-of-freedom model: a window
// of +U per joint (hip and knee switched separately, two switches each per
// revolution), the right leg opposite in polarity at the same crank angles,
// U = 10 N m, and both ankles by PD feedback to one control point,
// u_a = Kp (theta3_hat - theta3) - Kv theta3' (ScheduledInputs::Feedback
// with kp = Kp, kd = Kv, target = theta3_hat). u_a is conjugate to
// phi = pi - theta2 + theta3, so its generalised force on theta3 is
// u_a dphi/dtheta3 (theta4 held) = u_a (1 - dtheta2/dtheta3): the feedback
// stiffens theta3 while that factor is positive, which the study measures
// along every reported revolution (`ankle_gain_range`).

struct AnkleControl {
  double kp, kv, target;  // N m/rad, N m s/rad, rad
};

// Table 3.1: Kp, Kv, theta3_hat (deg), t_cycle (s), knee on/off, hip on/off (deg).
struct SeedRow {
  double kp, kv, target_deg, time, knee_on, knee_off, hip_on, hip_off;
};
constexpr SeedRow kTable31[] = {{0, 100, 50, 0.79, 6, 77, 183, 268},
                                {100, 100, 30, 0.89, 33, 44, 134, 295},
                                {500, 0, 50, 0.87, 6, 77, 192, 268},
                                {100, 100, 50, 0.88, 57, 81, 193, 246}};

std::vector<ScheduledInputs::Feedback> ankle_feedback(const Model& model, const AnkleControl& a) {
  return {{model.input_index("u_al"), model.coordinate_index("theta3_l"), a.kp, a.kv, a.target},
          {model.input_index("u_ar"), model.coordinate_index("theta3_r"), a.kp, a.kv, a.target}};
}

// From rest with both feet at the control point.
Eigen::VectorXd ankle_start(const Model& model, double theta4, double theta3) {
  Eigen::VectorXd q0(model.num_independent());
  q0[model.independent_position("theta3_l")] = theta3;
  q0[model.independent_position("theta3_r")] = theta3;
  q0[model.independent_position("theta4")] = theta4;
  return q0;
}

// x = hip on, hip off, knee on, knee off (rad): +U inside each window.
Schedule table_schedule(const std::vector<double>& x) {
  return {window(x[0], x[1]), window(x[2], x[3]), RightLeg::kOpposite};
}

struct AnkleRun {
  Revolution revolution;
  double ankle_deviation = 0;  // rad: largest |theta3 - theta3_hat|, either foot
  double phi_min = 0, phi_max = 0;  // rad: the knee-ankle-toe angle, either foot
  double gain_min = 0, gain_max = 0;  // dphi/dtheta3 at fixed theta4, either foot
  std::vector<Sample> samples;
};

AnkleRun ankle_revolution(const Model& model, const std::vector<double>& x, double start, const AnkleControl& a,
                          const RunOptions& options) {
  AnkleRun run;
  run.revolution = revolve_from(model, table_schedule(x), ankle_start(model, start, a.target), ankle_feedback(model, a),
                                options, &run.samples);
  run.phi_min = run.gain_min = INFINITY;
  run.phi_max = run.gain_max = -INFINITY;
  Data data(model);
  for (const char* side : {"_l", "_r"}) {
    const std::string s = side;
    const int theta3 = model.coordinate_index("theta3" + s), theta2 = model.coordinate_index("theta2" + s);
    for (const Sample& p : run.samples) {
      run.ankle_deviation = std::max(run.ankle_deviation, std::abs(p.q[theta3] - a.target));
      data.q = p.q;
      data.qd.setZero();
      data.qd[theta3] = 1.0;
      solve_velocities(model, data);
      const double gain = 1.0 - data.qd[theta2];
      run.gain_min = std::min(run.gain_min, gain);
      run.gain_max = std::max(run.gain_max, gain);
      const double phi = kPi - p.q[theta2] + p.q[theta3];  // the model's output phi
      run.phi_min = std::min(run.phi_min, phi);
      run.phi_max = std::max(run.phi_max, phi);
    }
  }
  return run;
}

struct AnkleResult {
  SeedRow seed;
  double start = 0;          // rad
  std::vector<double> x;     // rad
  double search_value = INFINITY;
  int evaluations = 0;
  std::string search_status = "none", polish_status = "none";  // NLopt's (as Result's)
  std::string failure;       // the start cannot be used (the loop does not close there)
  AnkleRun final;
  Revolution seed_schedule;   // the seed's switch angles, run here (final tolerance)
  double perturbation = NAN;  // s, as Result::perturbation
};

// `others`: the optima found from the row's other starts, searched from too
// (the switch angles are crank angles, the same for every start).
AnkleResult ankle_search(const Model& model, const SeedRow& row, double start, const RunOptions& search,
                         const RunOptions& final, const std::vector<std::vector<double>>& others) {
  AnkleResult r;
  r.seed = row;
  r.start = start;
  const AnkleControl a{row.kp, row.kv, rad(row.target_deg)};
  const Eigen::VectorXd q0 = ankle_start(model, start, a.target);
  const auto feedback = ankle_feedback(model, a);
  const auto f = [&](const std::vector<double>& x, const RunOptions& o) {
    return cost(revolve_from(model, table_schedule(x), q0, feedback, o), start, o);
  };
  try {
    f({0, kPi, 0, kPi}, search);
  } catch (const Error& e) {
    r.failure = e.what();
    return r;
  }
  // Guesses: the seed's switch angles, and the best synchronised schedule
  // (hip and knee +U on [s, s + 180 deg)) on a 30 deg scan, which the
  // search then has to separate.
  std::vector<std::vector<double>> guesses = {
      {rad(row.hip_on), rad(row.hip_off), rad(row.knee_on), rad(row.knee_off)}};
  {
    RunOptions o = final;
    o.tolerate_failures = true;
    r.seed_schedule = revolve_from(model, table_schedule(guesses[0]), q0, feedback, o);
  }
  double best_sync = INFINITY, sync_on = 0;
  for (int k = 0; k < 12; ++k, ++r.evaluations) {
    const double on = rad(30.0 * k);
    const double v = f({on, on + kPi, on, on + kPi}, search);
    if (v < best_sync) best_sync = v, sync_on = on;
  }
  guesses.push_back({sync_on, sync_on + kPi, sync_on, sync_on + kPi});
  guesses.insert(guesses.end(), others.begin(), others.end());
  for (const auto& guess : guesses) {
    std::vector<double> lower, upper;
    for (double x : guess) lower.push_back(x - kPi / 2), upper.push_back(x + kPi / 2);
    const Minimum m = minimize([&](const std::vector<double>& x) { return f(x, search); }, guess, lower, upper,
                               kScanSpacing, 500);
    r.evaluations += m.evaluations;
    if (m.value < r.search_value) r.search_value = m.value, r.x = m.x, r.search_status = m.status;
  }
  // Polished at the final tolerance within 5 deg (see finish()).
  std::vector<double> lower, upper;
  for (double x : r.x) lower.push_back(x - rad(5)), upper.push_back(x + rad(5));
  RunOptions polish = final;
  polish.tolerate_failures = true;
  const Minimum m = minimize([&](const std::vector<double>& x) { return f(x, polish); }, r.x, lower, upper, rad(1), 200);
  r.evaluations += m.evaluations;
  r.x = m.x;
  r.polish_status = m.status;
  r.final = ankle_revolution(model, r.x, start, a, final);
  r.perturbation = INFINITY;
  const double base = cost(r.final.revolution, start, final);
  for (size_t k = 0; k < r.x.size(); ++k)
    for (double sign : {-1.0, 1.0}) {
      std::vector<double> x = r.x;
      x[k] += sign * rad(1.0);
      r.perturbation = std::min(r.perturbation, f(x, polish) - base);
    }
  return r;
}

nlohmann::ordered_json ankle_run_json(const AnkleRun& run, double target) {
  const Revolution& rev = run.revolution;
  nlohmann::ordered_json j;
  j["completed"] = rev.completed;
  j["time_s"] = rev.time;
  j["reached_deg"] = deg(rev.reached);
  j["work_J"] = rev.work;
  j["energy_residual_J"] = rev.energy_residual;
  j["segments"] = rev.segments;
  j["ankle_max_deviation_deg"] = deg(run.ankle_deviation);
  j["phi_range_deg"] = {deg(run.phi_min), deg(run.phi_max)};
  j["ankle_gain_range"] = {run.gain_min, run.gain_max};
  j["theta3_hat_deg"] = deg(target);
  return j;
}

// The ankle range of the presets against the motion's phi.
nlohmann::ordered_json range_check(const AnkleRun& run) {
  nlohmann::ordered_json j;
  j["physiological_70_140"] = run.phi_min >= rad(70) && run.phi_max <= rad(140);
  j["seed_compatible_15_240"] = run.phi_min >= rad(15) && run.phi_max <= rad(240);
  return j;
}

const std::vector<std::string> kAnkleScheduleKeys = {"start", "hip_on", "hip_off", "knee_on", "knee_off",
                                                     "kp",    "kv",     "target"};

void write_joint_angles(const Model& model, const std::vector<Sample>& samples, const std::string& path) {
  const char* const names[] = {"theta1_l", "theta2_l", "theta3_l", "theta1_r", "theta2_r", "theta3_r"};
  std::vector<std::string> header = {"t_s", "theta4_deg", "theta4_rate_rad_per_s"};
  for (const char* n : names) header.push_back(std::string(n) + "_deg");
  header.push_back("knee_l_deg");
  header.push_back("knee_r_deg");
  for (int k = 0; k < model.num_inputs(); ++k) header.push_back(model.info().inputs[k].name);
  CsvWriter csv(path, header);
  const int t1l = model.coordinate_index("theta1_l"), t2l = model.coordinate_index("theta2_l");
  const int t1r = model.coordinate_index("theta1_r"), t2r = model.coordinate_index("theta2_r");
  for (const Sample& p : samples) {
    std::vector<double> row = {p.t, deg(p.theta4), p.rate};
    for (const char* n : names) row.push_back(deg(p.q[model.coordinate_index(n)]));
    row.push_back(deg(p.q[t1l] + kPi - p.q[t2l]));
    row.push_back(deg(p.q[t1r] + kPi - p.q[t2r]));
    row.insert(row.end(), p.u.begin(), p.u.end());
    csv.row(row);
  }
  csv.close();
}

void plot_joint_angles(const std::string& csv, const std::string& png, const std::string& title) {
  std::ostringstream plot;
  plot << "set title '" << title << "'\nset xlabel 'time [s]'\nset ylabel 'angle [deg]'\nset grid\n"
       << "set key outside right\nset datafile separator ','\nplot "
       << gnuplot_string(csv) << " skip 1 using 1:2 with lines lw 2 lc rgb 'black' title 'theta4 (crank)', \\\n"
       << "     '' skip 1 using 1:4 with lines lw 2 lc rgb 'blue' title 'theta1_l (thigh)', \\\n"
       << "     '' skip 1 using 1:5 with lines lw 2 lc rgb 'red' title 'theta2_l (calf)', \\\n"
       << "     '' skip 1 using 1:6 with lines lw 2 lc rgb 'dark-green' title 'theta3_l (foot)', \\\n"
       << "     '' skip 1 using 1:7 with lines lw 2 dt 2 lc rgb 'blue' title 'theta1_r', \\\n"
       << "     '' skip 1 using 1:8 with lines lw 2 dt 2 lc rgb 'red' title 'theta2_r', \\\n"
       << "     '' skip 1 using 1:9 with lines lw 2 dt 2 lc rgb 'dark-green' title 'theta3_r', \\\n"
       << "     '' skip 1 using 1:10 with lines lw 1 lc rgb 'orange' title 'knee_l'\n";
  render_plot(png, plot.str(), 1200, 650);
}

void run_ankle_schedule(const StudyArgs& args, const Model& model, const RunOptions& options, StudyOutput& out) {
  for (const char* key : {"start", "hip_on", "hip_off", "knee_on", "knee_off", "target"})
    if (!args.options.count(key))
      throw Error(std::string("ankle_feedback_learning: a schedule needs ") + key +
                  " (start, hip_on, hip_off, knee_on, knee_off, target in deg; kp, kv)");
  const double start_deg = option(args, "start", 0);
  const Joint hip = joint_option(args, "hip", start_deg), knee = joint_option(args, "knee", start_deg);
  const AnkleControl a{option(args, "kp", 0), option(args, "kv", 0), rad(option(args, "target", 0))};
  if (!(a.kp >= 0) || !(a.kv >= 0) || !std::isfinite(a.kp) || !std::isfinite(a.kv))
    throw Error("ankle_feedback_learning: kp and kv must be >= 0 (got kp = " + number(a.kp) + ", kv = " + number(a.kv) + ")");
  const AnkleRun run = ankle_revolution(model, {hip.on, hip.off, knee.on, knee.off}, rad(start_deg), a, options);
  write_joint_angles(model, run.samples, out.path("schedule.csv"));
  out.summary["model"] = model.name();
  out.summary["parameters"] = model.changed_parameters().empty() ? "defaults (upright, d = 0.6 m)" : model.changed_parameters();
  out.summary["torque_N_m"] = options.torque;
  out.summary["rtol"] = options.rtol;
  out.summary["theta4_0_deg"] = start_deg;
  out.summary["kp"] = a.kp;
  out.summary["kv"] = a.kv;
  out.summary["hip"] = joint_json(hip);
  out.summary["knee"] = joint_json(knee);
  out.summary["right_leg"] = "opposite";
  const nlohmann::ordered_json measured = ankle_run_json(run, a.target);
  for (const auto& [k, v] : measured.items()) out.summary[k] = v;
  out.summary["ankle_range_kept"] = range_check(run);
}

void run_ankle(const StudyArgs& args, StudyOutput& out) {
  std::vector<std::string> keys = {"torque", "starts", "rows", "time_limit", "rtol"};
  keys.insert(keys.end(), kAnkleScheduleKeys.begin(), kAnkleScheduleKeys.end());
  allow_options(args, "ankle_feedback_learning", keys);
  const auto wall_start = std::chrono::steady_clock::now();
  const RunOptions final = final_options(args, "ankle_feedback_learning", 10, 3);
  const Model model = configured_model("bicycle_3dof", args);
  bool schedule = false;
  for (const auto& key : kAnkleScheduleKeys) schedule = schedule || args.options.count(key) > 0;
  if (schedule) {
    if (args.options.count("starts") || args.options.count("rows"))
      throw Error("ankle_feedback_learning: starts and rows are for the search, not for a given schedule");
    run_ankle_schedule(args, model, final, out);
    return;
  }
  const double starts_option = option(args, "starts", 1);
  if (!(starts_option >= 1 && starts_option <= 360) || starts_option != std::floor(starts_option))
    throw Error("ankle_feedback_learning: starts must be a whole number from 1 to 360 (got " + number(starts_option) + ")");
  const int starts = static_cast<int>(starts_option);
  // rows: the digits of Table 3.1's rows to run, such as 4 or 1234.
  const double rows_option = option(args, "rows", 1234);
  std::vector<int> rows;
  for (char c : std::to_string(static_cast<long long>(rows_option))) {
    if (c < '1' || c > '4' || rows_option != std::floor(rows_option))
      throw Error("ankle_feedback_learning: rows must be digits 1 to 4 naming Table 3.1's rows, such as 1234 (got " +
                  number(rows_option) + ")");
    rows.push_back(c - '1');
  }
  RunOptions search = final;
  search.rtol = std::max(final.rtol, 1e-8);
  search.tolerate_failures = true;

  std::vector<std::vector<AnkleResult>> results;  // [row][start]
  for (int row : rows) {
    std::vector<AnkleResult> list;
    std::vector<std::vector<double>> found;  // the completed optima so far, guesses for the next starts
    for (int k = 0; k < starts; ++k) {
      list.push_back(ankle_search(model, kTable31[row], kTwoPi * k / starts, search, final, found));
      const AnkleResult& r = list.back();
      const auto same = [&](const std::vector<double>& x) {
        for (size_t i = 0; i < x.size(); ++i)
          if (std::abs(std::remainder(x[i] - r.x[i], kTwoPi)) > rad(1)) return false;
        return true;
      };
      if (r.failure.empty() && r.final.revolution.completed && std::none_of(found.begin(), found.end(), same))
        found.push_back(r.x);
    }
    results.push_back(std::move(list));
  }

  std::ostringstream table;
  table << "row,kp,kv,theta3_hat_deg,theta4_0_deg,time_s,knee_on_deg,knee_off_deg,hip_on_deg,hip_off_deg,"
           "ankle_max_deviation_deg,phi_min_deg,phi_max_deg,seed_time_s,seed_knee_on_deg,seed_knee_off_deg,"
           "seed_hip_on_deg,seed_hip_off_deg,status\n";
  nlohmann::ordered_json rows_json = nlohmann::ordered_json::array();
  const AnkleResult* plotted = nullptr;
  for (size_t i = 0; i < results.size(); ++i) {
    nlohmann::ordered_json entry, per_start = nlohmann::ordered_json::array();
    const AnkleResult* best = nullptr;
    for (const AnkleResult& r : results[i]) {
      const SeedRow& s = r.seed;
      nlohmann::ordered_json j;
      j["theta4_0_deg"] = std::round(deg(r.start) * 1e9) / 1e9;
      if (!r.failure.empty()) {
        j["failure"] = r.failure;
        per_start.push_back(j);
        std::string quoted = "\"failed: ";
        for (char c : r.failure) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
        table << rows[i] + 1 << "," << s.kp << "," << s.kv << "," << s.target_deg << "," << fixed(deg(r.start), 4)
              << ",,,,,,,,," << s.time << "," << s.knee_on << "," << s.knee_off << "," << s.hip_on << "," << s.hip_off
              << "," << quoted << "\"\n";
        continue;
      }
      const bool done = r.final.revolution.completed;
      table << rows[i] + 1 << "," << s.kp << "," << s.kv << "," << s.target_deg << "," << fixed(deg(r.start), 4) << ","
            << (done ? fixed(r.final.revolution.time, 9) : "") << "," << fixed(deg(wrap(r.x[2])), 4) << ","
            << fixed(deg(wrap(r.x[3])), 4) << "," << fixed(deg(wrap(r.x[0])), 4) << "," << fixed(deg(wrap(r.x[1])), 4)
            << "," << fixed(deg(r.final.ankle_deviation), 4) << "," << fixed(deg(r.final.phi_min), 3) << ","
            << fixed(deg(r.final.phi_max), 3) << "," << s.time << "," << s.knee_on << "," << s.knee_off << ","
            << s.hip_on << "," << s.hip_off << "," << status_text(r.final.revolution, r.start) << "\n";
      j["hip"] = joint_json(window(r.x[0], r.x[1]));
      j["knee"] = joint_json(window(r.x[2], r.x[3]));
      const nlohmann::ordered_json measured = ankle_run_json(r.final, rad(s.target_deg));
      for (const auto& [k, v] : measured.items()) j[k] = v;
      j["ankle_range_kept"] = range_check(r.final);
      j["search_time_s"] = r.search_value;
      j["evaluations"] = r.evaluations;
      j["search_status"] = r.search_status;
      j["polish_status"] = r.polish_status;
      j["perturbation_1deg_min_change_s"] = r.perturbation;
      j["seed_schedule"] = {{"completed", r.seed_schedule.completed},
                            {"time_s", r.seed_schedule.time},
                            {"reached_deg", deg(r.seed_schedule.reached)},
                            {"failed", r.seed_schedule.failed}};
      per_start.push_back(j);
      if (done && (!best || r.final.revolution.time < best->final.revolution.time)) best = &r;
    }
    const SeedRow& s = kTable31[rows[i]];
    entry["row"] = rows[i] + 1;
    entry["kp"] = s.kp;
    entry["kv"] = s.kv;
    entry["theta3_hat_deg"] = s.target_deg;
    entry["seed"] = {{"time_s", s.time}, {"knee_deg", {s.knee_on, s.knee_off}}, {"hip_deg", {s.hip_on, s.hip_off}}};
    if (best) {
      entry["best_theta4_0_deg"] = deg(best->start);
      entry["best_time_s"] = best->final.revolution.time;
      entry["best_knee_deg"] = {deg(wrap(best->x[2])), deg(wrap(best->x[3]))};
      entry["best_hip_deg"] = {deg(wrap(best->x[0])), deg(wrap(best->x[1]))};
      if (rows[i] == 3) plotted = best;
    }
    entry["per_start"] = per_start;
    rows_json.push_back(entry);
  }
  write_file_atomic(out.path("table.csv"), table.str());
  if (!plotted)
    for (const auto& list : results)
      for (const AnkleResult& r : list)
        if (r.failure.empty() && r.final.revolution.completed &&
            (!plotted || r.final.revolution.time < plotted->final.revolution.time))
          plotted = &r;
  if (plotted) {
    const std::string csv = out.path("joint_angles.csv");
    write_joint_angles(model, plotted->final.samples, csv);
    const SeedRow& s = plotted->seed;
    plot_joint_angles(csv, out.path("joint_angles.png"),
                      "bicycle_3dof, Kp = " + number(s.kp) + ", Kv = " + number(s.kv) + ", theta3_hat = " +
                          number(s.target_deg) + " deg, from theta4_0 = " + number(deg(plotted->start)) +
                          " deg: bang-bang hip and knee " + number(final.torque) + " N m");
    out.summary["plotted"] = {{"kp", s.kp}, {"kv", s.kv}, {"theta3_hat_deg", s.target_deg},
                              {"theta4_0_deg", deg(plotted->start)}};
  }
  out.summary["model"] = model.name();
  out.summary["parameters"] = model.changed_parameters().empty() ? "defaults (upright, d = 0.6 m)" : model.changed_parameters();
  out.summary["torque_N_m"] = final.torque;
  out.summary["starts"] = starts;
  out.summary["search_rtol"] = search.rtol;
  out.summary["final_rtol"] = final.rtol;
  out.summary["schedule"] =
      "+U on [on, off) of the crank angle, -U elsewhere, per joint of the left leg; the right leg the opposite torque "
      "at the same crank angles; ankles u = Kp (theta3_hat - theta3) - Kv theta3', from rest at theta3 = theta3_hat";
  out.summary["rows"] = rows_json;
  out.summary["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
}

}  // namespace

BIODYN_REGISTER_STUDY(kLearning, "learning",
                      "seed 001 section 2.4, Tables 2.2-2.4: minimum revolution time with bang-bang hip and knee torques",
                      "bicycle_1dof",
                      "torque=20: bound U in N m; starts=12: starting crank angles 360/starts deg apart; "
                      "time_limit=2: s per revolution; rtol=1e-10: of the reported times (searches use 1e-8); "
                      "one schedule instead of the search: start=DEG and, per joint (hip, knee), "
                      "<joint>_on=DEG,<joint>_off=DEG (+U between) or <joint>_switch=DEG,<joint>_before=+-1, "
                      "right_opposite=0|1",
                      run);

BIODYN_REGISTER_STUDY(kAnkleFeedbackLearning, "ankle_feedback_learning",
                      "seed 001 section 3.6, Table 3.1: minimum revolution time of bicycle_3dof with bang-bang hip and "
                      "knee torques and PD-controlled ankles",
                      "bicycle_3dof",
                      "torque=10: bound U in N m; starts=1: starting crank angles 360/starts deg apart (from 0); rows=1234: "
                      "Table 3.1's rows to run; time_limit=3: s per revolution; rtol=1e-10: of the reported times "
                      "(searches use 1e-8); one schedule instead of the search: start=DEG,hip_on=DEG,hip_off=DEG,"
                      "knee_on=DEG,knee_off=DEG,target=DEG (theta3_hat),kp=N m/rad,kv=N m s/rad",
                      run_ankle);

}  // namespace biodyn::studies
