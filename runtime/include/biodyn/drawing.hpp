// Stick figures: a model's drawing (polylines through its named points, from
// the `drawing` of its model file) at a configuration, as gnuplot data, for
// pictures and animations.
#pragma once

#include <string>
#include <vector>

#include "biodyn/model.hpp"

namespace biodyn {

struct StickFigure {
  std::vector<double> xy;  ///< [x0, y0, x1, y1, ...] of every named point, m
  std::string polylines;   ///< one gnuplot data block per polyline, each ended by two blank lines
  int num_polylines = 0;
  double lo_x = 0, hi_x = 0, lo_y = 0, hi_y = 0;  ///< bounding box of the drawn points
};

/// The drawing at the full coordinates q. Throws Error for a model without
/// a drawing.
StickFigure stick_figure(const Model& model, const double* q);

/// gnuplot commands that fix a square view around [lo_x, hi_x] x [lo_y, hi_y]
/// with a margin, equal scales on both axes.
std::string square_view(double lo_x, double hi_x, double lo_y, double hi_y);

}  // namespace biodyn
