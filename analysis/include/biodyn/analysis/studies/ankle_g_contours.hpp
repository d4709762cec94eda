// The ankle_g_contours study (seed 001, sections 3.4 and 4.3, Figure 3.3)
// in two halves: compute_ankle_g_contours tabulates the ankle g-functions
// g_3al = G(theta3_l, u_al) and g_3'ar = G(theta3_r, u_ar) of bicycle_3dof
// on a (theta3, theta4) grid per delta = theta3_r - theta3_l, upright and
// recumbent, and refines their zero points; report_ankle_g_contours writes
// its CSV, JSON and plots.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "biodyn/model.hpp"
#include "biodyn/analysis/study.hpp"

namespace biodyn::studies {

struct AnkleGContoursOptions {
  double step_deg = 10;        ///< grid step of theta3 and theta4 (deg), in [0.5, 45]; rounded to divide 360
  double delta_step_deg = 10;  ///< step of delta (deg), dividing 50
  std::optional<double> fixed_theta3;  ///< rad: also g over a revolution with both feet fixed there
};

/// One grid point where both loops close (angles rad; g in rad/(N m s^2)).
struct AnkleGGridPoint {
  int seat;
  double delta, theta3_l, theta3_r, theta4;  ///< theta3 in the seat's window
  double g[2], phi[2];                       ///< g_3al, g_3'ar; phi_l, phi_r
  bool physical[2];                          ///< inside the physiological / seed-compatible range
};

/// A zero point of g_3al (which 0) or g_3'ar (1) on a grid edge.
struct AnkleGZero {
  int seat, which;
  double delta;                                        ///< rad
  double theta3_l, theta3_r, theta4, g, phi_l, phi_r;  ///< rad; g in rad/(N m s^2)
  int direction;                                       ///< 0: found along theta3, 1: along theta4
  bool physical[2];                                    ///< inside the physiological / seed-compatible range
};

struct AnkleGSeat {
  std::string name;      ///< "upright", "recumbent"
  Model model;           ///< physiological ankle range (the g-functions do not depend on it)
  double gamma[2][2];    ///< [range][gamma1, gamma2], rad
  double window = 0;     ///< theta3 shown in [window, window + 2 pi), rad
  /// physical_foot_range of the left foot every range_step, per range.
  std::vector<std::vector<std::array<double, 2>>> range[2];
  int physical_points[2] = {};            ///< grid points inside each range
  double g_min[2][2], g_max[2][2];        ///< [range][function] over those points
};

/// g over a revolution with both feet fixed at one angle.
struct AnkleGProfile {
  double theta3 = 0;                          ///< rad
  std::string changed_parameters;
  std::vector<std::array<double, 5>> rows;    ///< theta4, g_3al, g_3'ar, phi_l, phi_r (rad, rad/(N m s^2))
  double lo[2] = {0, 0}, hi[2] = {0, 0};      ///< range of each function
};

struct AnkleGContoursResult {
  AnkleGContoursOptions options;
  double step = 0;           ///< grid step actually used, rad (360 deg / n)
  double range_step = 0;     ///< crank step of the physical-range curves, rad
  std::vector<double> deltas;  ///< rad
  std::vector<AnkleGSeat> seats;
  std::vector<AnkleGGridPoint> grid;
  std::vector<AnkleGZero> zeros;
  int configurations = 0, unsolved = 0, refinements = 0, poles = 0, stuck_edges = 0;
  std::optional<AnkleGProfile> profile;
};

/// The grid and its zero points for `base` (bicycle_3dof with the user's
/// preset), `parameters` applied after each seat's and range's presets.
/// Throws Error on bad options (a fixed theta3 outside the physical range
/// included). `progress` (may be null) hears the seat, delta and row reached.
AnkleGContoursResult compute_ankle_g_contours(const Model& base,
                                              const std::vector<std::pair<std::string, double>>& parameters,
                                              const AnkleGContoursOptions& options, Progress* progress = nullptr);

/// grid.csv, zeros.csv, range.csv (profile.csv), the plots and the summary.
void report_ankle_g_contours(const AnkleGContoursResult& result, StudyOutput& out);

}  // namespace biodyn::studies
