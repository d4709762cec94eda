// The equilibria study (seed 001, section 2.2 and Figure 2.2) in two halves:
// compute_equilibria finds the zero-input equilibria of bicycle_1dof against
// the seat angle xi; report_equilibria writes its CSV, JSON and plots.
#pragma once

#include <cstddef>
#include <vector>

#include "biodyn/model.hpp"
#include "biodyn/analysis/study.hpp"

namespace biodyn::studies {

struct EquilibriaOptions {
  double step_deg = 1;       ///< seat angle step (deg, as --set step= gives it)
  double xi_min_deg = 0;     ///< first seat angle (deg, within [0, 180])
  double xi_max_deg = 180;   ///< last seat angle (deg, within [0, 180])
  int samples = 720;         ///< crank samples per revolution for the sign changes
};

struct Equilibrium {
  double theta4;  ///< rad, in [0, 2 pi)
  double slope;   ///< dF_r/dtheta4, N m/rad
  bool stable;    ///< slope < 0
};

/// The equilibria of one seat, and the rest torque on the sweep's samples.
struct SeatEquilibria {
  double xi = 0;                   ///< rad
  std::vector<Equilibrium> roots;  ///< by crank angle
  std::vector<double> theta4;      ///< samples, rad
  std::vector<double> torque;      ///< F_r at rest with zero inputs, N m
  double largest_residual = 0;     ///< max |F_r| at the refined roots, N m
};

struct EquilibriaResult {
  EquilibriaOptions options;
  std::string model;                ///< the model's name
  std::string parameters;           ///< the changed parameters ("" for the defaults)
  std::vector<SeatEquilibria> seats;  ///< the sweep, by seat angle (roots only: no torque samples)
  std::size_t fewest = 0, most = 0;   ///< equilibria per seat
  double largest_residual = 0;        ///< max |F_r| at the roots over the sweep, N m
  double twin_mismatch = 0;           ///< largest distance of an equilibrium's half-turn twin, rad
  SeatEquilibria upright, recumbent;  ///< the seed's seats, xi = 85 and 20 deg, with their torque samples
};

/// The sweep for `base` (bicycle_1dof with the user's preset and parameters;
/// xi is replaced by the sweep). Throws Error on bad options or when the
/// loops cannot be closed. `progress` (may be null) hears the seat reached.
EquilibriaResult compute_equilibria(const Model& base, const EquilibriaOptions& options, Progress* progress = nullptr);

/// equilibria.csv, rest_torque.csv, the plots and the summary.
void report_equilibria(const EquilibriaResult& result, StudyOutput& out);

}  // namespace biodyn::studies
