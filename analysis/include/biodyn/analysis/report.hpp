// What the studies' report halves share: the `units` object of a JSON
// summary and CSV header cells with units, as docs/outputs.md describes.
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <string>

namespace biodyn::studies {

/// "t [s]": a CSV header cell.
inline std::string header(const std::string& name, const std::string& unit) { return name + " [" + unit + "]"; }

/// Sets summary["units"]: the dotted path of every numeric leaf (a number or
/// an array of numbers; arrays of objects as "key[].leaf") mapped to its
/// unit. `units` gives the unit by the leaf's key or by its whole path (the
/// path wins). Integer leaves without a unit are counts and are left out; a
/// floating-point leaf without one is a programming error (Error naming it),
/// so a new figure cannot be written without its unit.
void add_units(nlohmann::ordered_json& summary, const std::map<std::string, std::string>& units);

}  // namespace biodyn::studies
