// The rowing_steady_state study's compute half (analysis/studies/
// rowing_steady_state.cpp): the periodic stroke by Newton shooting, the
// torque adjusted to the knee targets, re-simulated over several periods,
// and its monodromy matrix.
#pragma once

#include <Eigen/Dense>

#include <vector>

#include "biodyn/analysis/rowing.hpp"

namespace biodyn::studies {

struct RowingSteadyOptions {
  rowing::SteadySearch search;  ///< torque guess, state guess, adjust, targets, rtol
  int periods = 5;              ///< re-simulated from the fixed point
};

struct RowingSteadyResult {
  rowing::SteadyStroke steady;  ///< converged (compute throws otherwise)
  rowing::Stroke long_run;      ///< `periods` periods from the fixed point, sampled every 5 ms
  struct Return {
    double t, q1_error, q1_rate_error;  // s, rad, rad/s: the state at t = kP against the fixed point
  };
  std::vector<Return> returns;
  Eigen::Matrix2d monodromy;    ///< the stroke map's Jacobian at the fixed point
  Eigen::Vector2cd multipliers; ///< its eigenvalues
};

/// Throws Error (from find_steady_stroke's failure) when no steady stroke is found.
RowingSteadyResult compute_rowing_steady_state(const rowing::Rower& rower, const RowingSteadyOptions& options);

}  // namespace biodyn::studies
