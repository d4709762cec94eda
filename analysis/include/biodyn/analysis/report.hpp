// Small helpers of the studies' report halves: number formatting, CSV header
// cells and the JSON `units` object of the output vocabulary (docs/outputs.md:
// SI values under bare names, units given once).
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <string>

#include "biodyn/units.hpp"  // header_cell: "name [unit]"

namespace biodyn::studies {

/// One number formatted by a printf pattern with one conversion ("%.2f", "%.3g").
std::string format(const char* pattern, double v);
/// "%g" of v.
std::string number(double v);
/// v with `digits` decimals.
std::string fixed(double v, int digits);
/// The `units` object of a summary: every non-integer number in `summary`
/// (or array of numbers) by its dotted path (array indices left out, e.g.
/// "rows.per_start.time"), its unit taken from `units` by the key's
/// bare name. Throws biodyn::Error for a number whose key has no unit (a
/// study that forgot one).
nlohmann::ordered_json units_of(const nlohmann::ordered_json& summary, const std::map<std::string, std::string>& units);

}  // namespace biodyn::studies
