// The rowing_stroke study's compute half (analysis/studies/rowing_stroke.cpp):
// one stroke of rowing_legs from rest at the catch under the seed's ramp
// (given, or calibrated by its two conditions) and optionally a user curve.
#pragma once

#include <optional>

#include "biodyn/analysis/rowing.hpp"

namespace biodyn::studies {

struct RowingStrokeOptions {
  rowing::StrokeOptions stroke = [] {
    rowing::StrokeOptions o;
    o.duration = 2 * rowing::kPeriod;
    return o;
  }();
  std::optional<rowing::Ramp> ramp;     ///< given; empty: calibrated from ramp_guess
  rowing::Ramp ramp_guess{10, 0.4};     ///< N m, s
  rowing::Knots knots;                  ///< a user curve; no knots: none
};

struct RowingStrokeResult {
  rowing::Ramp ramp{0, 0};
  bool calibrated = false;
  rowing::ShootingResult calibration;     ///< when calibrated
  rowing::Stroke ramp_stroke;
  std::optional<rowing::Stroke> user_stroke;
};

/// Throws Error when the calibration does not converge.
RowingStrokeResult compute_rowing_stroke(const rowing::Rower& rower, const RowingStrokeOptions& options);

}  // namespace biodyn::studies
