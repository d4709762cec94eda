// Exact derivatives of straight-line programs, for the optimal-control
// kernels: forward-mode differentiation let by let for Jacobians, and
// forward over reverse for Hessians (a reverse sweep for the gradient, then
// one forward sweep over it), so derivatives stay straight-line programs over
// named intermediates (nothing is expanded).
#pragma once

#include <string>
#include <vector>

#include "program.hpp"

namespace biodyn::gen {

struct ProgramJacobian {
  Program program;                               ///< the input's lets plus the derivative lets
  std::vector<std::vector<GiNaC::ex>> jacobian;  ///< [output][variable], in terms of `program`'s lets
};

/// The symbols that occur in `e`.
std::vector<GiNaC::ex> symbols_of(const GiNaC::ex& e);

/// d outputs / d variables of `program`. Every nonzero derivative of a let is
/// itself a let named `<prefix>_<let>_<variable>`; exact zeros are dropped,
/// which is what makes the result sparse.
ProgramJacobian differentiate(const Program& program, const std::vector<GiNaC::symbol>& variables,
                              const std::string& prefix);

struct ProgramHessian {
  Program program;                                ///< the input's lets plus the derivative lets
  std::vector<std::pair<int, int>> pattern;       ///< (row, column) of each output, row >= column
  std::vector<GiNaC::ex> values;                  ///< the structurally nonzero lower triangle, row by row
};

/// The gradient of sum_k weights_k outputs_k in `variables` by one reverse
/// sweep: the adjoint of every let that the weighted sum reads is a let
/// named `<prefix>_<let>`, and the program's outputs are the gradient
/// (variables in order). Its size is that of `program` times a constant,
/// whatever the number of variables.
Program gradient_program(const Program& program, const std::vector<GiNaC::ex>& weights,
                         const std::vector<GiNaC::symbol>& variables, const std::string& prefix);

/// The lower triangle of the Hessian of sum_k weights_k outputs_k in
/// `variables` (the weights are symbols, the multipliers of a Lagrangian):
/// forward over reverse, `differentiate` applied to `gradient_program`, so
/// its cost grows with the number of variables, not its square. Exact zeros
/// are left out of the pattern.
ProgramHessian weighted_hessian(const Program& program, const std::vector<GiNaC::ex>& weights,
                                const std::vector<GiNaC::symbol>& variables, const std::string& prefix);

}  // namespace biodyn::gen
