// Kernel splitting (issue 6): a large straight-line kernel becomes several
// functions, so that the C++ compiler's cost, which grows faster than
// linearly with the size of one function, stays bounded.
#pragma once

#include <string>

namespace biodyn::gen {

/// Kernels whose body is longer than this (bytes of C++) are split.
inline constexpr size_t kSplitAboveBytes = 64 * 1024;
/// Target size of one part (bytes of C++).
inline constexpr size_t kPartBytes = 24 * 1024;

/// The C++ definition of kernel `name` from its straight-line body (lines
/// "  const double x = ...;" and "  out[k] = ...;", as emit_body prints them),
/// as consecutive parts, each a function of its own, called in order by
/// `name`. Values used by a later part are kept in a thread-local array
/// (no allocation, safe for concurrent callers); the rest stay local.
std::string split_kernel(const std::string& name, const std::string& body, size_t part_bytes = kPartBytes);

}  // namespace biodyn::gen
