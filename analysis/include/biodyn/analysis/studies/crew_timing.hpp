// The crew_timing study's compute half (analysis/studies/crew_timing.cpp):
// one rower's slider power over a period, summed over k rowers offset by d,
// and the peak and RMS fluctuation against d.
#pragma once

#include <Eigen/Dense>

#include <optional>
#include <vector>

#include "biodyn/analysis/rowing.hpp"

namespace biodyn::studies {

struct CrewTimingOptions {
  int samples = 3000;          ///< per period (cells of P / samples)
  int max_rowers = 8;          ///< crews of 2 .. max_rowers
  double offset_step = 0.01;   ///< s, a whole number of cells
  int curve = 0;               ///< 0: rowing_stroke's single stroke; 1: rowing_steady_state's periodic stroke
  std::optional<rowing::Ramp> ramp;  ///< curve 0: given; empty: calibrated from ramp_guess
  rowing::Ramp ramp_guess{10, 0.4};
};

struct Fluctuation {
  double mean, peak, minimum, rms;  ///< W; rms about the mean
};

struct CrewTimingResult {
  double dt = 0;                    ///< s, the cell
  int step = 0;                     ///< cells per offset step
  rowing::Ramp ramp{0, 0};          ///< curve 0
  rowing::PeriodicTorque torque{0, 0, 0};  ///< curve 1
  Eigen::Vector2d fixed_point{0, 0};       ///< curve 1: (q1, q1') at t = 0
  rowing::Stroke stroke;            ///< one rower's period
  std::vector<double> one;          ///< W, one rower's power averaged over each cell
  Fluctuation single{};
  struct Row {                      ///< one offset of one crew
    int rowers;
    double offset;                  ///< s
    Fluctuation f;
    double rms_relative;            ///< to the synchronised crew's
  };
  std::vector<Row> table;
  struct Crew {
    int rowers;
    Fluctuation synchronised;
    double smallest_rms_offset;     ///< s
    Fluctuation smallest_rms;
    double smallest_peak_offset;    ///< s
    double smallest_peak;           ///< W
  };
  std::vector<Crew> crews;
};

/// S for k rowers offset by `shift` cells each, over one period.
std::vector<double> summed_power(const std::vector<double>& one, int k, int shift);
Fluctuation fluctuation(const std::vector<double>& s);

/// Throws Error for bad options or when the stroke cannot be found.
CrewTimingResult compute_crew_timing(const rowing::Rower& rower, const CrewTimingOptions& options);

}  // namespace biodyn::studies
