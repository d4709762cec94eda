// A picture of a model: its drawing (the polylines of its model file) at a
// chosen configuration, as a PNG, so a user sees that the model is the one
// they meant. Works for every model with a `drawing`.
#include "biodyn/analysis/studies/picture.hpp"

#include <cmath>
#include <sstream>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/io.hpp"
#include "biodyn/analysis/report.hpp"

namespace biodyn::studies {

PictureResult compute_picture(const Model& model, const Eigen::VectorXd& q_independent) {
  const ModelInfo& info = model.info();
  PictureResult result;
  result.model = info.name;
  result.q_independent = q_independent;
  Data data(model);
  assemble(model, data, q_independent.data());
  result.figure = stick_figure(model, data.q.data());
  const std::vector<double>& xy = result.figure.xy;
  std::vector<int> labelled;
  for (int k = 0; k < info.num_drawing_indices; ++k) {
    const int i = info.drawing[k];
    if (i < 0) continue;
    bool seen = false;
    for (int j : labelled) seen |= std::hypot(xy[2 * i] - xy[2 * j], xy[2 * i + 1] - xy[2 * j + 1]) < 1e-9;
    if (seen) continue;
    labelled.push_back(i);
    result.labels.push_back({xy[2 * i], xy[2 * i + 1], info.points[i].name});
  }
  std::ostringstream title;
  title << info.name;
  for (int k = 0; k < q_independent.size(); ++k)
    title << (k ? ", " : " at ") << info.coordinates[info.independent_index[k]].name << " = "
          << q_independent[k] * 180 / M_PI << " deg";
  result.title = title.str();
  return result;
}

void report_picture(const PictureResult& result, StudyOutput& out) {
  const StickFigure& figure = result.figure;
  std::ostringstream labels;
  for (const auto& l : result.labels) labels << l.x << " " << l.y << " " << l.name << "\n";
  // Every polyline is its own index; labels are the last block.
  const std::string data_path = out.path(result.model + ".dat");
  write_file_atomic(data_path, figure.polylines + labels.str());
  const int blocks = figure.num_polylines;
  std::ostringstream script;
  script << "set title '" << result.title << "'\nset grid\nunset key\n"
         << square_view(figure.lo_x, figure.hi_x, figure.lo_y, figure.hi_y) << "set xlabel 'x [m]'\nset ylabel 'y [m]'\n"
         << "plot for [i=0:" << blocks - 1 << "] " << gnuplot_string(data_path) << " index i with linespoints lw 3 pt 7 ps 1.2 lc i+1, \\\n"
         << "     " << gnuplot_string(data_path) << " index " << blocks << " using 1:2:3 with labels offset 1.2,0.8 font 'Sans,10'\n";
  render_plot(out.path(result.model + ".png"), script.str(), 800, 800);
  out.summary["model"] = result.model;
  out.say("drew " + result.title + " (" + std::to_string(figure.num_polylines) + " polylines, " +
          std::to_string(result.labels.size()) + " named points)");
}

namespace {

void run(const StudyArgs& args, StudyOutput& out) {
  allow_options(args, "picture", {"theta4"});
  // bicycle_3dof unless --model names another model with a drawing.
  const char* name = args.model.empty() ? "bicycle_3dof" : args.model.c_str();
  const Model model = configured_model(name, args);
  const ModelInfo& info = model.info();
  Eigen::VectorXd q(info.num_independent);
  for (int k = 0; k < q.size(); ++k) q[k] = info.coordinates[info.independent_index[k]].guess;
  // --set theta4=DEG moves the crank (models with a theta4).
  if (args.options.count("theta4")) {
    const int k = model.independent_position("theta4");
    q[k] = option(args, "theta4", 0) * M_PI / 180;
  }
  report_picture(compute_picture(model, q), out);
}

}  // namespace

BIODYN_REGISTER_STUDY(kPicture, "picture", "a stick figure of a model at a chosen configuration", "bicycle_3dof",
                      "theta4=crank angle in deg (models with a crank); --model NAME for another model", run, "theta4");

}  // namespace biodyn::studies
