#include "biodyn/analysis/report.hpp"

#include <set>

#include "biodyn/error.hpp"

namespace biodyn::studies {
namespace {

bool numeric(const nlohmann::ordered_json& v) {
  if (v.is_number()) return true;
  if (!v.is_array() || v.empty()) return false;
  for (const auto& e : v)
    if (!numeric(e)) return false;
  return true;
}

bool integer(const nlohmann::ordered_json& v) {
  if (v.is_number()) return v.is_number_integer();
  for (const auto& e : v)
    if (!integer(e)) return false;
  return true;
}

void walk(const nlohmann::ordered_json& node, const std::string& prefix, const std::map<std::string, std::string>& units,
          nlohmann::ordered_json& out, std::set<std::string>& seen) {
  for (const auto& [key, value] : node.items()) {
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    if (value.is_object()) {
      walk(value, path, units, out, seen);
    } else if (value.is_array() && !value.empty() && value.front().is_object()) {
      for (const auto& element : value)
        if (element.is_object()) walk(element, path + "[]", units, out, seen);
    } else if (numeric(value)) {
      if (!seen.insert(path).second) continue;
      auto it = units.find(path);
      if (it == units.end()) it = units.find(key);
      if (it != units.end()) {
        out[path] = it->second;
      } else if (!integer(value)) {
        throw Error("internal error: the summary's '" + path + "' has no unit (docs/outputs.md)");
      }
    }
  }
}

}  // namespace

void add_units(nlohmann::ordered_json& summary, const std::map<std::string, std::string>& units) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  std::set<std::string> seen;
  summary.erase("units");
  walk(summary, "", units, out, seen);
  summary["units"] = out;
}

}  // namespace biodyn::studies
