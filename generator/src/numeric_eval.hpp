// Numerical evaluation of symbolic expressions inside the generator, for
// validation (positive masses, closing the loops at the reference
// configuration) and for the tests that compare derivations.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "model.hpp"

namespace biodyn::gen {

/// The value of `e` after substituting `values`, or nothing when the result
/// is not a real number (a symbol is left, or it is complex or infinite).
std::optional<double> numeric_value(const GiNaC::ex& e, const GiNaC::exmap& values);

/// Parameters at their defaults and coordinates at their guesses.
GiNaC::exmap reference_values(const Model& model);

struct LoopClosure {
  bool converged = false;
  double residual = 0.0;       // max |phi| at the last iterate
  std::vector<double> values;  // dependent coordinates, in model.dependent() order
  std::string message;         // why it failed
};

/// Newton on the constraints in the dependent coordinates from their guesses,
/// with the independent ones at their guesses.
LoopClosure close_loops(const Model& model, double tolerance, int max_iterations);

}  // namespace biodyn::gen
