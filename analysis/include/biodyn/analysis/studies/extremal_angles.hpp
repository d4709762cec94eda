// The extremal_angles study (seed 001, Table 2.1) in two halves:
// compute_extremal_angles sweeps bicycle_1dof's crank and finds the left
// leg's extremal hip, calf and knee angles; report_extremal_angles writes
// its CSV, JSON and plot.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "biodyn/model.hpp"
#include "biodyn/analysis/study.hpp"

namespace biodyn::studies {

struct ExtremalAnglesOptions {
  int steps = 3600;  ///< crank steps of the sweep, 36 to 1000000
};

/// One extremum of one angle (all rad).
struct AngleExtremum {
  double value = 0;                ///< the angle's extremal value
  double crank = 0;                ///< the crank angle where it occurs, in [0, 2 pi)
  double seed_value = 0;           ///< the seed's Table 2.1 value (whole degrees, in rad)
  double seed_crank = 0;           ///< the seed's crank angle (whole degrees, in rad)
  double value_at_seed_crank = 0;  ///< the angle at the seed's crank angle
  double theta2_minus_theta4 = 0;  ///< hip angle only: calf against crank, in [0, 2 pi) (Appendix C)
};

struct BranchMinimum {
  std::string condition;  ///< the model's branch condition
  double min_value = 0;   ///< its smallest value over the revolution
  double at_crank = 0;    ///< rad
};

struct ExtremalAnglesResult {
  int steps = 0;
  std::string model, parameters;  ///< parameters: the changed ones ("" for the seed's)
  double xi = 0;                  ///< seat angle, rad
  static constexpr const char* kAngles[3] = {"theta1_l", "theta2_l", "knee_l"};
  std::vector<double> theta4;                 ///< the sweep's crank angles, rad
  std::vector<std::array<double, 3>> angles;  ///< theta1_l, theta2_l, knee_l there, rad
  AngleExtremum extrema[3][2];                     ///< [angle][0 min, 1 max]
  double knee_lo = 0, knee_hi = 0;            ///< knee_l range, rad
  double largest_step_change = 0;             ///< of theta1_l or theta2_l between samples, rad
  double closure = 0;                         ///< largest change of a dependent angle over one turn, rad
  std::vector<BranchMinimum> branch;
  bool knee_in_front = false;                 ///< knee in (0, pi), branch conditions > 0, closure < 1e-9
};

/// The sweep and the refined extrema for `model` (bicycle_1dof with the
/// user's preset and parameters). Throws Error on bad options or when an
/// extremum is not bracketed.
ExtremalAnglesResult compute_extremal_angles(const Model& model, const ExtremalAnglesOptions& options);

/// angles.csv, angles.png and the summary; throws Error (after writing) when
/// the knee does not stay in front.
void report_extremal_angles(const ExtremalAnglesResult& result, StudyOutput& out);

}  // namespace biodyn::studies
