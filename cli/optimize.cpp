// biodyn optimize PROBLEM.yaml: direct-collocation optimal control.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "biodyn/finite.hpp"
#include "biodyn/io.hpp"
#include "biodyn/problem_file.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/simulate.hpp"
#include "cli.hpp"

namespace biodyn::cli {
namespace {

std::vector<std::string> solution_columns(const ModelInfo& info) {
  std::vector<std::string> columns = {"t"};
  for (int i = 0; i < info.num_coordinates; ++i) columns.push_back(info.coordinates[i].name);
  for (int i = 0; i < info.num_coordinates; ++i) columns.push_back(std::string(info.coordinates[i].name) + "_d");
  for (int i = 0; i < info.num_coordinates; ++i) columns.push_back(std::string(info.coordinates[i].name) + "_dd");
  for (int j = 0; j < info.num_inputs; ++j) columns.push_back(info.inputs[j].name);
  for (int k = 0; k < info.num_outputs; ++k) columns.push_back(info.outputs[k].name);
  return columns;
}

std::vector<double> solution_row(const OptimalControlSolution& s, int p) {
  std::vector<double> row = {s.times[p]};
  for (const Eigen::MatrixXd* m : {&s.q, &s.qd, &s.qdd, &s.u, &s.outputs})
    for (int c = 0; c < m->cols(); ++c) row.push_back((*m)(p, c));
  return row;
}

// OpenSim Storage (.sto): a header, then tab-separated columns.
std::string storage_text(const std::string& name, const ModelInfo& info, const OptimalControlSolution& s) {
  const auto columns = solution_columns(info);
  std::ostringstream os;
  os.precision(12);
  os << name << "\nversion=1\nnRows=" << s.times.size() << "\nnColumns=" << columns.size()
     << "\ninDegrees=no\nconverged=" << (s.converged ? "yes" : "no") << "\nendheader\n";
  os << "time";
  for (size_t c = 1; c < columns.size(); ++c) os << "\t" << columns[c];
  os << "\n";
  for (size_t p = 0; p < s.times.size(); ++p) {
    const auto row = solution_row(s, static_cast<int>(p));
    for (size_t c = 0; c < row.size(); ++c) {
      if (!std::isfinite(row[c]))
        throw Error(name + ".sto: refusing to write a non-finite value (" + non_finite_text(row[c]) + ") as " +
                    (c ? columns[c] : std::string("time")) + " in row " + std::to_string(p + 1));
      os << (c ? "\t" : "") << row[c];
    }
    os << "\n";
  }
  return os.str();
}

struct Replay {
  double coordinate_error = 0, rate_error = 0;  // max abs over the points, independent coordinates
  std::string failure;
};

// The optimal inputs as channels, linear in time between the collocation
// points (repeating with `period` > 0), and integrator options that step on
// the points.
std::vector<InputChannel> optimal_inputs(const ModelInfo& info, const OptimalControlSolution& s, double period) {
  std::vector<InputChannel> channels;
  for (int j = 0; j < info.num_inputs; ++j) {
    InputChannel c;
    c.input = j;
    c.shape = InputChannel::Shape::kLinear;
    c.period = period;
    c.breaks = s.times;
    for (size_t p = 0; p < s.times.size(); ++p) c.values.push_back(s.u(p, j));
    channels.push_back(std::move(c));
  }
  return channels;
}

SimulationOptions replay_options(const OptimalControlSolution& s) {
  SimulationOptions options;
  options.rtol = 1e-10;
  options.atol = 1e-12;
  options.max_step = s.duration / (s.times.size() - 1);  // do not step over the inputs' breaks
  return options;
}

// Re-integrates the optimal inputs (piecewise linear in time) with the
// simulator from the optimal initial state and compares the states at the
// collocation points.
Replay replay(const Model& model, const OptimalControlSolution& s) {
  const ModelInfo& info = model.info();
  const int ni = info.num_independent;
  ScheduledInputs inputs(model, optimal_inputs(info, s, 0.0));
  Simulator sim(model, inputs, replay_options(s));
  Eigen::VectorXd q0(ni), qd0(ni);
  for (int i = 0; i < ni; ++i) q0[i] = s.q(0, info.independent_index[i]), qd0[i] = s.qd(0, info.independent_index[i]);
  Replay out;
  try {
    sim.reset(0.0, q0.data(), qd0.data());
    const double dt = s.duration / (s.times.size() - 1);
    sim.run(s.duration, dt, [&](double t, Data& data) {
      const long p = std::lround(t / dt);
      if (p < 0 || p >= static_cast<long>(s.times.size()) || std::abs(t - s.times[p]) > 1e-9 * std::max(1.0, t)) return;
      for (int i = 0; i < ni; ++i) {
        const int k = info.independent_index[i];
        out.coordinate_error = std::max(out.coordinate_error, std::abs(data.q[k] - s.q(p, k)));
        out.rate_error = std::max(out.rate_error, std::abs(data.qd[k] - s.qd(p, k)));
      }
    });
  } catch (const Error& e) {
    out.failure = e.what();
  }
  return out;
}

void plot(const std::string& prefix, const ModelInfo& info, const std::string& csv) {
  const int nq = info.num_coordinates, nu = info.num_inputs;
  std::ostringstream script;
  script << "set datafile separator ','\nset grid\nset key outside right\nset multiplot layout 3,1\n"
         << "set xlabel 'time [s]'\nset ylabel 'coordinates'\nplot ";
  for (int i = 0; i < info.num_independent; ++i) {
    const int k = info.independent_index[i];
    script << (i ? ", " : "") << "'" << csv << "' skip 1 using 1:" << 2 + k << " with linespoints pt 7 ps 0.4 title '"
           << info.coordinates[k].name << " [" << info.coordinates[k].unit << "]'";
  }
  script << "\nset ylabel 'rates'\nplot ";
  for (int i = 0; i < info.num_independent; ++i) {
    const int k = info.independent_index[i];
    script << (i ? ", " : "") << "'" << csv << "' skip 1 using 1:" << 2 + nq + k
           << " with linespoints pt 7 ps 0.4 title '" << info.coordinates[k].name << "_d'";
  }
  script << "\nset ylabel 'inputs'\nplot ";
  for (int j = 0; j < nu; ++j)
    script << (j ? ", " : "") << "'" << csv << "' skip 1 using 1:" << 2 + 3 * nq + j
           << " with linespoints pt 7 ps 0.4 title '" << info.inputs[j].name << " [" << info.inputs[j].unit << "]'";
  script << "\nunset multiplot\n";
  render_plot(prefix + ".png", script.str(), 1100, 1000);
}

// Repeats the periodic optimal inputs over `cycles` periods and returns, per
// cycle, the largest difference of the independent coordinates (less the
// periodic offsets) and rates from the start of the optimal cycle.
// With `feedback`, a PD correction towards the optimal cycle (5 Hz, critically
// damped, as generalised accelerations mapped to the inputs by the
// pseudo-inverse of B_r) stabilises the open-loop-unstable repetition;
// `largest_feedback` then returns the largest |correction| over the inputs.
std::vector<double> repeat_cycles(const Model& model, const OptimalControlProblem& problem,
                                  const OptimalControlSolution& s, int cycles, bool feedback,
                                  double* largest_feedback) {
  const ModelInfo& info = model.info();
  const int ni = info.num_independent;
  ScheduledInputs open_loop(model, optimal_inputs(info, s, s.duration));
  Eigen::VectorXd offset = Eigen::VectorXd::Zero(ni);
  for (const auto& c : problem.periodic)
    if (c.variable.kind == PointVariable::Kind::kCoordinate && info.coordinates[c.variable.index].independent)
      offset[model.independent_position(info.coordinates[c.variable.index].name)] = c.offset;
  const double omega = 2 * M_PI * 5;
  double worst = 0;
  CallbackInputs closed_loop([&](double t, const Model& m, const Data& data, double* u) {
    open_loop.evaluate(t, m, data, u);
    const int cycle = static_cast<int>(std::floor(t / s.duration));
    const double local = t - cycle * s.duration;
    const size_t k = std::min<size_t>(std::upper_bound(s.times.begin(), s.times.end(), local) - s.times.begin(),
                                      s.times.size() - 1);
    const size_t k0 = k == 0 ? 0 : k - 1;
    const double f = k == k0 ? 0 : (local - s.times[k0]) / (s.times[k] - s.times[k0]);
    Eigen::VectorXd acc(ni);
    for (int i = 0; i < ni; ++i) {
      const int c = info.independent_index[i];
      const double q_ref = s.q(k0, c) + f * (s.q(k, c) - s.q(k0, c)) + cycle * offset[i];
      const double qd_ref = s.qd(k0, c) + f * (s.qd(k, c) - s.qd(k0, c));
      acc[i] = -omega * omega * (data.q[c] - q_ref) - 2 * omega * (data.qd[c] - qd_ref);
    }
    const KernelArgs a = m.args(data.q.data(), data.qd.data());
    Eigen::MatrixXd mr(ni, ni), br(ni, info.num_inputs);
    info.reduced_mass_matrix(a, mr.data());
    info.reduced_input_matrix(a, br.data());
    const Eigen::VectorXd du = br.completeOrthogonalDecomposition().solve(mr * acc);
    for (int j = 0; j < info.num_inputs; ++j) u[j] += du[j];
    worst = std::max(worst, du.cwiseAbs().maxCoeff());
  });
  Simulator sim(model, feedback ? static_cast<const InputSchedule&>(closed_loop) : open_loop, replay_options(s));
  Eigen::VectorXd q0(ni), qd0(ni);
  for (int i = 0; i < ni; ++i) q0[i] = s.q(0, info.independent_index[i]), qd0[i] = s.qd(0, info.independent_index[i]);
  sim.reset(0.0, q0.data(), qd0.data());
  std::vector<double> drift;
  for (int k = 1; k <= cycles; ++k) {
    sim.run(k * s.duration, 0.0, [](double, Data&) {});
    double d = 0;
    for (int i = 0; i < ni; ++i) {
      const int c = info.independent_index[i];
      d = std::max({d, std::abs(sim.data().q[c] - q0[i] - k * offset[i]), std::abs(sim.data().qd[c] - qd0[i])});
    }
    drift.push_back(d);
  }
  if (largest_feedback) *largest_feedback = worst;
  return drift;
}

}  // namespace

int command_optimize(const Options& o) {
  if (o.positional.empty()) throw UsageError("no problem file given (biodyn optimize PROBLEM.yaml)");
  if (o.positional.size() > 1) throw UsageError("unexpected argument '" + o.positional[1] + "'");
  ProblemFile file = read_problem_file(o.positional[0], [](std::string_view n) -> const ModelInfo& {
    return find_model(n);
  });
  OptimalControlProblem& problem = file.problem;
  if (o.values.count("--intervals")) {
    const double n = parse_number(o.values.at("--intervals"), "--intervals");
    if (n < 2 || n != std::floor(n)) throw Error("--intervals must be an integer >= 2, got " + o.values.at("--intervals"));
    problem.intervals = static_cast<int>(n);
  }
  if (o.values.count("--guess")) problem.guess = read_guess_csv(file.model, o.values.at("--guess"));
  const bool quiet = o.values.count("--progress") && o.values.at("--progress") == "no";
  std::ostream& log = o.json ? std::cerr : std::cout;
  if (!quiet) {
    problem.progress = [&](int iteration, double objective, double infeasibility) {
      char line[128];
      std::snprintf(line, sizeof line, "iter %4d  objective %.9g  infeasibility %.3g\n", iteration, objective,
                    infeasibility);
      log << line << std::flush;
      return true;
    };
  }
  const ModelInfo& info = file.model.info();
  std::string prefix = o.values.count("--out") ? o.values.at("--out") : file.output;
  if (prefix.empty()) prefix = "results/" + std::filesystem::path(file.path).stem().string();

  const OptimalControlSolution s = solve(file.model, problem);

  {
    CsvWriter csv(prefix + ".csv", solution_columns(info));
    for (size_t p = 0; p < s.times.size(); ++p) csv.row(solution_row(s, static_cast<int>(p)));
  }
  write_file_atomic(prefix + ".sto", storage_text(std::filesystem::path(file.path).stem().string(), info, s));
  const Replay r = replay(file.model, s);

  ordered_json out;
  out["problem"] = file.path;
  out["model"] = info.name;
  out["status"] = s.status;
  out["converged"] = s.converged;
  out["objective"] = s.objective;
  out["final_time"] = s.duration;
  out["iterations"] = s.iterations;
  out["solve_seconds"] = s.solve_seconds;
  out["solve_cpu_seconds"] = s.solve_cpu_seconds;
  out["intervals"] = problem.intervals;
  out["transcription"] = problem.transcription == OptimalControlProblem::Transcription::kTrapezoidal
                             ? "trapezoidal" : "hermite-simpson";
  out["max_constraint_violation"] = s.max_constraint_violation;
  out["max_state_error"] = std::max(r.coordinate_error, r.rate_error);
  out["max_coordinate_error"] = r.coordinate_error;
  out["max_rate_error"] = r.rate_error;
  if (!r.failure.empty()) out["resimulation_failure"] = r.failure;
  if (o.values.count("--repeat")) {
    const double n = parse_number(o.values.at("--repeat"), "--repeat");
    if (n < 1 || n != std::floor(n)) throw Error("--repeat must be a whole number of cycles >= 1");
    if (problem.periodic.empty()) throw Error("--repeat needs a periodic problem (periodic: in " + file.path + ")");
    out["repeat_cycles"] = static_cast<int>(n);
    try {
      out["repeat_open_loop_drift"] = repeat_cycles(file.model, problem, s, static_cast<int>(n), false, nullptr);
    } catch (const Error& e) {
      out["repeat_open_loop_failure"] = e.what();
    }
    try {
      double largest = 0;
      out["repeat_feedback_drift"] = repeat_cycles(file.model, problem, s, static_cast<int>(n), true, &largest);
      out["repeat_feedback_largest_correction"] = largest;
      out["largest_optimal_input"] = s.u.cwiseAbs().maxCoeff();
    } catch (const Error& e) {
      out["repeat_feedback_failure"] = e.what();
    }
  }
  out["csv"] = prefix + ".csv";
  out["sto"] = prefix + ".sto";
  try {
    plot(prefix, info, prefix + ".csv");
    out["plot"] = prefix + ".png";
  } catch (const Error& e) {
    out["plot_failure"] = e.what();
  }
  check_finite_json(out, prefix + ".json");
  write_file_atomic(prefix + ".json", out.dump(2) + "\n");
  if (o.json) std::cout << out.dump(2) << "\n";
  if (!s.converged)
    throw Error("Ipopt did not converge (" + s.status + " after " + std::to_string(s.iterations) +
                " iterations); the last iterate is in " + prefix + ".csv, marked not converged in " + prefix + ".json");
  if (!o.json)
    std::printf("%s: %s, objective %.9g, final time %.9g s, %d iterations, %.3f s; re-simulated state error %.3g; "
                "wrote %s.{csv,sto,json,png}\n",
                file.path.c_str(), s.status.c_str(), s.objective, s.duration, s.iterations, s.solve_seconds,
                std::max(r.coordinate_error, r.rate_error), prefix.c_str());
  return 0;
}

}  // namespace biodyn::cli
