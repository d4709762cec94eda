// Common-subexpression elimination and C++ printing of one straight-line
// program. Every subexpression used more than once becomes a numbered
// `const double wK`, in the order first needed, so output is deterministic.
#pragma once

#include <map>
#include <string>

#include "program.hpp"

namespace biodyn::gen {

struct EmittedBody {
  std::string code;           // statements, each on its own line, indented
  double ops_before_cse = 0;  // operations if each output were evaluated as a tree
  double ops_after_cse = 0;   // operations in `code`
};

/// `names` maps each free symbol (coordinates, rates, parameters, inputs)
/// to the C++ expression that reads it, such as "q[0]". Writes the outputs
/// to `out[k]`.
EmittedBody emit_body(const Program& program, const std::map<GiNaC::ex, std::string, GiNaC::ex_is_less>& names);

/// Counts operations of `e` evaluated as a tree (no sharing).
double tree_operations(const GiNaC::ex& e);

}  // namespace biodyn::gen
