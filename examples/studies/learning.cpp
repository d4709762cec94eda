// Learning to pedal (seed 001, sections 2.3 and 2.4, Appendix C): minimum
// time for one revolution of bicycle_1dof from rest with bang-bang hip and
// knee torques of +-U, switched by crank angle.
//
// Why bang-bang at the extremal angles is the optimum: with one degree of
// freedom the kinetic energy at a crank angle is the work done so far minus
// the rise in potential energy, and the crank rate there is
// sqrt(2 T / M_r(theta4)). The inputs' work per unit crank angle is
// sum u_j d(c_j)/d(theta4), c_j the angle u_j is conjugate to (theta1 for a
// hip, the knee angle for a knee), so u_j = U sign(d c_j / d theta4)
// maximises the energy, hence the rate, at every crank angle, and minimises
// the time to any later angle. A hip torque therefore switches where theta1
// is extremal and a knee torque where the knee angle is (Appendix C of the
// seed; the listing in Ref. 6 switched the hips where the knee is extremal).
// Positive torques extend: they drive theta1 and the knee angle up.
//
// Schedules: each joint of the left leg applies +U on a window [on, off) of
// the crank angle (mod 2 pi) and -U elsewhere. The right leg either does the
// same half a turn later (its own angles, "shifted") or applies the opposite
// torque at the same crank angle ("opposite", the seed's convention for
// schedules with one switch). A schedule with one switch per revolution is a
// window with one edge at the starting angle.
//
// Cases (the seed's section 2.4):
//   analytic: the rule above, hip windows [theta1 min, theta1 max), knee
//     windows [knee min, knee max), right leg shifted;
//   analytic_ref6: the uncorrected rule of Ref. 6, hips switched with the
//     knees at the knee's extremal angles (pi/2 - eta, 3 pi/2 - eta);
//   case1a: one synchronised switch per revolution at theta_s (hip and knee
//     of a leg the same torque, polarity before and after searched);
//   case1b: synchronised switches at theta_s and theta_s + 180 deg, the legs
//     in antiphase (the other reading of the seed's Case 1);
//   case2: one switch each for hip and knee (independent), polarities searched;
//   case3: two switches each for hip and knee, right leg shifted.
//
// Each revolution is integrated by the Simulator with the inputs from
// ScheduledInputs (piecewise constant in theta4, period 2 pi) and a terminal
// event at theta4_0 + 2 pi. CVODE is restarted at every switch (terminal
// events at the next switch angles), so each stretch it integrates is smooth
// and the revolution time is a smooth function of the switch angles, which
// the derivative-free optimiser (NLopt BOBYQA) needs.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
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
#include "common/cycling.hpp"
#include "study.hpp"

namespace biodyn::studies {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2 * kPi;
// Windows narrower than this (or this close to a whole turn) are constant:
// the schedule has no breakpoints to order.
constexpr double kDegenerateWindow = 1e-9;  // rad
constexpr int kMaxSegments = 400;       // restarts per run: far more than a revolution's 8 switches

std::string number(double v, const char* format = "%g") {
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v);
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
  double u[4];             // u_hl, u_hr, u_kl, u_kr (N m)
};

struct Revolution {
  bool completed = false;
  double time = 0;             // s: to theta4_0 + 2 pi, or where the run stopped
  double reached = 0;          // rad: the largest crank angle reached
  double energy_residual = 0;  // J: E(end) - E(0) - work of the torques
  int segments = 0;            // integrations between switches
};

struct RunOptions {
  double torque = 20;     // N m
  double rtol = 1e-8;
  double time_limit = 2;  // s
};

// The time for one revolution from rest at `start` (rad). `trajectory`, if
// given, receives every internal step.
Revolution revolve(const Model& model, const Schedule& schedule, double start, const RunOptions& options,
                   std::vector<Sample>* trajectory = nullptr) {
  const auto debug_clock = std::chrono::steady_clock::now();
  const int crank_q = model.coordinate_index("theta4");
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
  const ScheduledInputs inputs(model, channels);
  Simulator sim(model, inputs, {options.rtol, options.rtol * 1e-2});
  const double rest = 0.0;
  sim.reset(0.0, &start, &rest);
  const int num_segments = model.num_segments();
  auto total_energy = [&](Data& data) {
    compute_energy(model, data);
    return data.energy[2 * num_segments + 2];
  };
  const double energy0 = total_energy(sim.data());
  double work = 0;
  const double goal = start + kTwoPi;
  Revolution r;
  r.reached = start;
  const auto observe = [&](double t, Data& data) {
    r.reached = std::max(r.reached, data.q[crank_q]);
    if (trajectory) trajectory->push_back({t, data.q[crank_q], data.qd[crank_q], {data.u[0], data.u[1], data.u[2], data.u[3]}});
  };
  while (true) {
    // The nearest switches either way. CVODE returns from a root just past
    // it, so the switch just crossed is the one behind, and is watched in
    // case the crank comes back over it.
    const double theta4 = sim.data().q[crank_q];
    double next = INFINITY, previous = -INFINITY;
    for (double s : periodic_switches) {
      next = std::min(next, theta4 + wrap(s - theta4));
      previous = std::max(previous, theta4 - wrap(theta4 - s));
    }
    for (double s : switches) {
      if (s >= theta4) next = std::min(next, s);
      if (s <= theta4) previous = std::max(previous, s);
    }
    std::vector<Event> events = {{"revolution", Event::Source::kCoordinate, crank_q, goal, +1, true}};
    if (std::isfinite(next)) events.push_back({"next switch", Event::Source::kCoordinate, crank_q, next, +1, true});
    if (std::isfinite(previous))
      events.push_back({"previous switch", Event::Source::kCoordinate, crank_q, previous, -1, true});
    sim.set_events(std::move(events));
    if (r.segments > 0) sim.reset_from_data(r.time);  // a fresh start past the discontinuity
    ++r.segments;
    r.time = sim.run(options.time_limit, 0.0, observe);
    work += sim.work();
    const auto& fired = sim.fired();
    const bool done = std::any_of(fired.begin(), fired.end(), [](const EventRecord& e) { return e.event == 0; });
    if (done || fired.empty() || r.time >= options.time_limit || r.segments >= kMaxSegments) {
      r.completed = done;
      break;
    }
  }
  r.energy_residual = total_energy(sim.data()) - energy0 - work;
  if (std::getenv("LEARNING_DEBUG"))
    std::fprintf(stderr, "DEBUG %.3f start %.1f rtol %.0e hip %d %.2f %.2f %.2f %d knee %d %.2f %.2f %.2f %d: done %d t %.6f reached %.1f seg %d\n",
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - debug_clock).count(), deg(start), options.rtol,
                 schedule.hip.periodic, deg(schedule.hip.on), deg(schedule.hip.off), deg(schedule.hip.theta_s), schedule.hip.before,
                 schedule.knee.periodic, deg(schedule.knee.on), deg(schedule.knee.off), deg(schedule.knee.theta_s), schedule.knee.before,
                 r.completed, r.time, deg(r.reached), r.segments);
  return r;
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
  // NLopt's BOBYQA wants two or more variables; Nelder-Mead does one.
  nlopt::opt opt(x0.size() > 1 ? nlopt::LN_BOBYQA : nlopt::LN_NELDERMEAD, static_cast<unsigned>(x0.size()));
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
    opt.optimize(x, value);
  } catch (const nlopt::forced_stop&) {
    throw Error("learning: " + context.failure);
  } catch (const nlopt::roundoff_limited&) {
    // The best point so far is kept.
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
  MakeSchedule make;
  Schedule schedule;
  double search_value = 0;  // s, the objective at the search tolerance
  Revolution final;         // at the final tolerance
  int evaluations = 0;
  // s: the smallest change of the revolution time when one switch angle
  // moves by +-1 deg (final tolerance); >= 0 at a local minimum.
  double perturbation = NAN;
};

double evaluate(const Problem& p, const Schedule& s, double start, const RunOptions& options) {
  return cost(revolve(p.model, s, start, options), start, options);
}

// A scan of one switch angle at lo + k spacing inside [lo, hi], then
// Nelder-Mead from the best within one spacing of it.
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

Result finish(const Problem& p, Result r) {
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
  return finish(p, r);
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
    if (m.value < best.search_value) best.search_value = m.value, best.x = m.x, best.make = make;
  }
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
        if (m.value < best.search_value) best.search_value = m.value, best.x = m.x, best.make = make;
      }
    }
  }
  return finish(p, best);
}

// Case 3: two switches each for hip and knee (extension windows), the right
// leg shifted. The search starts from case 1b's synchronised optimum and has
// to separate hip from knee: the learning step the seed describes.
Result case3(const Problem& p, double start, const Result& synchronised) {
  Result r;
  r.name = "case3";
  r.start = start;
  r.make = [](const std::vector<double>& x) {
    return Schedule{window(x[0], x[1]), window(x[2], x[3]), RightLeg::kShifted};
  };
  const double on = synchronised.x[0];
  const std::vector<double> guess = {on, on + kPi, on, on + kPi};
  std::vector<double> lower, upper;
  for (double x : guess) lower.push_back(x - kPi / 2), upper.push_back(x + kPi / 2);
  const Minimum m = minimize([&](const std::vector<double>& x) { return evaluate(p, r.make(x), start, p.search); },
                             guess, lower, upper, kScanSpacing, 600);
  r.x = m.x;
  r.search_value = m.value;
  r.evaluations = m.evaluations;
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
  j["theta4_0_deg"] = deg(r.start);
  j["hip"] = joint_json(r.schedule.hip);
  j["knee"] = joint_json(r.schedule.knee);
  j["right_leg"] = r.schedule.right == RightLeg::kShifted ? "shifted" : "opposite";
  j["completed"] = r.final.completed;
  j["time_s"] = r.final.time;
  j["search_time_s"] = r.search_value;
  j["evaluations"] = r.evaluations;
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

void run(const StudyArgs& args, StudyOutput& out) {
  allow_options(args, "learning", {"torque", "starts", "time_limit"});
  const auto wall_start = std::chrono::steady_clock::now();
  RunOptions search;
  search.torque = option(args, "torque", 20);
  search.time_limit = option(args, "time_limit", 2);
  if (!(search.torque > 0) || !std::isfinite(search.torque))
    throw Error("learning: torque must be positive (got " + number(search.torque) + " N m)");
  if (!(search.time_limit > 0) || !std::isfinite(search.time_limit))
    throw Error("learning: time_limit must be positive (got " + number(search.time_limit) + " s)");
  const double starts_option = option(args, "starts", 12);
  if (!(starts_option >= 1 && starts_option <= 360) || starts_option != std::floor(starts_option))
    throw Error("learning: starts must be a whole number from 1 to 360 (got " + number(starts_option) + ")");
  const int starts = static_cast<int>(starts_option);
  RunOptions final = search;
  final.rtol = 1e-10;

  const Model model = configured_model("bicycle_1dof", args);
  const Problem problem{model, turning_points(model), search, final};

  std::vector<std::vector<Result>> results;
  for (int k = 0; k < starts; ++k) {
    const double start = kTwoPi * k / starts;
    std::vector<Result> row;
    row.push_back(analytic(problem, start, true));
    row.push_back(analytic(problem, start, false));
    row.push_back(case1a(problem, start));
    row.push_back(case1b(problem, start));
    row.push_back(case2(problem, start, row[2]));
    row.push_back(case3(problem, start, row[3]));
    for (auto& r : row)
      if (r.name != "analytic_ref6") check_perturbations(problem, r);
    results.push_back(row);
  }

  std::ostringstream csv;
  csv << "case,theta4_0_deg,hip_switch1_deg,hip_switch2_deg,hip_after_switch1,knee_switch1_deg,knee_switch2_deg,"
         "knee_after_switch1,right_leg,time_s\n";
  for (const auto& row : results)
    for (const auto& r : row)
      csv << r.name << "," << fixed(deg(r.start), 4) << "," << joint_cells(r.schedule.hip) << ","
          << joint_cells(r.schedule.knee) << "," << (r.schedule.right == RightLeg::kShifted ? "shifted" : "opposite")
          << "," << (r.final.completed ? fixed(r.final.time, 9) : "") << "\n";
  write_file_atomic(out.path("optima.csv"), csv.str());

  nlohmann::ordered_json cases;
  for (size_t c = 0; c < results[0].size(); ++c) {
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const auto& row : results) list.push_back(to_json(row[c]));
    cases[results[0][c].name] = list;
  }
  const TurningPoints& tp = problem.turning;
  out.summary["model"] = model.name();
  out.summary["parameters"] =
      model.changed_parameters().empty() ? "defaults (upright, Table A.1)" : model.changed_parameters();
  out.summary["torque_N_m"] = search.torque;
  out.summary["turning_points_deg"] = {{"theta1_l_min", deg(tp.hip_min)},
                                       {"theta1_l_max", deg(tp.hip_max)},
                                       {"knee_l_min", deg(tp.knee_min)},
                                       {"knee_l_max", deg(tp.knee_max)}};
  out.summary["cases"] = cases;
  out.summary["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
}

}  // namespace

BIODYN_REGISTER_STUDY(kLearning, "learning",
                      "seed 001 section 2.4, Tables 2.2-2.4: minimum revolution time with bang-bang hip and knee torques",
                      "bicycle_1dof", "torque=20: N m; starts=12: starting crank angles; time_limit=2: s", run);

}  // namespace biodyn::studies
