// A straight-line program: named intermediate quantities ("lets") in
// dependency order, then the kernel's outputs. Stages build programs from
// symbolic quantities; the emitter turns one into flat C++.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <ginac/ginac.h>

namespace biodyn::gen {

struct Program {
  std::vector<std::pair<GiNaC::symbol, GiNaC::ex>> lets;
  std::vector<GiNaC::ex> outputs;  // column-major for matrices
};

/// One emitted kernel: its name, shape, the argument arrays it reads and its
/// program.
struct KernelProgram {
  std::string name;
  std::string doc;  // meaning and layout of the output array
  int rows = 0, cols = 1;
  bool uses_q = false, uses_qd = false, uses_qdd = false, uses_u = false;
  Program program;
  /// When not empty, the kernel is the same function as this one (the
  /// reduced kernels of a model without constraints) and calls it.
  std::string alias_of;
  /// Symbols read from args.lambda (multipliers of a Hessian kernel), in order.
  std::vector<GiNaC::symbol> multipliers;
  /// Sparse kernels: the (row, column) of each output. Emitted as the index
  /// arrays `<pattern_name>_rows/_cols` of the ModelInfo.
  std::vector<std::pair<int, int>> pattern;
  std::string pattern_name;
  /// Not emitted: its ModelInfo entry is null and the runtime computes the
  /// quantity from the full kernels (the reduced kernels of large loops).
  bool absent = false;
  /// When not empty and the kernel's own code would be split (large
  /// models), it is emitted as a view: it calls this kernel (which computes
  /// the same values among others) and copies `rows * cols` outputs from
  /// `view_offset`, so the large code is compiled once.
  std::string view_of;
  int view_offset = 0;
};

}  // namespace biodyn::gen
