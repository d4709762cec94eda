// biodyn optimize PROBLEM.yaml: direct-collocation optimal control.
#include <algorithm>
#include <cmath>
#include <cctype>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "biodyn/load_model.hpp"
#include "biodyn/finite.hpp"
#include "biodyn/io.hpp"
#include "biodyn/problem_file.hpp"
#include "biodyn/replay.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/simulate.hpp"
#include "biodyn/units.hpp"
#include "cli.hpp"

namespace biodyn::cli {
namespace {

// The solution's columns, "name [unit]" (the CSV) or bare names (the .sto,
// OpenSim's format, whose header has no units).
std::vector<std::string> solution_columns(const Model& model, bool units) {
  std::vector<std::string> columns = {header_cell("t", "s")};
  for (int order = 0; order < 3; ++order)
    for (const auto& c : header_cells(model, Quantity::kCoordinate, order == 0 ? "" : order == 1 ? "_d" : "_dd", order))
      columns.push_back(c);
  for (Quantity kind : {Quantity::kInput, Quantity::kOutput, Quantity::kConstraintForce})
    for (const auto& c : header_cells(model, kind)) columns.push_back(c);
  // Muscles: a muscle's input column is its excitation; then its activation
  // and tendon force (the names simulate's CSV uses).
  const ModelInfo& info = model.info();
  for (const char* quantity : {"activation", "tendon_force"})
    for (int m = 0; m < info.num_muscles; ++m)
      columns.push_back(header_cell(std::string(info.muscles[m].name) + "_" + quantity,
                                    std::string(quantity) == "activation" ? "1" : "N"));
  if (!units)
    for (auto& c : columns) c = c.substr(0, c.rfind(" ["));
  return columns;
}

std::vector<double> solution_row(const OptimalControlSolution& s, int p) {
  std::vector<double> row = {s.times[p]};
  for (const Eigen::MatrixXd* m : {&s.q, &s.qd, &s.qdd, &s.u, &s.outputs, &s.constraint_forces, &s.activations,
                                   &s.tendon_forces})
    for (int c = 0; c < m->cols(); ++c) row.push_back((*m)(p, c));
  return row;
}

// OpenSim Storage (.sto): a header, then tab-separated columns.
std::string storage_text(const std::string& name, const Model& model, const OptimalControlSolution& s) {
  const auto columns = solution_columns(model, false);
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

// The optimal inputs as channels, linear in time between the collocation
// points, and integrator options that step on the points. With `period` > 0
// (the duration) the table repeats: its breaks are the points but the last,
// which is the first one a period later, so the last interval runs to the
// value at the start (the same as at the end when the inputs are periodic;
// `input_jump` gives the largest difference).
// max_j |u_j(T) - u_j(0)|: what repeating the inputs changes at the period's end.
double input_jump(const OptimalControlSolution& s) {
  const long last = s.u.rows() - 1;
  return s.u.cols() == 0 ? 0.0 : (s.u.row(last) - s.u.row(0)).cwiseAbs().maxCoeff();
}


}  // namespace


namespace {

// Three panels (independent coordinates, their rates, the inputs) from the
// CSV; legend entries are its header cells (with units), axis labels carry
// the unit the curves share.
void plot(const std::string& png, const Model& model, const std::string& title, const std::string& csv) {
  const ModelInfo& info = model.info();
  const int nq = info.num_coordinates, nu = info.num_inputs;
  const auto columns = solution_columns(model, true);
  auto panel = [&](const std::string& quantity, const std::vector<int>& cols) {
    std::vector<std::string> units;  // of the header cells "name [unit]"
    for (int c : cols) {
      const std::string& cell = columns[c];
      units.push_back(cell.substr(cell.rfind(" [") + 2, cell.size() - cell.rfind(" [") - 3));
    }
    const std::string unit = common_unit(units);
    std::string out = "set ylabel '" + (unit.empty() ? quantity : header_cell(quantity, unit)) + "'\nplot ";
    for (size_t i = 0; i < cols.size(); ++i)
      out += (i ? ", " : "") + gnuplot_string(csv) + " skip 1 using 1:" + std::to_string(cols[i] + 1) +
             " with linespoints pt 7 ps 0.4 title '" + columns[cols[i]] + "'";
    return (cols.empty() ? out + "0 notitle" : out) + "\n";
  };
  std::vector<int> coordinates, rates, inputs;
  for (int i = 0; i < info.num_independent; ++i)
    coordinates.push_back(1 + info.independent_index[i]), rates.push_back(1 + nq + info.independent_index[i]);
  for (int j = 0; j < nu; ++j) inputs.push_back(1 + 3 * nq + j);
  std::ostringstream script;
  std::string safe;  // the title in single quotes: letters, digits and "_.-:, " only
  for (char c : title) safe += std::isalnum(static_cast<unsigned char>(c)) || std::strchr("_.-:, ", c) ? c : '_';
  script << "set datafile separator ','\nset grid\nset key outside right\nset lmargin at screen 0.08\nset rmargin at screen 0.80\nset multiplot layout 3,1 title '" << safe
         << "'\nset xlabel 't [s]'\n"
         << panel("coordinate", coordinates) << panel("rate", rates) << panel("input", inputs) << "unset multiplot\n";
  render_plot(png, script.str(), 1100, 1000);
}

// Repeats the periodic optimal inputs over `cycles` periods and returns, per
// cycle, the largest difference of the independent coordinates (less the
// periodic offsets) and rates from the start of the optimal cycle.
// With `feedback`, a PD correction towards the optimal cycle (5 Hz, critically
// damped, as generalised accelerations mapped to the inputs by the
// pseudo-inverse of B_r) stabilises the open-loop-unstable repetition;
// `largest_correction` is then the largest |correction| over the inputs.
// A cycle the simulator cannot finish ends the repetition: `failure` says
// why, `drift` holds the cycles before it.
struct Repeat {
  std::vector<double> drift;
  double largest_correction = 0;
  std::string failure;
};

Repeat repeat_cycles(const Model& model, const OptimalControlProblem& problem, const OptimalControlSolution& s,
                     int cycles, bool feedback) {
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
  Repeat out;
  try {
    sim.reset(0.0, q0.data(), qd0.data());
    for (int k = 1; k <= cycles; ++k) {
      sim.run(k * s.duration, 0.0, [](double, Data&) {});
      double d = 0;
      for (int i = 0; i < ni; ++i) {
        const int c = info.independent_index[i];
        d = std::max({d, std::abs(sim.data().q[c] - q0[i] - k * offset[i]), std::abs(sim.data().qd[c] - qd0[i])});
      }
      out.drift.push_back(d);
    }
  } catch (const Error& e) {
    out.failure = "cycle " + std::to_string(out.drift.size() + 1) + " of " + std::to_string(cycles) + ": " + e.what();
  }
  out.largest_correction = worst;
  return out;
}

// What stopped Ipopt short of convergence, for the one-line error.
std::string not_converged(const OptimalControlProblem& problem, const OptimalControlSolution& s) {
  std::string why;
  if (s.status == "Solved_To_Acceptable_Level") {
    char tol[32];
    std::snprintf(tol, sizeof tol, "%g", problem.tolerance);
    why = ": stopped at its acceptable level, not at the tolerance " + std::string(tol);
  } else if (s.status == "Maximum_Iterations_Exceeded") {
    why = ": stopped at its iteration limit, max_iterations " + std::to_string(problem.max_iterations);
  }
  return "Ipopt did not converge (" + s.status + " after " + std::to_string(s.iterations) + " iterations" + why + ")";
}

}  // namespace

int command_optimize(const Options& o) {
  if (o.positional.empty()) throw UsageError("no problem file given (biodyn optimize PROBLEM.yaml)");
  if (o.positional.size() > 1) throw UsageError("unexpected argument " + quote(o.positional[1]));
  ProblemFile file = read_problem_file(o.positional[0], [&](std::string_view n) -> const ModelInfo& {
    return find_model(model_near(std::string(n), o.positional[0]));
  });
  OptimalControlProblem& problem = file.problem;
  if (o.values.count("--intervals")) {
    const double n = parse_number(o.values.at("--intervals"), "--intervals");
    if (n < 2 || n != std::floor(n) || n > 100000)
      throw Error("--intervals must be a whole number from 2 to 100000, got " + quote(o.values.at("--intervals")));
    problem.intervals = static_cast<int>(n);
  }
  if (o.values.count("--guess")) problem.guess = read_guess_csv(file.model, o.values.at("--guess"));
  int cycles = 0;  // --repeat
  if (o.values.count("--repeat")) {
    const double n = parse_number(o.values.at("--repeat"), "--repeat");
    if (n < 1 || n != std::floor(n) || n > 10000)
      throw Error("--repeat must be a whole number of cycles from 1 to 10000, got " + quote(o.values.at("--repeat")));
    if (problem.periodic.empty()) throw Error("--repeat needs a periodic problem (periodic: in " + file.path + ")");
    cycles = static_cast<int>(n);
  }
  if (o.values.count("--progress") && o.values.at("--progress") != "no" && o.values.at("--progress") != "yes")
    throw UsageError("--progress: expected yes or no, got " + quote(o.values.at("--progress")));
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
  if (!o.values.count("--out") && !prefix.empty())
    if (const std::string why = outside_folder_problem(prefix, false); !why.empty())
      throw Error(file.path + ": output: '" + prefix + "' " + why +
                  " (a problem file writes under the current folder; --out PREFIX writes elsewhere)");
  if (prefix.empty()) prefix = "results/" + std::filesystem::path(file.path).stem().string();

  const OptimalControlSolution s = solve(file.model, problem);

  // The .csv, .sto, .png and .json are one output set, the JSON renamed
  // last; a run that did not converge goes to PREFIX.partial.* and leaves
  // an earlier result in place.
  OutputSet outputs;
  const std::string csv_tmp = outputs.add(prefix + ".csv");
  {
    CsvWriter csv(csv_tmp, solution_columns(file.model, true));
    for (size_t p = 0; p < s.times.size(); ++p) csv.row(solution_row(s, static_cast<int>(p)));
  }
  write_file_atomic(outputs.add(prefix + ".sto"),
                    storage_text(std::filesystem::path(file.path).stem().string(), file.model, s));
  const bool complete = s.converged;
  const auto final_name = [&](const std::string& extension) {
    return complete ? prefix + extension : partial_path(prefix + extension);
  };
  const Replay r = replay(file.model, s);

  ordered_json out;
  out["problem"] = file.path;
  out["model"] = info.name;
  out["status"] = s.status;
  out["converged"] = s.converged;
  out["objective"] = s.objective;
  out["final_time"] = s.duration;
  out["iterations"] = s.iterations;
  out["solve_time"] = s.solve_seconds;
  out["solve_cpu_time"] = s.solve_cpu_seconds;
  out["intervals"] = problem.intervals;
  out["transcription"] = problem.transcription == OptimalControlProblem::Transcription::kTrapezoidal
                             ? "trapezoidal" : "hermite-simpson";
  out["max_constraint_violation"] = s.max_constraint_violation;
  // The figures of a requested result that failed are not given (a partial
  // error would read as a result); the failure is, and the command fails.
  std::vector<std::string> failures;
  if (r.failure.empty()) {
    out["max_state_error"] = std::max(r.coordinate_error, r.rate_error);
    out["max_coordinate_error"] = r.coordinate_error;
    out["max_rate_error"] = r.rate_error;
  } else {
    out["resimulation_failure"] = r.failure;
    failures.push_back("the re-simulation of the optimal inputs failed: " + r.failure);
  }
  Repeat open_loop, feedback;
  if (cycles > 0) {
    out["repeat_cycles"] = cycles;
    out["repeat_input_jump"] = input_jump(s);
    open_loop = repeat_cycles(file.model, problem, s, cycles, false);
    out["repeat_open_loop_drift"] = open_loop.drift;
    if (!open_loop.failure.empty()) {
      out["repeat_open_loop_failure"] = open_loop.failure;
      failures.push_back("the open-loop repetition failed at " + open_loop.failure);
    }
    feedback = repeat_cycles(file.model, problem, s, cycles, true);
    out["repeat_feedback_drift"] = feedback.drift;
    out["repeat_feedback_largest_correction"] = feedback.largest_correction;
    out["largest_optimal_input"] = s.u.cwiseAbs().maxCoeff();
    if (!feedback.failure.empty()) {
      out["repeat_feedback_failure"] = feedback.failure;
      failures.push_back("the repetition with feedback failed at " + feedback.failure);
    }
  }
  ordered_json files = {final_name(".csv"), final_name(".sto")};
  try {
    plot(outputs.add(prefix + ".png"), file.model,
         std::string(info.name) + ": optimal control, " + std::filesystem::path(file.path).stem().string(), csv_tmp);
    files.push_back(final_name(".png"));
  } catch (const Error& e) {
    out["plot_failure"] = e.what();
    failures.push_back("the plot failed: " + std::string(e.what()));
  }
  files.push_back(final_name(".json"));
  out["files"] = files;
  // Maxima over quantities of different units (coordinates and rates) are
  // numbers in SI units, "1"; the objective is in its weights' units, "1".
  std::vector<std::string> ind, rates;
  for (int k = 0; k < info.num_independent; ++k) {
    ind.push_back(coordinate_unit(file.model, info.independent_index[k]));
    rates.push_back(rate_unit(file.model, info.independent_index[k]));
  }
  const auto unit_or_one = [](const std::string& u) { return u.empty() ? std::string("1") : u; };
  Units units;
  units.set("objective", "1").set("final_time", "s").set("solve_time", "s").set("solve_cpu_time", "s");
  units.set("max_constraint_violation", "1").set("max_state_error", "1");
  units.set("max_coordinate_error", unit_or_one(common_unit(ind))).set("max_rate_error", unit_or_one(common_unit(rates)));
  const std::string input_units = unit_or_one(common_unit(units_of(file.model, Quantity::kInput)));
  units.set("repeat_input_jump", input_units).set("repeat_open_loop_drift", "1").set("repeat_feedback_drift", "1");
  units.set("repeat_feedback_largest_correction", input_units).set("largest_optimal_input", input_units);
  units.retain([&](const std::string& key) { return out.contains(key); });  // the keys this run wrote
  out["units"] = units.json<ordered_json>();
  check_finite_json(out, prefix + ".json");
  write_file_atomic(outputs.add_summary(prefix + ".json"), out.dump(2) + "\n");
  if (complete)
    outputs.commit();
  else
    outputs.commit_partial();
  if (o.json) std::cout << out.dump(2) << "\n";
  if (!s.converged)
    throw Error(not_converged(problem, s) + "; the last iterate is in " + final_name(".csv") +
                ", marked not converged in " + final_name(".json") + "; " + prefix + ".* are left as they were");
  if (!o.json) {
    // The figures of the JSON summary, as printed there (%.3g of the same values).
    std::printf("%s: %s, objective %.9g, final time %.9g s, %d iterations, %.3f s; ", file.path.c_str(),
                s.status.c_str(), s.objective, s.duration, s.iterations, s.solve_seconds);
    if (r.failure.empty()) std::printf("re-simulated state error %.3g", std::max(r.coordinate_error, r.rate_error));
    else std::printf("re-simulation failed");
    if (cycles > 0) {
      const auto last = [](const Repeat& rep) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.3g after cycle %zu", rep.drift.empty() ? 0.0 : rep.drift.back(),
                      rep.drift.size());
        return rep.drift.empty() ? std::string("failed in cycle 1") : std::string(buf) + (rep.failure.empty() ? "" : ", then failed");
      };
      std::printf("; %d cycles: open-loop drift %s, with feedback %s (largest correction %.3g)", cycles,
                  last(open_loop).c_str(), last(feedback).c_str(), feedback.largest_correction);
    }
    std::printf("; wrote %s.{csv,sto,json%s}\n", prefix.c_str(), out.contains("plot_failure") ? "" : ",png");
  }
  if (!failures.empty()) {
    std::string all;
    for (const auto& f : failures) all += (all.empty() ? "" : "; ") + f;
    throw Error(all + " (the rest is in " + prefix + ".json)");
  }
  return 0;
}

}  // namespace biodyn::cli
