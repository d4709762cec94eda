// The study `picture`: a model's drawing (the polylines of its model file)
// at a chosen configuration; compute half (the figure) and report half (PNG).
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "biodyn/drawing.hpp"
#include "biodyn/model.hpp"
#include "biodyn/analysis/study.hpp"

namespace biodyn::studies {

struct PictureResult {
  std::string model;
  Eigen::VectorXd q_independent;  // rad (or m): where it is drawn
  std::string title;
  StickFigure figure;
  /// The drawn points with their names, one per place (H_l and H coincide
  /// when the loop is closed): x, y (m), name.
  struct Label {
    double x, y;
    std::string name;
  };
  std::vector<Label> labels;
};

/// The model at the independent coordinates `q_independent`.
PictureResult compute_picture(const Model& model, const Eigen::VectorXd& q_independent);
/// picture_<model>.dat and .png.
void report_picture(const PictureResult& result, StudyOutput& out);

}  // namespace biodyn::studies
