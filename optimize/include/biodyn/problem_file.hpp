// Optimal-control problem files (YAML, docs/optimal-control.md): the model
// and its parameters, the mesh, duration, bounds, conditions, path
// constraints, objective and initial guess, turned into an
// OptimalControlProblem with every name checked against the model.
#pragma once

#include <functional>
#include <string>
#include <string_view>

#include "biodyn/optimal_control.hpp"

namespace biodyn {

struct ProblemFile {
  std::string path;
  Model model;
  OptimalControlProblem problem;
  std::string output;  ///< output path prefix from the file ("" when absent)
};

/// Reads a problem file. `find_model` resolves the model name (for example
/// biodyn::find_model). Throws Error with one line
/// "file:line:col: error: ..." naming the field.
ProblemFile read_problem_file(const std::string& path,
                              const std::function<const ModelInfo&(std::string_view)>& find_model);

/// User objective terms a program makes available to problem files by name
/// (objective: {user: {NAME: weight}}).
void register_user_term(const std::string& name, OptimalControlProblem::UserTerm term);

/// Reads a guess table from a CSV file written by `biodyn simulate` or
/// `biodyn optimize`: a column t (s) or phase, then any of the coordinate
/// names, rates as NAME_d and input names; other columns are ignored.
OptimalControlProblem::Guess read_guess_csv(const Model& model, const std::string& path);

}  // namespace biodyn
