// The study `ankle_feedback_learning` (seed 001, section 3.6, Table 3.1):
// minimum revolution time of bicycle_3dof with bang-bang hip and knee
// torques and PD-controlled ankles; compute half (plain results) and report
// half (CSV, JSON, plots).
#pragma once

#include <string>
#include <vector>

#include "biodyn/model.hpp"
#include "biodyn/analysis/revolution.hpp"
#include "biodyn/analysis/study.hpp"

namespace biodyn::studies {

struct AnkleControl {
  double kp, kv, target;  // N m/rad, N m s/rad, rad
};

/// Table 3.1: Kp, Kv, theta3_hat (deg), t_cycle (s), knee on/off, hip on/off (deg).
struct SeedRow {
  double kp, kv, target_deg, time, knee_on, knee_off, hip_on, hip_off;
};
inline constexpr SeedRow kTable31[] = {{0, 100, 50, 0.79, 6, 77, 183, 268},
                                       {100, 100, 30, 0.89, 33, 44, 134, 295},
                                       {500, 0, 50, 0.87, 6, 77, 192, 268},
                                       {100, 100, 50, 0.88, 57, 81, 193, 246}};

struct AnkleRun {
  Revolution revolution;
  double ankle_deviation = 0;  // rad: largest |theta3 - theta3_hat|, either foot
  double phi_min = 0, phi_max = 0;  // rad: the knee-ankle-toe angle, either foot
  double gain_min = 0, gain_max = 0;  // dphi/dtheta3 at fixed theta4, either foot
  std::vector<Sample> samples;
};

/// One revolution from rest at the crank angle `start` (rad), both feet at
/// the control point, with x = hip on, hip off, knee on, knee off (rad).
AnkleRun ankle_revolution(const Model& model, const std::vector<double>& x, double start, const AnkleControl& a,
                          const RunOptions& options);

struct AnkleResult {
  SeedRow seed;
  double start = 0;          // rad
  std::vector<double> x;     // rad
  double search_value = INFINITY;
  int evaluations = 0;
  std::string search_status = "none", polish_status = "none";  // NLopt's (as LearningCase's)
  std::string failure;       // the start cannot be used (the loop does not close there)
  AnkleRun final;
  Revolution seed_schedule;   // the seed's switch angles, run here (final tolerance)
  double perturbation = NAN;  // s, as LearningCase::perturbation
};

/// One start's search for one row, from the seed's switch angles and from
/// the best synchronised schedule (and the seed's schedule run at the final
/// tolerance): a function of its inputs only.
AnkleResult ankle_search(const Model& model, const SeedRow& row, double start, const RunOptions& search,
                         const RunOptions& final);
/// Then a search from the best of `others` (the optima of the row's starts
/// and their mirror images: the switch angles are crank angles, the same for
/// every start) where it beats r's own here, and from the next best while no
/// revolution completes; r polished at the final tolerance, its final run
/// and its perturbations. A function of its inputs only.
void ankle_finish(const Model& model, AnkleResult& r, const RunOptions& search, const RunOptions& final,
                  const std::vector<std::vector<double>>& others);

struct AnkleOptions {
  RunOptions final{10, 1e-10, 3, false};
  int starts = 1;                  // theta4_0 = 2 pi k / starts
  int threads = 0;                 // row-starts searched at once (0: every core)
  std::vector<int> rows = {0, 1, 2, 3};  // of kTable31
};

struct AnkleLearningResult {
  RunOptions search, final;
  int starts = 0;
  int threads = 1;  // used
  std::vector<int> rows;
  std::vector<std::vector<AnkleResult>> results;  // [row][start]
};

AnkleLearningResult compute_ankle_feedback_learning(const Model& model, const AnkleOptions& options,
                                                    Progress* progress = nullptr);
/// The fastest completed start of a row (nullptr if none).
const AnkleResult* fastest(const std::vector<AnkleResult>& row);
void report_ankle_feedback_learning(const Model& model, const AnkleLearningResult& result, StudyOutput& out);

}  // namespace biodyn::studies
