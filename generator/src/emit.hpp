// Stage 4: emit the kernels of a model as a self-describing C++ header and
// source: flat straight-line code, one namespace per model, metadata and a
// registry entry (biodyn::ModelInfo).
#pragma once

#include <string>
#include <vector>

#include "model.hpp"
#include "program.hpp"
#include "sparsity.hpp"
#include "split.hpp"

namespace biodyn::gen {

inline constexpr const char* kGeneratorVersion = "0.1.0";

struct KernelReport {
  std::string name;
  double ops_before_cse = 0, ops_after_cse = 0;
};

struct EmittedModel {
  std::string header;  // <name>.hpp
  std::string source;  // <name>.cpp
  std::vector<KernelReport> kernels;
};

/// `derivation` names the derivation used ("jacobian" or "lagrange"), for the
/// banner; `sparsity` (sparsity_of the dynamics) goes into ModelInfo.
/// Kernels with more than `split_above` bytes of code are split.
EmittedModel emit_model(const Model& model, const std::vector<KernelProgram>& kernels,
                        const std::string& derivation, const Sparsity& sparsity,
                        size_t split_above = kSplitAboveBytes);

/// 64-bit FNV-1a of `text`, as 16 hex digits.
std::string fnv1a64(const std::string& text);

}  // namespace biodyn::gen
