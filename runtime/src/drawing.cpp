#include "biodyn/drawing.hpp"

#include <algorithm>
#include <sstream>

#include "biodyn/error.hpp"

namespace biodyn {

StickFigure stick_figure(const Model& model, const double* q) {
  const ModelInfo& info = model.info();
  if (info.num_drawing_indices == 0) throw Error(std::string(info.name) + " has no 'drawing' in its model file");
  StickFigure f;
  f.xy.resize(2 * info.num_points);
  info.point_positions(model.args(q), f.xy.data());
  std::ostringstream lines;
  lines.precision(9);
  bool first = true;
  for (int k = 0; k < info.num_drawing_indices; ++k) {
    const int i = info.drawing[k];
    if (i < 0) {
      lines << "\n\n";
      ++f.num_polylines;
      continue;
    }
    const double x = f.xy[2 * i], y = f.xy[2 * i + 1];
    if (first) f.lo_x = f.hi_x = x, f.lo_y = f.hi_y = y, first = false;
    f.lo_x = std::min(f.lo_x, x), f.hi_x = std::max(f.hi_x, x);
    f.lo_y = std::min(f.lo_y, y), f.hi_y = std::max(f.hi_y, y);
    lines << x << " " << y << "\n";
  }
  f.polylines = lines.str();
  return f;
}

std::string square_view(double lo_x, double hi_x, double lo_y, double hi_y) {
  const double pad = 0.08 * std::max(hi_x - lo_x, hi_y - lo_y) + 0.02;
  const double cx = 0.5 * (lo_x + hi_x), cy = 0.5 * (lo_y + hi_y);
  const double half = 0.5 * std::max(hi_x - lo_x, hi_y - lo_y) + pad;
  std::ostringstream s;
  s << "set size ratio -1\nset xrange [" << cx - half << ":" << cx + half << "]\nset yrange [" << cy - half << ":"
    << cy + half << "]\n";
  return s.str();
}

}  // namespace biodyn
