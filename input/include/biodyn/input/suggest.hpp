// Name lookup with "did you mean": the closest valid names to a misspelled
// one, for every unknown model, coordinate, input, parameter, preset, study,
// option or key.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace biodyn::input {

/// The 1-3 candidates closest to `name` (edit distance with transpositions,
/// ignoring case; all at the smallest distance found, up to `max`); none when
/// nothing is near enough.
std::vector<std::string> suggest(std::string_view name, const std::vector<std::string>& candidates,
                                 size_t max = 3);

/// The tail of an "unknown NAME" message: " (did you mean a?)",
/// " (did you mean a or b?)", else "; expected one of: a, b, c" (the first 12),
/// or "; there are none".
std::string hint(std::string_view name, const std::vector<std::string>& candidates);

}  // namespace biodyn::input
