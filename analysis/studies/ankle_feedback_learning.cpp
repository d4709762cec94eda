// ankle_feedback_learning (seed 001, section 3.6, Table 3.1): minimum
// revolution time of bicycle_3dof with bang-bang hip and knee torques and
// PD-controlled ankles (the schedules, the revolution and the searches:
// biodyn/analysis/revolution.hpp).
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

#include "biodyn/analysis/studies/ankle_feedback_learning.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/io.hpp"
#include "biodyn/analysis/cycling.hpp"
#include "biodyn/analysis/parallel.hpp"
#include "biodyn/analysis/report.hpp"

namespace biodyn::studies {
namespace {

constexpr double kTwoPi = 2 * kPi;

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

}  // namespace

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


namespace {

// One start's objective at the tolerance of `o`, through `revolver`.
struct StartObjective {
  Revolver& revolver;
  const Eigen::VectorXd q0;
  const std::vector<ScheduledInputs::Feedback> feedback;
  double start;
  double operator()(const std::vector<double>& x, const RunOptions& o) const {
    return cost(revolver.revolve_from(table_schedule(x), q0, feedback, o), start, o);
  }
};

StartObjective objective(Revolver& revolver, const AnkleResult& r) {
  const Model& model = revolver.model();
  const AnkleControl a{r.seed.kp, r.seed.kv, rad(r.seed.target_deg)};
  return {revolver, ankle_start(model, r.start, a.target), ankle_feedback(model, a), r.start};
}

// BOBYQA from `guess` within half a turn of each angle; r keeps the better.
void search_from(const StartObjective& f, const std::vector<double>& guess, const RunOptions& search, AnkleResult& r) {
  std::vector<double> lower, upper;
  for (double x : guess) lower.push_back(x - kPi / 2), upper.push_back(x + kPi / 2);
  const Minimum m =
      minimize([&](const std::vector<double>& x) { return f(x, search); }, guess, lower, upper, kScanSpacing, 500);
  r.evaluations += m.evaluations;
  if (m.value < r.search_value) r.search_value = m.value, r.x = m.x, r.search_status = m.status;
}

// The same schedule within 1 deg, every angle.
bool same_schedule(const std::vector<double>& a, const std::vector<double>& b) {
  for (size_t j = 0; j < a.size(); ++j)
    if (std::abs(std::remainder(a[j] - b[j], kTwoPi)) > rad(1)) return false;
  return true;
}

}  // namespace

AnkleResult ankle_search(const Model& model, const SeedRow& row, double start, const RunOptions& search,
                         const RunOptions& final) {
  AnkleResult r;
  r.seed = row;
  r.start = start;
  Revolver revolver(model);
  const StartObjective f = objective(revolver, r);
  try {
    f({0, kPi, 0, kPi}, search);
  } catch (const Error& e) {
    r.failure = e.what();
    return r;
  }
  // Guesses: the seed's switch angles, and the best synchronised schedule
  // (hip and knee +U on [s, s + 180 deg)) on a 30 deg scan, which the
  // search then has to separate.
  const std::vector<double> seed = {rad(row.hip_on), rad(row.hip_off), rad(row.knee_on), rad(row.knee_off)};
  {
    RunOptions o = final;
    o.tolerate_failures = true;
    r.seed_schedule = revolver.revolve_from(table_schedule(seed), f.q0, f.feedback, o);
  }
  double best_sync = INFINITY, sync_on = 0;
  for (int k = 0; k < 12; ++k, ++r.evaluations) {
    const double on = rad(30.0 * k);
    const double v = f({on, on + kPi, on, on + kPi}, search);
    if (v < best_sync) best_sync = v, sync_on = on;
  }
  for (const auto& guess : {seed, {sync_on, sync_on + kPi, sync_on, sync_on + kPi}}) search_from(f, guess, search, r);
  return r;
}

void ankle_finish(const Model& model, AnkleResult& r, const RunOptions& search, const RunOptions& final,
                  const std::vector<std::vector<double>>& others) {
  if (!r.failure.empty()) return;
  Revolver revolver(model);
  const StartObjective f = objective(revolver, r);
  // The other starts' optima from here: a search from the best of them, if
  // it beats this start's own, and from the next best while no revolution
  // completes.
  std::vector<std::pair<double, size_t>> ranked;  // (value here, index), stable for ties
  for (size_t k = 0; k < others.size(); ++k) {
    if (same_schedule(others[k], r.x)) continue;
    ranked.emplace_back(f(others[k], search), k);
    ++r.evaluations;
  }
  std::sort(ranked.begin(), ranked.end());
  for (size_t n = 0; n < ranked.size(); ++n) {
    const bool completed = r.search_value < search.time_limit;
    if (completed && (n > 0 || !(ranked[n].first < r.search_value))) break;
    search_from(f, others[ranked[n].second], search, r);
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
  const AnkleControl a{r.seed.kp, r.seed.kv, rad(r.seed.target_deg)};
  // A start where no search completed reports how far its best run got.
  RunOptions reported = final;
  reported.tolerate_failures = true;
  r.final = ankle_revolution(model, r.x, r.start, a, reported);
  r.perturbation = INFINITY;
  const double base = cost(r.final.revolution, r.start, final);
  for (size_t k = 0; k < r.x.size(); ++k)
    for (double sign : {-1.0, 1.0}) {
      std::vector<double> x = r.x;
      x[k] += sign * rad(1.0);
      r.perturbation = std::min(r.perturbation, f(x, polish) - base);
    }
}

AnkleLearningResult compute_ankle_feedback_learning(const Model& model, const AnkleOptions& options,
                                                    Progress* progress) {
  AnkleLearningResult result;
  result.final = options.final;
  result.search = search_options(options.final);
  result.starts = options.starts;
  result.rows = options.rows;
  const size_t rows = options.rows.size(), starts = static_cast<size_t>(options.starts), pieces = rows * starts;
  result.threads = threads_used(options.threads, pieces);
  result.results.assign(rows, std::vector<AnkleResult>(starts));
  // Every row and start at once, in two rounds: each start's own searches,
  // then each start from the other starts' optima (the switch angles are
  // crank angles, the same for every start) and polished. The second round
  // reads the first's results only, so nothing depends on which thread ran
  // what or in which order.
  const auto say = [&](const char* round, size_t finished) {
    if (progress)
      (*progress)(std::string(round) + ": " + std::to_string(finished) + "/" + std::to_string(pieces) +
                  " row-starts (" + std::to_string(rows) + " rows of Table 3.1, " + std::to_string(starts) +
                  " starts; " + std::to_string(result.threads) + " threads)");
  };
  parallel_for(
      pieces, options.threads,
      [&](size_t k) {
        const size_t i = k / starts, j = k % starts;
        result.results[i][j] = ankle_search(model, kTable31[options.rows[i]], kTwoPi * j / options.starts,
                                            result.search, result.final);
      },
      [&](size_t, size_t finished) { say("searched from the seed's and synchronised schedules", finished); });
  // Each row's optima that completed at the search tolerance, one per
  // schedule, in start order, each followed by its mirror image: the model is
  // symmetric (left and right legs swapped, right leg opposite), so a schedule
  // from theta4_0 does from theta4_0 + 180 deg what its mirror, on' = off -
  // 180 deg and off' = on + 180 deg for hip and knee, does from theta4_0.
  std::vector<std::vector<std::vector<double>>> found(rows);
  for (size_t i = 0; i < rows; ++i)
    for (const AnkleResult& r : result.results[i]) {
      if (!r.failure.empty() || !(r.search_value < result.search.time_limit)) continue;
      for (const std::vector<double>& x : {r.x, std::vector<double>{r.x[1] - kPi, r.x[0] + kPi, r.x[3] - kPi, r.x[2] + kPi}}) {
        const auto same = [&](const std::vector<double>& y) { return same_schedule(x, y); };
        if (std::none_of(found[i].begin(), found[i].end(), same)) found[i].push_back(x);
      }
    }
  parallel_for(
      pieces, options.threads,
      [&](size_t k) {
        const size_t i = k / starts, j = k % starts;
        ankle_finish(model, result.results[i][j], result.search, result.final, found[i]);
      },
      [&](size_t, size_t finished) { say("searched from the other starts' optima and polished", finished); });
  return result;
}

const AnkleResult* fastest(const std::vector<AnkleResult>& row) {
  const AnkleResult* best = nullptr;
  for (const AnkleResult& r : row)
    if (r.failure.empty() && r.final.revolution.completed &&
        (!best || r.final.revolution.time < best->final.revolution.time))
      best = &r;
  return best;
}

namespace {

// ----- output -------------------------------------------------------------------

// The units of the summary's numbers (units_of).
std::map<std::string, std::string> units() {
  std::map<std::string, std::string> u = revolution_units();
  for (const char* key : {"ankle_max_deviation", "phi_range", "theta3_hat", "knee", "hip", "best_theta4_0", "best_knee",
                          "best_hip"})
    u[key] = "rad";
  u["ankle_gain_range"] = "1";
  u["kp"] = "N m/rad";
  u["kv"] = "N m s/rad";
  u["best_time"] = "s";
  return u;
}

nlohmann::ordered_json ankle_run_json(const AnkleRun& run, double target) {
  nlohmann::ordered_json j = revolution_json(run.revolution);
  j["ankle_max_deviation"] = run.ankle_deviation;
  j["phi_range"] = {run.phi_min, run.phi_max};
  j["ankle_gain_range"] = {run.gain_min, run.gain_max};
  j["theta3_hat"] = target;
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
  std::vector<std::string> header = {header_cell("t", "s"), header_cell("theta4", "rad"), header_cell("theta4_rate", "rad/s")};
  for (const char* n : names) header.push_back(header_cell(n, "rad"));
  header.push_back(header_cell("knee_l", "rad"));
  header.push_back(header_cell("knee_r", "rad"));
  for (int k = 0; k < model.num_inputs(); ++k) header.push_back(header_cell(model.info().inputs[k].name, "N m"));
  CsvWriter csv(path, header);
  const int t1l = model.coordinate_index("theta1_l"), t2l = model.coordinate_index("theta2_l");
  const int t1r = model.coordinate_index("theta1_r"), t2r = model.coordinate_index("theta2_r");
  for (const Sample& p : samples) {
    std::vector<double> row = {p.t, p.theta4, p.rate};
    for (const char* n : names) row.push_back(p.q[model.coordinate_index(n)]);
    row.push_back(p.q[t1l] + kPi - p.q[t2l]);
    row.push_back(p.q[t1r] + kPi - p.q[t2r]);
    row.insert(row.end(), p.u.begin(), p.u.end());
    csv.row(row);
  }
  csv.close();
}

void plot_joint_angles(const std::string& csv, const std::string& png, const std::string& title) {
  std::ostringstream plot;
  plot << "set title '" << title << "'\nset xlabel 'time [s]'\nset ylabel 'angle [deg]'\nset grid\n"
       << "set key outside right\nset datafile separator ','\nplot "
       << gnuplot_string(csv) << " skip 1 using 1:($2*180/pi) with lines lw 2 lc rgb 'black' title 'theta4 (crank)', \\\n"
       << "     '' skip 1 using 1:($4*180/pi) with lines lw 2 lc rgb 'blue' title 'theta1_l (thigh)', \\\n"
       << "     '' skip 1 using 1:($5*180/pi) with lines lw 2 lc rgb 'red' title 'theta2_l (calf)', \\\n"
       << "     '' skip 1 using 1:($6*180/pi) with lines lw 2 lc rgb 'dark-green' title 'theta3_l (foot)', \\\n"
       << "     '' skip 1 using 1:($7*180/pi) with lines lw 2 dt 2 lc rgb 'blue' title 'theta1_r', \\\n"
       << "     '' skip 1 using 1:($8*180/pi) with lines lw 2 dt 2 lc rgb 'red' title 'theta2_r', \\\n"
       << "     '' skip 1 using 1:($9*180/pi) with lines lw 2 dt 2 lc rgb 'dark-green' title 'theta3_r', \\\n"
       << "     '' skip 1 using 1:($10*180/pi) with lines lw 1 lc rgb 'orange' title 'knee_l'\n";
  render_plot(png, plot.str(), 1200, 650);
}

std::string parameters_text(const Model& model) {
  return model.changed_parameters().empty() ? "defaults (upright, d = 0.6 m)" : model.changed_parameters();
}

// The table's cells of a seed row that come before a start's (row, Kp, Kv,
// theta3_hat) and after it (the seed's time and switch angles).
std::string seed_head(int row, const SeedRow& s) {
  return std::to_string(row + 1) + "," + number(s.kp) + "," + number(s.kv) + "," + fixed(rad(s.target_deg), 8);
}
std::string seed_tail(const SeedRow& s) {
  return number(s.time) + "," + fixed(rad(s.knee_on), 8) + "," + fixed(rad(s.knee_off), 8) + "," +
         fixed(rad(s.hip_on), 8) + "," + fixed(rad(s.hip_off), 8);
}

// One line per row and start: the optimum beside the seed's.
void write_table(const AnkleLearningResult& result, StudyOutput& out) {
  std::ostringstream table;
  table << header_cell("row", "1") << "," << header_cell("kp", "N m/rad") << "," << header_cell("kv", "N m s/rad") << "," << header_cell("theta3_hat", "rad")
        << "," << header_cell("theta4_0", "rad") << "," << header_cell("time", "s");
  for (const char* name : {"knee_on", "knee_off", "hip_on", "hip_off", "ankle_max_deviation", "phi_min", "phi_max"})
    table << "," << header_cell(name, "rad");
  table << "," << header_cell("seed_time", "s");
  for (const char* name : {"seed_knee_on", "seed_knee_off", "seed_hip_on", "seed_hip_off"})
    table << "," << header_cell(name, "rad");
  table << ",status\n";
  for (size_t i = 0; i < result.results.size(); ++i)
    for (const AnkleResult& r : result.results[i]) {
      table << seed_head(result.rows[i], r.seed) << "," << fixed(r.start, 8) << ",";
      if (!r.failure.empty()) {
        std::string quoted = "\"failed: ";
        for (char c : r.failure) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
        table << ",,,,,,,," << seed_tail(r.seed) << "," << quoted << "\"\n";
        continue;
      }
      const bool done = r.final.revolution.completed;
      table << (done ? fixed(r.final.revolution.time, 9) : "") << "," << fixed(wrap_turn(r.x[2]), 8) << ","
            << fixed(wrap_turn(r.x[3]), 8) << "," << fixed(wrap_turn(r.x[0]), 8) << "," << fixed(wrap_turn(r.x[1]), 8)
            << "," << fixed(r.final.ankle_deviation, 8) << "," << fixed(r.final.phi_min, 6) << ","
            << fixed(r.final.phi_max, 6) << "," << seed_tail(r.seed) << "," << status_text(r.final.revolution, r.start)
            << "\n";
    }
  write_file_atomic(out.path("table.csv"), table.str());
}

nlohmann::ordered_json start_json(const AnkleResult& r) {
  nlohmann::ordered_json j;
  j["theta4_0"] = r.start;
  if (!r.failure.empty()) {
    j["failure"] = r.failure;
    return j;
  }
  j["hip"] = joint_json(window(r.x[0], r.x[1]));
  j["knee"] = joint_json(window(r.x[2], r.x[3]));
  const nlohmann::ordered_json measured = ankle_run_json(r.final, rad(r.seed.target_deg));
  for (const auto& [k, v] : measured.items()) j[k] = v;
  j["ankle_range_kept"] = range_check(r.final);
  j["search_time"] = r.search_value;
  j["evaluations"] = r.evaluations;
  j["search_status"] = r.search_status;
  j["polish_status"] = r.polish_status;
  j["perturbation_1deg_min_change"] = r.perturbation;
  j["seed_schedule"] = {{"completed", r.seed_schedule.completed},
                        {"time", r.seed_schedule.time},
                        {"reached", r.seed_schedule.reached},
                        {"failed", r.seed_schedule.failed}};
  return j;
}

nlohmann::ordered_json row_json(int row, const std::vector<AnkleResult>& list) {
  nlohmann::ordered_json entry, per_start = nlohmann::ordered_json::array();
  for (const AnkleResult& r : list) per_start.push_back(start_json(r));
  const SeedRow& s = kTable31[row];
  entry["row"] = row + 1;
  entry["kp"] = s.kp;
  entry["kv"] = s.kv;
  entry["theta3_hat"] = rad(s.target_deg);
  entry["seed"] = {{"time", s.time}, {"knee", {rad(s.knee_on), rad(s.knee_off)}}, {"hip", {rad(s.hip_on), rad(s.hip_off)}}};
  if (const AnkleResult* best = fastest(list)) {
    entry["best_theta4_0"] = best->start;
    entry["best_time"] = best->final.revolution.time;
    entry["best_knee"] = {wrap_turn(best->x[2]), wrap_turn(best->x[3])};
    entry["best_hip"] = {wrap_turn(best->x[0]), wrap_turn(best->x[1])};
  }
  entry["per_start"] = per_start;
  return entry;
}

// The joint angles of row 4's fastest start (or the fastest of any row).
void plot_fastest(const Model& model, const AnkleLearningResult& result, StudyOutput& out) {
  const AnkleResult* plotted = nullptr;
  for (size_t i = 0; i < result.results.size(); ++i)
    if (result.rows[i] == 3) plotted = fastest(result.results[i]);
  if (!plotted)
    for (const auto& list : result.results) {
      const AnkleResult* best = fastest(list);
      if (best && (!plotted || best->final.revolution.time < plotted->final.revolution.time)) plotted = best;
    }
  if (!plotted) return;
  const std::string csv = out.path("joint_angles.csv");
  write_joint_angles(model, plotted->final.samples, csv);
  const SeedRow& s = plotted->seed;
  plot_joint_angles(csv, out.path("joint_angles.png"),
                    "bicycle_3dof, Kp = " + number(s.kp) + ", Kv = " + number(s.kv) + ", theta3_hat = " +
                        number(s.target_deg) + " deg, from theta4_0 = " + number(deg(plotted->start)) +
                        " deg: bang-bang hip and knee " + number(result.final.torque) + " N m");
  out.summary["plotted"] = {
      {"kp", s.kp}, {"kv", s.kv}, {"theta3_hat", rad(s.target_deg)}, {"theta4_0", plotted->start}};
}

}  // namespace

void report_ankle_feedback_learning(const Model& model, const AnkleLearningResult& result, StudyOutput& out) {
  write_table(result, out);
  nlohmann::ordered_json rows_json = nlohmann::ordered_json::array();
  std::string line = "Table 3.1, fastest revolution per row:";
  for (size_t i = 0; i < result.results.size(); ++i) {
    rows_json.push_back(row_json(result.rows[i], result.results[i]));
    const AnkleResult* best = fastest(result.results[i]);
    line += std::string(i ? "," : "") + " row " + std::to_string(result.rows[i] + 1) + " " +
            (best ? fixed(best->final.revolution.time, 4) + " s" : "none") + " (seed " +
            number(kTable31[result.rows[i]].time) + " s)";
  }
  plot_fastest(model, result, out);
  out.summary["model"] = model.name();
  out.summary["changed_parameters"] = parameters_text(model);
  out.summary["torque"] = result.final.torque;
  out.summary["starts"] = result.starts;
  out.summary["threads"] = result.threads;
  out.summary["search_rtol"] = result.search.rtol;
  out.summary["final_rtol"] = result.final.rtol;
  out.summary["schedule"] =
      "+U on [on, off) of the crank angle, -U elsewhere, per joint of the left leg; the right leg the opposite torque "
      "at the same crank angles; ankles u = Kp (theta3_hat - theta3) - Kv theta3', from rest at theta3 = theta3_hat";
  out.summary["rows"] = rows_json;
  out.say(line);
}

namespace {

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
  out.summary["changed_parameters"] = parameters_text(model);
  out.summary["torque"] = options.torque;
  out.summary["rtol"] = options.rtol;
  out.summary["theta4_0"] = rad(start_deg);
  out.summary["kp"] = a.kp;
  out.summary["kv"] = a.kv;
  out.summary["hip"] = joint_json(hip);
  out.summary["knee"] = joint_json(knee);
  out.summary["right_leg"] = "opposite";
  const nlohmann::ordered_json measured = ankle_run_json(run, a.target);
  for (const auto& [k, v] : measured.items()) out.summary[k] = v;
  out.summary["ankle_range_kept"] = range_check(run);
  const Revolution& r = run.revolution;
  out.say(r.completed ? "one revolution from theta4_0 = " + number(start_deg) + " deg in " + fixed(r.time, 9) +
                            " s, ankles within " + fixed(deg(run.ankle_deviation), 2) + " deg of theta3_hat"
                      : "no revolution from theta4_0 = " + number(start_deg) + " deg: " + status_text(r, rad(start_deg)));
}

// rows: the digits of Table 3.1's rows to run, such as 4 or 1234.
std::vector<int> rows_option(const StudyArgs& args) {
  const double value = option(args, "rows", 1234);
  std::vector<int> rows;
  for (char c : std::to_string(static_cast<long long>(value))) {
    if (c < '1' || c > '4' || value != std::floor(value))
      throw Error("ankle_feedback_learning: rows must be digits 1 to 4 naming Table 3.1's rows, such as 1234 (got " +
                  number(value) + ")");
    rows.push_back(c - '1');
  }
  return rows;
}

void run_ankle(const StudyArgs& args, StudyOutput& out) {
  std::vector<std::string> keys = {"torque", "starts", "rows", "time_limit", "rtol", "threads"};
  keys.insert(keys.end(), kAnkleScheduleKeys.begin(), kAnkleScheduleKeys.end());
  allow_options(args, "ankle_feedback_learning", keys);
  const auto wall_start = std::chrono::steady_clock::now();
  AnkleOptions options;
  options.final = final_options(args, "ankle_feedback_learning", 10, 3);
  const Model model = configured_model("bicycle_3dof", args);
  bool schedule = false;
  for (const auto& key : kAnkleScheduleKeys) schedule = schedule || args.options.count(key) > 0;
  if (schedule) {
    if (args.options.count("starts") || args.options.count("rows"))
      throw Error("ankle_feedback_learning: starts and rows are for the search, not for a given schedule");
    run_ankle_schedule(args, model, options.final, out);
    out.summary["units"] = units_of(out.summary, units());
    return;
  }
  const double starts_option = option(args, "starts", 1);
  if (!(starts_option >= 1 && starts_option <= 360) || starts_option != std::floor(starts_option))
    throw Error("ankle_feedback_learning: starts must be a whole number from 1 to 360 (got " + number(starts_option) + ")");
  options.starts = static_cast<int>(starts_option);
  options.rows = rows_option(args);
  options.threads = threads_option(args, "ankle_feedback_learning");
  report_ankle_feedback_learning(model, compute_ankle_feedback_learning(model, options, &out.progress), out);
  out.summary["wall_time"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  out.summary["units"] = units_of(out.summary, units());
}

}  // namespace

BIODYN_REGISTER_STUDY(kAnkleFeedbackLearning, "ankle_feedback_learning",
                      "seed 001 section 3.6, Table 3.1: minimum revolution time of bicycle_3dof with bang-bang hip and "
                      "knee torques and PD-controlled ankles",
                      "bicycle_3dof",
                      "torque=10: bound U in N m; starts=1: starting crank angles 360/starts deg apart (from 0); rows=1234: "
                      "Table 3.1's rows to run; time_limit=3: s per revolution; rtol=1e-10: of the reported times "
                      "(searches use 1e-8); threads=0: row-starts searched at once (0: every core; the results do not depend "
                      "on it); one schedule instead of the search: start=DEG,hip_on=DEG,hip_off=DEG,"
                      "knee_on=DEG,knee_off=DEG,target=DEG (theta3_hat),kp=N m/rad,kv=N m s/rad",
                      run_ankle, "start,hip_on,hip_off,knee_on,knee_off,target");

}  // namespace biodyn::studies
