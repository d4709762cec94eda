// The study `learning` (seed 001, sections 2.3 and 2.4, Appendix C): minimum
// time for one revolution of bicycle_1dof from rest with bang-bang hip and
// knee torques of +-U, switched by crank angle; its compute half (plain
// results, no files) and its report half (CSV, JSON, plots).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "biodyn/model.hpp"
#include "biodyn/analysis/revolution.hpp"
#include "biodyn/analysis/study.hpp"

namespace biodyn::studies {

using MakeSchedule = std::function<Schedule(const std::vector<double>&)>;

/// One case's optimum from one start.
struct LearningCase {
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

struct LearningOptions {
  RunOptions final{20, 1e-10, 2, false};  // the reported runs
  int starts = 12;                       // theta4_0 = 2 pi k / starts
  int threads = 0;                       // starts searched at once (0: every core)
};

/// The case names in the order of LearningResult::cases' inner lists.
inline const char* const kLearningCases[] = {"analytic", "analytic_ref6", "case1a", "case1b",
                                             "case2",    "case3",         "case3_opposite"};

struct LearningResult {
  RunOptions search, final;
  int starts = 0;
  int threads = 1;  // used
  TurningPoints turning{};
  std::vector<std::vector<LearningCase>> cases;  // [start][case], cases as kLearningCases
  size_t best_start = 0;                         // where case 3 is fastest
  std::vector<std::vector<Sample>> motion;       // [case]: the motion from best_start
};

/// Every case from one start (rad): a function of its inputs only, so that
/// starts can run in any order or at once.
std::vector<LearningCase> learning_start(const Model& model, const TurningPoints& turning, const RunOptions& search,
                                         const RunOptions& final, double start);
/// Every case from every start, and the motion from the best start.
LearningResult compute_learning(const Model& model, const LearningOptions& options, Progress* progress = nullptr);
/// learning_optima.csv, _times.csv, _trajectories.csv, _times.png,
/// _motion.png and the summary.
void report_learning(const Model& model, const LearningResult& result, StudyOutput& out);

/// One given schedule (the study's schedule mode).
struct LearningSchedule {
  Schedule schedule;
  double start = 0;  // rad
  RunOptions options;
  Revolution revolution;
  std::vector<Sample> trajectory;
};
LearningSchedule compute_learning_schedule(const Model& model, const Schedule& schedule, double start,
                                           const RunOptions& options);
void report_learning_schedule(const Model& model, const LearningSchedule& result, StudyOutput& out);

}  // namespace biodyn::studies
