// The foot_range study (seed 001, sections 3.2 and 4.2, Figures 3.2, 3.9 and
// 4.1) in two halves: compute_foot_range finds the physical range of the
// left foot angle theta3 of bicycle_3dof against the crank angle in six
// cases (three seats times two ankle ranges); report_foot_range writes its
// CSV, JSON and plot.
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "biodyn/model.hpp"
#include "biodyn/analysis/foot_range.hpp"
#include "biodyn/analysis/study.hpp"

namespace biodyn::studies {

/// What ends an arc of the physical range (numbers as written to the CSV).
enum class FootBound : int { kNone = 0, kGamma1 = 1, kGamma2 = 2, kStretched = 3, kFolded = 4 };
const char* foot_bound_name(FootBound b);

/// One arc of physical foot angles: theta3 in [min, max] (rad, max - min
/// <= 2 pi), what ends it, and phi at its ends (rad).
struct FootArc {
  double min = 0, max = 0;
  FootBound min_kind = FootBound::kNone, max_kind = FootBound::kNone;
  double phi_min = std::numeric_limits<double>::quiet_NaN(), phi_max = std::numeric_limits<double>::quiet_NaN();
};

struct FootRangeOptions {
  double step_deg = 2;           ///< crank angle step (deg, as --set step= gives it), in (0, 90]
  double scan_deg = 1;           ///< foot angle scan step (deg), in [0.01, 10]
  double fixed_theta3_deg = 10;  ///< a fixed foot angle checked over the revolution (deg)
};

struct FootRangeCase {
  std::string seat, range, name;           ///< "upright", "physiological", "upright_physiological"
  Model model;
  std::vector<std::vector<FootArc>> arcs;  ///< per crank angle k * step
  double window = 0;                       ///< theta3 shown in [window, window + 2 pi), rad
};

struct FootRangeResult {
  FootRangeOptions options;
  int crank_steps = 0;                ///< crank angles k * step, k < crank_steps
  std::vector<FootRangeCase> cases;   ///< upright, raised, recumbent; physiological, seed_compatible each
  double unresolved = 0;              ///< largest distance of a walk's end from its fold, rad
  double symmetry = 0;                ///< largest difference of the right foot's range from the left's, rad
  size_t max_arcs = 1;                ///< most arcs at one crank angle
  /// Upright with phi in [90, 140] deg: theta3 where phi = 90 deg (rad).
  double phi_90_lo = 0, phi_90_hi = 0;
  int phi_90_found = 0;               ///< crank angles with such an end
};

/// The six cases for `base` (bicycle_3dof with the user's preset) with
/// `parameters` applied after each case's presets. Throws Error on bad
/// options or when a loop cannot be closed. `progress` (may be null) hears
/// the case and crank angle reached.
FootRangeResult compute_foot_range(const Model& base, const std::vector<std::pair<std::string, double>>& parameters,
                                   const FootRangeOptions& options, Progress* progress = nullptr);

/// range.csv, boundaries.csv, range.png and the summary.
void report_foot_range(const FootRangeResult& result, StudyOutput& out);

}  // namespace biodyn::studies
