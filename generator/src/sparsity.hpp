// Sparsity patterns of the full and reduced quantities (issue 6), emitted
// beside the kernels as a biodyn::SparsityInfo so that the runtime can
// analyse sparse factorisations once per model. Patterns are structural: an
// entry is in the pattern unless it is identically zero.
#pragma once

#include <string>
#include <vector>

#include "derive.hpp"

namespace biodyn::gen {

/// A boolean matrix, column-major.
struct Pattern {
  int rows = 0, cols = 0;
  std::vector<bool> nonzero;
  bool at(int i, int j) const { return nonzero[static_cast<size_t>(j) * rows + i]; }
};

struct Sparsity {
  Pattern mass_matrix;          // nq x nq
  Pattern constraint_jacobian;  // nd x nq
  Pattern velocity_map;         // nd x ni: A = -J_dep^-1 J_ind, each coupled block of J_dep dense
  Pattern reduced_mass_matrix;  // ni x ni: N^T M N
  int largest_dependent_block = 0;
};

Sparsity sparsity_of(const Model& model, const Dynamics& dynamics);

/// C++ definitions of the pattern arrays and of `const biodyn::SparsityInfo
/// kSparsity` (inside the model's anonymous namespace); `reduced_kernels`
/// says whether the generator emitted the reduced kernels.
std::string emit_sparsity(const Sparsity& sparsity, bool reduced_kernels);

}  // namespace biodyn::gen
