#include "biodyn/analysis/report.hpp"

#include <cstdio>

#include "biodyn/error.hpp"

namespace biodyn::studies {

std::string format(const char* pattern, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, pattern, v);
  return buf;
}

std::string number(double v) { return format("%g", v); }

std::string fixed(double v, int digits) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

namespace {

// Whether j holds a number that is not a whole count (integers and booleans
// need no unit), itself or as the elements of an array.
bool needs_unit(const nlohmann::ordered_json& j) {
  if (j.is_number_float()) return true;
  if (!j.is_array()) return false;
  for (const auto& e : j)
    if (e.is_number_float() || (e.is_array() && needs_unit(e))) return true;
  return false;
}

void walk(const nlohmann::ordered_json& j, const std::string& path, const std::string& key,
          const std::map<std::string, std::string>& units, nlohmann::ordered_json& out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) walk(v, path.empty() ? k : path + "." + k, k, units, out);
    return;
  }
  if (j.is_array() && !j.empty() && j[0].is_object()) {
    for (const auto& e : j) walk(e, path, key, units, out);  // indices left out (docs/outputs.md)
    return;
  }
  if (!needs_unit(j) || out.contains(path)) return;
  const auto it = units.find(key);
  if (it == units.end()) throw Error("study summary: no unit for '" + path + "'");
  out[path] = it->second;
}

}  // namespace

nlohmann::ordered_json units_of(const nlohmann::ordered_json& summary, const std::map<std::string, std::string>& units) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  walk(summary, "", "", units, out);
  return out;
}

}  // namespace biodyn::studies
