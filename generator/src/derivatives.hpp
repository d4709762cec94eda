// Exact derivatives of straight-line programs, for the optimal-control
// kernels: forward-mode differentiation let by let, so derivatives stay
// straight-line programs over named intermediates (nothing is expanded).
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

}  // namespace biodyn::gen
