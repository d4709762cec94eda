// The study `feedback_linearization`: the seed's fixed-ankle feedback
// linearisation of bicycle_3dof (seed 001, sections 3.7, 3.7.2, 3.8 and 4.4);
// compute half (plain results, no files) and report half (CSV, JSON, plots).
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "biodyn/model.hpp"
#include "biodyn/analysis/cycling.hpp"  // FootRange, kPi
#include "biodyn/analysis/study.hpp"

namespace biodyn::studies {

/// The prescribed motion: both feet still, the crank from rest at K4c.
struct FeedbackMotion {
  double acceleration = 10;  ///< K4c, rad/s^2
  double start = 0;          ///< theta4_0, rad
  int steps = 800;           ///< Simpson intervals in time (a multiple of 4)
  double duration() const { return std::sqrt(4 * kPi / acceleration); }  ///< s, one revolution
};

struct FeedbackLinearizationOptions {
  FeedbackMotion motion;
  double profile_foot = 30 * kPi / 180;  ///< rad, the ankle angle of the torque profiles
  double ankle_step = 1;                 ///< deg, the effort sweep's grid
  bool sweep = true;                     ///< the effort sweep (the long part)
};

/// One time of the motion: the state, the inputs and how well G is ranked.
struct FeedbackNode {
  double time, crank, crank_rate;  ///< s, rad, rad/s
  Eigen::Matrix<double, 6, 1> u;   ///< N m, model input order
  double sigma3, sigma1;           ///< singular values of G
  double phi[2];                   ///< rad, [0, 2 pi)
};

/// integral(u^T u dt) over a revolution (N^2 m^2 s) by Simpson's rule, and
/// with twice the step (the difference estimates the quadrature error).
struct FeedbackEffort {
  double value = 0, double_step_value = 0;
  double relative_change() const { return std::abs(value - double_step_value) / value; }
};

struct FeedbackSeat {
  std::string name, label;
  Model model;
  double seed_optimum_deg;  ///< the seed's Figures 3.8, 3.10, 4.5
  bool profile;             ///< the seed shows torque profiles for this seat
};

/// The torque profile of one seat at the profile ankle angle.
struct FeedbackProfile {
  std::string skipped;  ///< non-empty: not computed (a leg cannot reach), and why
  std::vector<FeedbackNode> nodes;
  FeedbackEffort effort;
  Eigen::Matrix<double, 6, 1> peak = Eigen::Matrix<double, 6, 1>::Zero();  ///< N m, largest |u| per input
  double crank_of_largest_u_squared = 0, smallest_sigma3 = 1e9, crank_of_smallest_sigma3 = 0;  // rad
  std::vector<std::pair<double, double>> outside[2];  ///< deg: crank ranges with a foot outside each range
};

/// One ankle angle of the effort sweep.
struct FeedbackEffortRow {
  double foot;  ///< rad
  bool closes;  ///< the loops close over the whole revolution; the rest is set only then
  FeedbackEffort effort;
  double smallest_sigma3 = 0, largest_abs_u = 0, phi_min = 0, phi_max = 0;
  bool inside[2] = {false, false};  ///< of FeedbackLinearizationResult::ranges
};

/// The least effort over a set of ankle angles.
struct FeedbackOptimum {
  double theta3, effort;  ///< rad in (-pi, pi], N^2 m^2 s
};

/// The effort sweep of one seat.
struct FeedbackSweep {
  std::vector<std::pair<double, double>> closing;  ///< deg: ankle angles where the loops close
  std::vector<FeedbackEffortRow> rows;
  std::optional<FeedbackOptimum> optimum;  ///< none: the loops close at no fixed ankle angle
  double phi_min = 0, phi_max = 0;         ///< rad, over the revolution at the optimum
  std::optional<double> effort_at_seed_optimum;  ///< none: the loops do not close there
  struct InRange {
    std::vector<std::pair<double, double>> allowed;  ///< deg: ankle angles keeping both feet inside
    std::optional<FeedbackOptimum> optimum;
  };
  std::vector<InRange> in_range;  ///< as FeedbackLinearizationResult::ranges
  double shifted_start = 0;       ///< rad: theta4_0 a quarter turn later
  std::optional<FeedbackOptimum> shifted_optimum;  ///< the optimum from there (half the grid)
};

struct FeedbackLinearizationResult {
  FeedbackLinearizationOptions options;
  std::vector<FeedbackSeat> seats;       ///< upright, raised, recumbent
  std::vector<FootRange> ranges;         ///< physiological, seed_compatible
  std::vector<FeedbackProfile> profiles;  ///< per seat
  std::vector<FeedbackSweep> sweeps;      ///< per seat, when options.sweep
};

/// The options read from a run's --set values (checked).
FeedbackLinearizationOptions feedback_linearization_options(const StudyArgs& args);
/// The profiles and (with options.sweep) the effort sweeps; `base` is
/// bicycle_3dof with the user's presets and parameters.
FeedbackLinearizationResult compute_feedback_linearization(const Model& base,
                                                           const FeedbackLinearizationOptions& options,
                                                           Progress* progress = nullptr);
/// feedback_linearization_profiles.csv/.png, _effort.csv/.png and the summary.
void report_feedback_linearization(const FeedbackLinearizationResult& result, StudyOutput& out);

}  // namespace biodyn::studies
