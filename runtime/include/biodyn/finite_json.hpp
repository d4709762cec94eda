// The last guard before a JSON document is written: nlohmann::json writes a
// NaN or an infinity as null, so every number is checked first. A template
// on the JSON type, so the runtime needs no JSON library.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

#include "biodyn/error.hpp"

namespace biodyn {

/// Throws Error naming `what` (a file or "the JSON output"), the key path
/// and the value when a number in `j` is not finite.
template <typename Json>
void check_finite_json(const Json& j, const std::string& what, const std::string& path = "") {
  if (j.is_number_float()) {
    const double v = j.template get<double>();
    if (std::isfinite(v)) return;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    throw Error(what + ": refusing to write the non-finite value " + buf + " of '" + (path.empty() ? "." : path) +
                "'");
  }
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      check_finite_json(it.value(), what, path.empty() ? it.key() : path + "." + it.key());
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i) check_finite_json(j[i], what, path + "[" + std::to_string(i) + "]");
  }
}

}  // namespace biodyn
