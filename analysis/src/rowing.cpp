#include "biodyn/analysis/rowing.hpp"

#include <algorithm>
#include <cmath>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/analysis/cycling.hpp"

namespace biodyn::studies::rowing {

Rower::Rower(const Model& m)
    : model(m),
      q1(m.coordinate_index("q1")),
      q2(m.coordinate_index("q2")),
      q3(m.coordinate_index("q3")),
      torque(m.input_index("T_knee")),
      knee(m.output_index("knee_angle")),
      slider_power(m.output_index("slider_power")),
      num_segments(m.num_segments()),
      catch_q1(rad(kCatchQ1Deg)),
      torso_mass(m.parameters()[m.parameter_index("m3")]) {
  Data data(m);
  assemble(m, data, &catch_q1);
  catch_knee = kPi / 2 + data.q[q2] - data.q[q1];
}

CallbackInputs torque_inputs(const Rower& rower, TorqueCurve curve) {
  const int input = rower.torque, n = rower.model.num_inputs();
  return CallbackInputs([curve = std::move(curve), input, n](double t, const Model&, const Data&, double* u) {
    for (int j = 0; j < n; ++j) u[j] = 0.0;
    u[input] = curve(t);
  });
}

namespace {

// The knee is the included angle pi/2 + q2 - q1 (models.md section 1).
double knee_rate(const Rower& r, const Data& d) { return d.qd[r.q2] - d.qd[r.q1]; }

StrokeSample make_sample(const Rower& r, double t, Data& d, double work) {
  compute_energy(r.model, d);
  compute_outputs(r.model, d);
  StrokeSample s;
  s.t = t;
  const int idx[3] = {r.q1, r.q2, r.q3};
  for (int k = 0; k < 3; ++k) s.q[k] = d.q[idx[k]], s.qd[k] = d.qd[idx[k]], s.qdd[k] = d.qdd[idx[k]];
  s.torque = d.u[r.torque];
  s.knee = d.outputs[r.knee];
  s.knee_rate = knee_rate(r, d);
  s.slider_power = d.outputs[r.slider_power];
  s.slider_force = r.torso_mass * s.qdd[2];
  s.knee_power = s.torque * s.knee_rate;
  s.energy = d.energy;
  s.work = work;
  return s;
}

}  // namespace

Stroke simulate_stroke(const Rower& rower, const InputSchedule& inputs, double q1_0, double q1d_0,
                       const StrokeOptions& options) {
  const Model& model = rower.model;
  const SimulationOptions sim_options{options.rtol, options.rtol * 1e-2};
  Simulator sim(model, inputs, sim_options);
  std::vector<Event> events;
  if (options.stop_at_catch)
    events.push_back({"catch", Event::Source::kOutput, rower.knee, rower.catch_knee, -1, true});
  if (options.stop_at_full_extension)
    events.push_back({"full_extension", Event::Source::kOutput, rower.knee, kPi, +1, true});
  sim.set_events(events);
  sim.reset(0.0, &q1_0, &q1d_0);

  Stroke stroke;
  std::vector<StrokeSample> samples;
  double e0 = 0;
  sim.run(options.duration, options.interval, [&](double t, Data& d) {
    StrokeSample s = make_sample(rower, t, d, sim.work());
    if (samples.empty()) e0 = s.energy[s.energy.size() - 1];
    stroke.max_balance_error =
        std::max(stroke.max_balance_error, std::abs(s.energy[s.energy.size() - 1] - e0 - s.work));
    stroke.max_constraint_residual = std::max(stroke.max_constraint_residual, constraint_residual(model, d));
    samples.push_back(std::move(s));
  });
  stroke.end_time = sim.time();
  for (const EventRecord& f : sim.fired())
    if (sim.events()[f.event].terminal) stroke.end = sim.events()[f.event].name;
  stroke.q1_end = sim.data().q[rower.q1];
  stroke.q1d_end = sim.data().qd[rower.q1];
  stroke.work = sim.work();
  stroke.energy_change = samples.back().energy[samples.back().energy.size() - 1] - e0;
  stroke.steps = sim.steps();
  stroke.rhs_evaluations = sim.rhs_evaluations();

  // Turning points of the knee between samples, refined by integrating again
  // from the sample before (a probe without events).
  Simulator probe(model, inputs, sim_options);
  auto rate_at = [&](const StrokeSample& from, double t) {
    Data& d = probe.data();
    const int idx[3] = {rower.q1, rower.q2, rower.q3};
    for (int k = 0; k < 3; ++k) d.q[idx[k]] = from.q[k], d.qd[idx[k]] = from.qd[k];
    probe.reset_from_data(from.t);
    if (t > from.t) probe.run(t, 0, nullptr);
    return knee_rate(rower, probe.data());
  };
  stroke.knee_max = stroke.knee_min = samples.front().knee;
  stroke.knee_max_time = stroke.knee_min_time = samples.front().t;
  auto consider = [&](double t, double knee) {
    if (knee > stroke.knee_max) stroke.knee_max = knee, stroke.knee_max_time = t;
    if (knee < stroke.knee_min) stroke.knee_min = knee, stroke.knee_min_time = t;
  };
  consider(samples.back().t, samples.back().knee);
  for (size_t i = 0; i + 1 < samples.size(); ++i) {
    const StrokeSample &a = samples[i], &b = samples[i + 1];
    if (a.knee_rate == 0 || (a.knee_rate > 0) == (b.knee_rate > 0) || b.knee_rate == 0) continue;
    const double t = refine_root([&](double x) { return rate_at(a, x); }, a.t, b.t, a.knee_rate, b.knee_rate, 1e-13);
    rate_at(a, t);
    compute_outputs(model, probe.data());
    const double knee = probe.data().outputs[rower.knee];
    consider(t, knee);
    if (!stroke.finish_found && a.knee_rate > 0) {
      stroke.finish_found = true;
      stroke.finish_time = t;
      stroke.finish_knee = knee;
    }
  }
  if (options.keep_samples) stroke.samples = std::move(samples);
  return stroke;
}

Stroke stroke_from_catch(const Rower& rower, const TorqueCurve& curve, const StrokeOptions& options) {
  const CallbackInputs inputs = torque_inputs(rower, curve);
  return simulate_stroke(rower, inputs, rower.catch_q1, 0.0, options);
}

ShootingResult calibrate_ramp(const Rower& rower, const Ramp& guess, const StrokeOptions& options) {
  StrokeOptions o = options;
  o.keep_samples = false;
  o.interval = 0.01;
  o.stop_at_catch = o.stop_at_full_extension = true;
  o.duration = std::max(o.duration, 2 * kPeriod);
  auto residual = [&](const Eigen::VectorXd& p) {
    if (!(p[1] > 0)) throw Error("rowing: the ramp's zero crossing must be after t = 0");
    const Stroke s = stroke_from_catch(rower, Ramp{p[0], p[1]}, o);
    if (s.end != "catch" || !s.finish_found)
      throw Error("rowing: the knee does not turn and come back to the catch (" + s.end + ")");
    // Both parts weighted alike: a radian and a second.
    return Eigen::Vector2d(s.finish_knee - rad(kFinishKneeDeg), s.end_time - kPeriod);
  };
  ShootingOptions newton_options;
  newton_options.tolerance = 1e-11;
  return shooting_newton(residual, Eigen::Vector2d(guess.torque, guess.zero), Eigen::Vector2d(1e-5, 1e-7), newton_options);
}

ShootingResult shooting_newton(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& guess,
                    const Eigen::VectorXd& h, const ShootingOptions& options) {
  ShootingResult result;
  result.x = guess;
  const Eigen::Index n = guess.size();
  Eigen::VectorXd r;
  try {
    r = f(result.x);
  } catch (const Error& e) {
    result.failure = std::string("at the guess: ") + e.what();
    return result;
  }
  double norm = r.norm();
  result.residual_norms.push_back(norm);
  Eigen::MatrixXd jacobian(r.size(), n);
  while (true) {
    if (norm <= options.tolerance) {
      result.converged = true;
      return result;
    }
    if (result.iterations >= options.max_iterations) {
      result.failure = "no convergence in " + std::to_string(options.max_iterations) + " iterations";
      return result;
    }
    try {
      for (Eigen::Index j = 0; j < n; ++j) {
        Eigen::VectorXd plus = result.x, minus = result.x;
        plus[j] += h[j];
        minus[j] -= h[j];
        jacobian.col(j) = (f(plus) - f(minus)) / (2 * h[j]);
      }
    } catch (const Error& e) {
      result.failure = std::string("finite-difference Jacobian: ") + e.what();
      return result;
    }
    const Eigen::VectorXd step = jacobian.colPivHouseholderQr().solve(-r);
    // Halve the step until the residual falls (a trajectory that fails,
    // e.g. over-extends, counts as no decrease).
    bool accepted = false;
    for (double lambda = 1; lambda >= 1.0 / 1024; lambda /= 2) {
      const Eigen::VectorXd trial = result.x + lambda * step;
      Eigen::VectorXd trial_r;
      try {
        trial_r = f(trial);
      } catch (const Error&) {
        continue;
      }
      if (trial_r.norm() < norm) {
        result.x = trial;
        r = trial_r;
        norm = trial_r.norm();
        accepted = true;
        break;
      }
    }
    ++result.iterations;
    if (!accepted) {
      result.failure = "the residual does not fall along the Newton direction (local minimum of the residual or a "
                       "failing trajectory)";
      return result;
    }
    result.residual_norms.push_back(norm);
  }
}

double Knots::operator()(double x) const {
  if (x <= t.front()) return u.front();
  for (size_t k = 1; k < t.size(); ++k)
    if (x <= t[k]) return u[k - 1] + (u[k] - u[k - 1]) * (x - t[k - 1]) / (t[k] - t[k - 1]);
  return u.back();
}

double PeriodicTorque::operator()(double t) const {
  const double w = 2 * kPi / kPeriod;
  return a0 + a1 * std::sin(w * t) + b1 * std::cos(w * t);
}

StrokeOptions period_options(double rtol) {
  StrokeOptions o;
  o.duration = kPeriod;
  o.rtol = rtol;
  o.stop_at_catch = false;
  o.keep_samples = false;
  return o;
}

Stroke one_period(const Rower& rower, const PeriodicTorque& torque, const Eigen::Vector2d& x,
                  const StrokeOptions& options) {
  const CallbackInputs inputs = torque_inputs(rower, torque);
  Stroke s = simulate_stroke(rower, inputs, x[0], x[1], options);
  if (s.end != "time")
    throw Error("the knee reached full extension at t = " + std::to_string(s.end_time) + " s");
  if (!(s.knee_min > 0)) throw Error("the knee angle fell to " + std::to_string(deg(s.knee_min)) + " deg");
  return s;
}

FixedPoint fixed_point(const Rower& rower, const PeriodicTorque& torque, const Eigen::Vector2d& guess, double rtol) {
  const StrokeOptions options = period_options(rtol);
  // Residual S(x) - x; the rate error counts as radians (times 1 s).
  auto residual = [&](const Eigen::VectorXd& x) {
    const Stroke s = one_period(rower, torque, x, options);
    return Eigen::Vector2d(s.q1_end - x[0], s.q1d_end - x[1]);
  };
  FixedPoint fp;
  ShootingOptions newton_options;
  newton_options.tolerance = 1e-10;
  fp.newton = shooting_newton(residual, guess, Eigen::Vector2d(1e-6, 1e-6), newton_options);
  if (fp.newton.converged) fp.stroke = one_period(rower, torque, fp.newton.x, options);
  return fp;
}

// The seed's way, an inner fixed-point solve inside an outer torque
// iteration, fails as soon as an inner solve does (the saddle orbits jump or
// vanish as the torque changes); solving state and torque together does not.
SteadyStroke find_steady_stroke(const Rower& rower, const SteadySearch& search) {
  SteadyStroke result;
  result.torque = search.torque;
  result.first = fixed_point(rower, search.torque, search.state_guess, search.rtol);
  if (!result.first.newton.converged) {
    result.failure = "no fixed point of the stroke map at a0 = " + number(search.torque.a0) + ", a1 = " +
                     number(search.torque.a1) + ", b1 = " + number(search.torque.b1) + " N m from q1 = " +
                     number(deg(search.state_guess[0])) + " deg, q1' = " + number(search.state_guess[1]) +
                     " rad/s: " + result.first.newton.failure;
    return result;
  }
  if (search.adjust == 0) {
    result.fixed_point = result.first;
    result.converged = true;
    return result;
  }
  const int n = search.adjust == 2 ? 4 : 3;
  auto torque_from = [&](const Eigen::VectorXd& x) {
    PeriodicTorque t = search.torque;
    if (n == 4) t.a0 = x[2], t.a1 = x[3];
    else t.a1 = x[2];
    return t;
  };
  Eigen::VectorXd x(n);
  x.head<2>() = result.first.newton.x;
  if (n == 4) x[2] = search.torque.a0, x[3] = search.torque.a1;
  else x[2] = search.torque.a1;
  const Eigen::Vector2d from(result.first.stroke.knee_max, result.first.stroke.knee_min);
  const Eigen::Vector2d to(search.knee_max, search.knee_min);
  const StrokeOptions options = period_options(search.rtol);
  double s = 0, ds = 0.25;
  while (s < 1) {
    const double next = std::min(1.0, s + ds);
    const Eigen::Vector2d target = (1 - next) * from + next * to;
    auto residual = [&](const Eigen::VectorXd& y) {
      const Stroke st = one_period(rower, torque_from(y), y.head<2>(), options);
      Eigen::VectorXd r(n);
      r[0] = st.q1_end - y[0], r[1] = st.q1d_end - y[1], r[2] = st.knee_max - target[0];
      if (n == 4) r[3] = st.knee_min - target[1];
      return r;
    };
    ShootingOptions o;
    o.tolerance = 1e-10;
    o.max_iterations = 12;
    Eigen::VectorXd h = Eigen::VectorXd::Constant(n, 1e-6);
    for (int k = 2; k < n; ++k) h[k] = 1e-5;  // N m
    const ShootingResult r = shooting_newton(residual, x, h, o);
    result.newton_iterations += r.iterations;
    if (r.converged) {
      x = r.x, s = next, ++result.continuation_steps, result.last_step = r;
      ds = std::min(0.5, 1.5 * ds);  // grow the step after a success
    } else if ((ds /= 2) < 1e-3) {
      result.failure = "the torque adjustment stalled at " + number(100 * s) + "% of the way to the targets (knee " +
                       number(deg(target[1])) + " to " + number(deg(target[0])) + " deg): " + r.failure;
      return result;
    } else {
      ++result.halved_steps;
    }
  }
  result.torque = torque_from(x);
  result.fixed_point = fixed_point(rower, result.torque, x.head<2>(), search.rtol);
  if (!result.fixed_point.newton.converged) {
    result.failure = "no fixed point at the adjusted torque: " + result.fixed_point.newton.failure;
    return result;
  }
  result.converged = true;
  return result;
}

}  // namespace biodyn::studies::rowing
