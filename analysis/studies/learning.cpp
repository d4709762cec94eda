// Learning to pedal (seed 001, sections 2.3 and 2.4, Appendix C): minimum
// time for one revolution of bicycle_1dof from rest with bang-bang hip and
// knee torques of +-U, switched by crank angle (the schedules, the
// revolution and the searches: biodyn/analysis/revolution.hpp).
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
#include "biodyn/analysis/studies/learning.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "biodyn/error.hpp"
#include "biodyn/io.hpp"
#include "biodyn/analysis/cycling.hpp"
#include "biodyn/analysis/nlopt_status.hpp"
#include "biodyn/analysis/parallel.hpp"
#include "biodyn/analysis/report.hpp"

namespace biodyn::studies {
namespace {

constexpr double kTwoPi = 2 * kPi;

// ----- the cases ----------------------------------------------------------------

// One start's searches: every revolution through one Revolver.
struct Problem {
  Revolver& revolver;
  TurningPoints turning;
  RunOptions search, final;
};

double evaluate(const Problem& p, const Schedule& s, double start, const RunOptions& options) {
  return cost(p.revolver.revolve(s, start, options), start, options);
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
LearningCase finish(const Problem& p, LearningCase r, bool polish = true) {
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
  r.final = p.revolver.revolve(r.schedule, r.start, p.final);
  return r;
}

// The analytic rule, corrected (hips at their own turning points) or as in
// Ref. 6 (hips with the knees); no search.
LearningCase analytic(const Problem& p, double start, bool corrected) {
  const TurningPoints& tp = p.turning;
  LearningCase r;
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

// Case 1, first reading: hip and knee of a leg switch together, once, at
// theta_s in [start, start + 2 pi]; the polarity before the switch (the same
// for hip and knee) is searched too.
LearningCase case1a(const Problem& p, double start) {
  LearningCase best;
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
LearningCase case1b(const Problem& p, double start) {
  LearningCase r;
  r.name = "case1b";
  r.start = start;
  r.make = [](const std::vector<double>& x) {
    const Joint j = window(x[0], x[0] + kPi);
    return Schedule{j, j, RightLeg::kShifted};
  };
  const Minimum m = search_one([&](double x) { return evaluate(p, r.make({x}), start, p.search); }, 0.0,
                               kTwoPi - kScanSpacing, kScanSpacing);
  r.x = {wrap_turn(m.x[0])};
  r.search_value = m.value;
  r.evaluations = m.evaluations;
  r.search_status = m.status;
  return finish(p, r);
}

// Case 2: one switch each for hip and knee, anywhere in the revolution, each
// with its own polarity before the switch (four combinations searched).
LearningCase case2(const Problem& p, double start, const LearningCase& synchronised) {
  const TurningPoints& tp = p.turning;
  LearningCase best;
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
LearningCase case3(const Problem& p, double start, const LearningCase& synchronised, RightLeg right) {
  LearningCase r;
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
void check_perturbations(const Problem& p, LearningCase& r) {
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
// ----- the search, start by start -------------------------------------------------

}  // namespace

std::vector<LearningCase> learning_start(const Model& model, const TurningPoints& turning, const RunOptions& search,
                                         const RunOptions& final, double start) {
  Revolver revolver(model);
  const Problem problem{revolver, turning, search, final};
  std::vector<LearningCase> row;
  row.push_back(analytic(problem, start, true));
  row.push_back(analytic(problem, start, false));
  row.push_back(case1a(problem, start));
  row.push_back(case1b(problem, start));
  row.push_back(case2(problem, start, row[2]));
  row.push_back(case3(problem, start, row[3], RightLeg::kShifted));
  row.push_back(case3(problem, start, row[3], RightLeg::kOpposite));
  for (auto& r : row)
    if (r.name != "analytic_ref6") check_perturbations(problem, r);
  return row;
}

namespace {
constexpr size_t kCase1a = 2, kCase2 = 4, kCase3 = 5;
}  // namespace

LearningResult compute_learning(const Model& model, const LearningOptions& options, Progress* progress) {
  LearningResult result;
  result.final = options.final;
  result.search = search_options(options.final);
  result.starts = options.starts;
  result.turning = turning_points(model);
  result.threads = threads_used(options.threads, options.starts);
  // The starts are independent: on every core, each with its own Revolver.
  result.cases.resize(options.starts);
  double fastest = INFINITY;
  parallel_for(
      options.starts, options.threads,
      [&](size_t k) {
        result.cases[k] = learning_start(model, result.turning, result.search, result.final, kTwoPi * k / options.starts);
      },
      [&](size_t k, size_t finished) {
        const LearningCase& c3 = result.cases[k][kCase3];
        if (c3.final.completed) fastest = std::min(fastest, c3.final.time);
        if (progress)
          (*progress)(std::to_string(finished) + "/" + std::to_string(options.starts) + " starts searched (" +
                      std::to_string(result.threads) + " threads)" +
                      (std::isfinite(fastest) ? ", fastest case 3 so far " + fixed(fastest, 4) + " s" : ""));
      });
  // The fastest start of case 3: every case's motion from there.
  for (size_t k = 0; k < result.cases.size(); ++k)
    if (result.cases[k][kCase3].final.time < result.cases[result.best_start][kCase3].final.time) result.best_start = k;
  Revolver revolver(model);
  for (const LearningCase& r : result.cases[result.best_start]) {
    result.motion.emplace_back();
    revolver.revolve(r.schedule, r.start, result.final, &result.motion.back());
  }
  return result;
}

LearningSchedule compute_learning_schedule(const Model& model, const Schedule& schedule, double start,
                                           const RunOptions& options) {
  LearningSchedule s{schedule, start, options, {}, {}};
  s.revolution = revolve(model, schedule, start, options, &s.trajectory);
  return s;
}

namespace {

// ----- output -------------------------------------------------------------------

// The units of the summary's numbers (units_of).
std::map<std::string, std::string> units() {
  std::map<std::string, std::string> u = revolution_units();
  for (const char* key : {"time_range", "smallest_perturbation_change"}) u[key] = "s";
  for (const char* key : {"theta1_l_min", "theta1_l_max", "knee_l_min", "knee_l_max", "theta_switch", "theta_s_knee",
                          "theta_s_hip"})
    u[key] = "rad";
  return u;
}

std::string right_text(const Schedule& s) { return s.right == RightLeg::kShifted ? "shifted" : "opposite"; }

nlohmann::ordered_json to_json(const LearningCase& r) {
  nlohmann::ordered_json j;
  j["theta4_0"] = r.start;
  j["hip"] = joint_json(r.schedule.hip);
  j["knee"] = joint_json(r.schedule.knee);
  j["right_leg"] = right_text(r.schedule);
  j["completed"] = r.final.completed;
  j["time"] = r.final.time;
  j["search_time"] = r.search_value;
  j["evaluations"] = r.evaluations;
  j["polish_evaluations"] = r.polish_evaluations;
  j["search_status"] = r.search_status;
  j["polish_status"] = r.polish_status;
  j["work"] = r.final.work;
  j["energy_residual"] = r.final.energy_residual;
  if (!std::isnan(r.perturbation)) j["perturbation_1deg_min_change"] = r.perturbation;
  return j;
}

// CSV cells of one joint: switch 1, switch 2 (rad, in [0, 2 pi)), the torque
// after switch 1 (in units of U).
std::string joint_cells(const Joint& j) {
  if (j.periodic) return fixed(wrap_turn(j.on), 8) + "," + fixed(wrap_turn(j.off), 8) + ",+1";
  return fixed(wrap_turn(j.theta_s), 8) + ",," + (j.before > 0 ? "-1" : "+1");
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

// The schedule of the options, checked.
Schedule schedule_option(const StudyArgs& args, double start_deg) {
  Schedule schedule{joint_option(args, "hip", start_deg), joint_option(args, "knee", start_deg), RightLeg::kShifted};
  const bool single = !schedule.hip.periodic || !schedule.knee.periodic;
  const double opposite = option(args, "right_opposite", single ? 1 : 0);
  if (opposite != 0 && opposite != 1) throw Error("learning: right_opposite must be 0 or 1 (got " + number(opposite) + ")");
  if (single && opposite == 0)
    throw Error("learning: a single switch needs right_opposite=1 (the right leg cannot be shifted half a turn)");
  schedule.right = opposite == 1 ? RightLeg::kOpposite : RightLeg::kShifted;
  return schedule;
}

std::string parameters_text(const Model& model) {
  return model.changed_parameters().empty() ? "defaults (upright, Table A.1)" : model.changed_parameters();
}

}  // namespace

void report_learning_schedule(const Model& model, const LearningSchedule& s, StudyOutput& out) {
  CsvWriter csv(out.path("schedule.csv"), {header_cell("t", "s"), header_cell("theta4", "rad"), header_cell("theta4_rate", "rad/s"),
                                           header_cell("u_hl", "N m"), header_cell("u_hr", "N m"), header_cell("u_kl", "N m"),
                                           header_cell("u_kr", "N m")});
  for (const Sample& p : s.trajectory) csv.row({p.t, p.theta4, p.rate, p.u[0], p.u[1], p.u[2], p.u[3]});
  csv.close();
  const Revolution& r = s.revolution;
  out.summary["model"] = model.name();
  out.summary["changed_parameters"] = parameters_text(model);
  out.summary["torque"] = s.options.torque;
  out.summary["rtol"] = s.options.rtol;
  out.summary["theta4_0"] = s.start;
  out.summary["hip"] = joint_json(s.schedule.hip);
  out.summary["knee"] = joint_json(s.schedule.knee);
  out.summary["right_leg"] = right_text(s.schedule);
  const nlohmann::ordered_json revolution = revolution_json(r);
  for (const auto& [key, value] : revolution.items()) out.summary[key] = value;
  out.summary["stalled"] = r.stalled;
  out.summary["units"] = units_of(out.summary, units());
  out.say(r.completed ? "one revolution from theta4_0 = " + number(deg(s.start)) + " deg in " + fixed(r.time, 9) + " s"
                      : "no revolution from theta4_0 = " + number(deg(s.start)) + " deg: " + status_text(r, s.start));
}

namespace {

// ----- the search's report ------------------------------------------------------

// Seed 001, Tables 2.2 to 2.4 (upright, 20 N m). Table 2.3 prints the knee
// row with the crank angles of Table 2.1's hip extrema (112, 292) and the hip
// row with the knee's (85, 265), as does Table 2.4 (knee 122, 297; hip 85,
// 265): the labels are swapped against the seed's own text and Appendix C.
nlohmann::ordered_json seed_tables() {
  nlohmann::ordered_json seed;
  seed["table_2_2_case1"] = {{"theta_switch", {rad(98), rad(278)}}, {"time", 0.44},
                             {"theta4_0_ranges", {"pi/2 - eta to theta_h_min", "theta_h_max to 3 pi/2 - eta"}}};
  seed["table_2_3_case2"] = {{"theta_s_knee", {rad(112), rad(112), rad(292), rad(292)}},
                             {"theta_s_hip", {rad(85), rad(265), rad(265), rad(85)}},
                             {"time", {0.435, 0.432, 0.431, 0.434}},
                             {"theta4_0_ranges",
                              {"theta_h_max to pi/2 - eta", "pi/2 - eta to theta_h_min", "theta_h_min to 3 pi/2 - eta",
                               "3 pi/2 - eta to theta_h_max"}}};
  seed["table_2_4_case3"] = {{"theta_s_knee", {rad(122), rad(297)}}, {"theta_s_hip", {rad(85), rad(265)}}, {"time", 0.420}};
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


// The optima, one row per start and case.
void write_optima(const LearningResult& result, StudyOutput& out) {
  std::ostringstream table;
  table << "case," << header_cell("theta4_0", "rad") << "," << header_cell("hip_switch1", "rad") << ","
        << header_cell("hip_switch2", "rad") << "," << header_cell("hip_after_switch1", "1") << "," << header_cell("knee_switch1", "rad")
        << "," << header_cell("knee_switch2", "rad") << "," << header_cell("knee_after_switch1", "1") << ",right_leg,"
        << header_cell("time", "s") << ",status\n";
  for (const auto& row : result.cases)
    for (const auto& r : row)
      table << r.name << "," << fixed(r.start, 8) << "," << joint_cells(r.schedule.hip) << ","
            << joint_cells(r.schedule.knee) << "," << right_text(r.schedule) << ","
            << (r.final.completed ? fixed(r.final.time, 9) : "") << "," << status_text(r.final, r.start) << "\n";
  write_file_atomic(out.path("optima.csv"), table.str());
}

// Revolution time against the starting angle, one column per case (empty
// where the revolution does not complete: gnuplot skips the point; the
// optima table says why).
std::string write_times(const LearningResult& result, StudyOutput& out) {
  std::ostringstream times;
  times << header_cell("theta4_0", "rad");
  for (const auto& r : result.cases[0]) times << "," << header_cell(r.name, "s");
  times << "\n";
  for (const auto& row : result.cases) {
    times << fixed(row[0].start, 8);
    for (const auto& r : row) times << "," << (r.final.completed ? fixed(r.final.time, 9) : "");
    times << "\n";
  }
  const std::string path = out.path("times.csv");
  write_file_atomic(path, times.str());
  return path;
}

// Every case's motion from the best start.
std::string write_trajectories(const LearningResult& result, StudyOutput& out) {
  std::ostringstream csv;
  csv << "case," << header_cell("t", "s") << "," << header_cell("theta4", "rad") << "," << header_cell("theta4_rate", "rad/s") << ","
      << header_cell("u_hl", "N m") << "," << header_cell("u_hr", "N m") << "," << header_cell("u_kl", "N m") << ","
      << header_cell("u_kr", "N m") << "\n";
  const auto& row = result.cases[result.best_start];
  for (size_t c = 0; c < row.size(); ++c)
    for (const Sample& p : result.motion[c])
      csv << row[c].name << "," << fixed(p.t, 7) << "," << fixed(p.theta4, 7) << "," << fixed(p.rate, 5) << ","
          << p.u[0] << "," << p.u[1] << "," << p.u[2] << "," << p.u[3] << "\n";
  const std::string path = out.path("trajectories.csv");
  write_file_atomic(path, csv.str());
  return path;
}

// Summary of one case: each start, its best and worst start.
nlohmann::ordered_json case_json(const LearningResult& result, size_t c) {
  nlohmann::ordered_json entry, list = nlohmann::ordered_json::array();
  entry["doc"] = kCaseDocs[c][1];
  double best = INFINITY, worst = -INFINITY, worst_perturbation = INFINITY;
  int incomplete = 0, not_converged = 0;
  size_t best_k = 0;
  for (size_t k = 0; k < result.cases.size(); ++k) {
    const LearningCase& r = result.cases[k][c];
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
  entry["best"] = to_json(result.cases[best_k][c]);
  if (incomplete < static_cast<int>(result.cases.size())) entry["time_range"] = {best, worst};
  entry["starts_not_completing"] = incomplete;
  // Searches (and polishes) stopped by their evaluation limit or by roundoff.
  entry["searches_not_converged"] = not_converged;
  if (std::isfinite(worst_perturbation)) entry["smallest_perturbation_change"] = worst_perturbation;
  entry["per_start"] = list;
  return entry;
}

const char* const kStyles[] = {"lw 3 lc rgb 'black'", "lw 2 dt 2 lc rgb 'gray40'",     "lw 2 lc rgb 'orange'",
                               "lw 2 lc rgb 'red'",   "lw 2 lc rgb 'blue'",           "lw 2 dt 3 lc rgb 'dark-green'",
                               "lw 2 lc rgb 'purple'"};

// Time against the starting angle, with the seed's times.
void plot_times(const Model& model, const LearningResult& result, bool seed_conditions, const std::string& times_path,
                StudyOutput& out) {
  std::ostringstream plot;
  plot << "set title 'bicycle_1dof: one revolution from rest, bang-bang hip and knee torques of "
       << number(result.final.torque) << " N m"
       << (model.changed_parameters().empty() ? "" : " (" + model.changed_parameters() + ")") << "'\n"
       << "set xlabel 'starting crank angle theta4_0 [deg]'\nset ylabel 'revolution time [s]'\nset grid\n"
       << "set xrange [0:360]\nset xtics 30\nset key outside right\nset datafile separator ','\n"
       << "plot ";
  for (size_t c = 0; c < result.cases[0].size(); ++c)
    plot << (c ? ", \\\n     " : "") << gnuplot_string(times_path) << " skip 1 using ($1*180/pi):" << c + 2
         << " with linespoints pt 7 " << kStyles[c] << " title '" << result.cases[0][c].name << "'";
  if (seed_conditions)
    plot << ", \\\n     0.44 with lines dt 4 lc rgb 'orange' title 'seed case 1 (0.44)', \\\n"
         << "     0.433 with lines dt 4 lc rgb 'blue' title 'seed case 2 (0.431-0.435)', \\\n"
         << "     0.420 with lines dt 4 lc rgb 'dark-green' title 'seed case 3 (0.420)'";
  plot << "\n";
  render_plot(out.path("times.png"), plot.str(), 1200, 650);
}

// The motion from the best start: crank angle against time, rate against angle.
void plot_motion(const LearningResult& result, const std::string& trajectories_path, StudyOutput& out) {
  const auto& row = result.cases[result.best_start];
  const std::string start = number(row[0].start);
  std::ostringstream motion;
  motion << "set multiplot layout 2,1 title 'from rest at theta4_0 = " << number(deg(row[0].start))
         << " deg (the fastest start of case 3)'\nset grid\nset key outside right\nset datafile separator ','\n"
         << "set xlabel 'time [s]'\nset ylabel 'crank angle travelled [deg]'\nset ytics 45\n"
         << "plot ";
  for (size_t c = 0; c < row.size(); ++c)
    motion << (c ? ", \\\n     " : "") << gnuplot_string(trajectories_path) << " skip 1 using 2:(strcol(1) eq '"
           << row[c].name << "' ? ($3 - " << start << ")*180/pi : NaN) with lines " << kStyles[c] << " title '"
           << row[c].name << "'";
  motion << "\nset xlabel 'crank angle travelled [deg]'\nset ylabel 'crank rate [rad/s]'\nset xtics 45\nset ytics auto\n"
         << "plot ";
  for (size_t c = 0; c < row.size(); ++c)
    motion << (c ? ", \\\n     " : "") << gnuplot_string(trajectories_path) << " skip 1 using (($3 - " << start
           << ")*180/pi):(strcol(1) eq '" << row[c].name << "' ? $4 : NaN) with lines " << kStyles[c] << " title '"
           << row[c].name << "'";
  motion << "\nunset multiplot\n";
  render_plot(out.path("motion.png"), motion.str(), 1200, 900);
}

// The text summary: the best time of each of the seed's tables.
void say_tables(const LearningResult& result, bool seed_conditions, StudyOutput& out) {
  const struct {
    size_t c;
    const char* table;
    const char* seed;
  } lines[] = {{kCase1a, "Table 2.2 (case 1a, one synchronised switch)", "0.44 s"},
               {kCase2, "Table 2.3 (case 2, one switch per joint)", "0.431-0.435 s"},
               {kCase3, "Table 2.4 (case 3, two switches per joint)", "0.420 s"}};
  for (const auto& l : lines) {
    const LearningCase* best = nullptr;
    for (const auto& row : result.cases)
      if (row[l.c].final.completed && (!best || row[l.c].final.time < best->final.time)) best = &row[l.c];
    out.say(std::string(l.table) + ": " +
            (best ? "fastest " + fixed(best->final.time, 4) + " s from theta4_0 = " + number(deg(best->start)) + " deg"
                  : "no start completes") +
            (seed_conditions ? std::string(" (seed ") + l.seed + ")" : ""));
  }
}

}  // namespace

void report_learning(const Model& model, const LearningResult& result, StudyOutput& out) {
  write_optima(result, out);
  const std::string times_path = write_times(result, out);
  const std::string trajectories_path = write_trajectories(result, out);
  nlohmann::ordered_json cases;
  for (size_t c = 0; c < result.cases[0].size(); ++c) cases[result.cases[0][c].name] = case_json(result, c);
  const TurningPoints& tp = result.turning;
  const bool seed_conditions = model.changed_parameters().empty() && result.final.torque == 20;
  out.summary["model"] = model.name();
  out.summary["changed_parameters"] = parameters_text(model);
  out.summary["seed_conditions"] = seed_conditions;
  out.summary["torque"] = result.final.torque;
  out.summary["starts"] = result.starts;
  out.summary["threads"] = result.threads;
  out.summary["search_rtol"] = result.search.rtol;
  out.summary["final_rtol"] = result.final.rtol;
  out.summary["polarity"] = "+U extends: drives theta1 (hip) or the knee angle up (u_h conjugate to theta1, u_k to the knee angle)";
  out.summary["turning_points"] = {
      {"theta1_l_min", tp.hip_min}, {"theta1_l_max", tp.hip_max}, {"knee_l_min", tp.knee_min}, {"knee_l_max", tp.knee_max}};
  out.summary["cases"] = cases;
  out.summary["seed"] = seed_tables();
  plot_times(model, result, seed_conditions, times_path, out);
  plot_motion(result, trajectories_path, out);
  say_tables(result, seed_conditions, out);
}

namespace {

void run(const StudyArgs& args, StudyOutput& out) {
  std::vector<std::string> keys = {"torque", "starts", "time_limit", "rtol", "threads"};
  keys.insert(keys.end(), kScheduleKeys.begin(), kScheduleKeys.end());
  allow_options(args, "learning", keys);
  const auto wall_start = std::chrono::steady_clock::now();
  LearningOptions options;
  options.final = final_options(args, "learning", 20, 2);
  const Model model = configured_model("bicycle_1dof", args);
  if (schedule_given(args)) {
    if (args.options.count("starts")) throw Error("learning: starts is for the search, not for a given schedule");
    const double start_deg = option(args, "start", 0);
    if (!std::isfinite(start_deg)) throw Error("learning: start must be a number of degrees");
    const Schedule schedule = schedule_option(args, start_deg);
    report_learning_schedule(model, compute_learning_schedule(model, schedule, rad(start_deg), options.final), out);
    return;
  }
  const double starts_option = option(args, "starts", 12);
  if (!(starts_option >= 1 && starts_option <= 360) || starts_option != std::floor(starts_option))
    throw Error("learning: starts must be a whole number from 1 to 360 (got " + number(starts_option) + ")");
  options.starts = static_cast<int>(starts_option);
  options.threads = threads_option(args, "learning");
  report_learning(model, compute_learning(model, options, &out.progress), out);
  out.summary["wall_time"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  out.summary["units"] = units_of(out.summary, units());
}

}  // namespace

BIODYN_REGISTER_STUDY(kLearning, "learning",
                      "seed 001 section 2.4, Tables 2.2-2.4: minimum revolution time with bang-bang hip and knee torques",
                      "bicycle_1dof",
                      "torque=20: bound U in N m; starts=12: starting crank angles 360/starts deg apart; "
                      "time_limit=2: s per revolution; rtol=1e-10: of the reported times (searches use 1e-8); "
                      "threads=0: starts searched at once (0: every core; the results do not depend on it); "
                      "one schedule instead of the search: start=DEG and, per joint (hip, knee), "
                      "<joint>_on=DEG,<joint>_off=DEG (+U between) or <joint>_switch=DEG,<joint>_before=+-1, "
                      "right_opposite=0|1",
                      run, "start,hip_on,hip_off,knee_on,knee_off,hip_switch,knee_switch");

}  // namespace biodyn::studies
