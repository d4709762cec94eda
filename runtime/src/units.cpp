// Units of outputs (see biodyn/units.hpp and docs/outputs.md).
#include "biodyn/units.hpp"

#include <stdexcept>

#include "biodyn/constraint_forces.hpp"

namespace biodyn {

namespace {

// The name and the unit as the model file gives them.
std::pair<const char*, const char*> raw(const ModelInfo& info, Quantity kind, int index) {
  switch (kind) {
    case Quantity::kCoordinate: return {info.coordinates[index].name, info.coordinates[index].unit};
    case Quantity::kInput: return {info.inputs[index].name, info.inputs[index].unit};
    case Quantity::kParameter: return {info.parameters[index].name, info.parameters[index].unit};
    case Quantity::kOutput: return {info.outputs[index].name, info.outputs[index].unit};
    case Quantity::kConstraintForce: {
      const ConstraintInfo& c = constraint_of_row(info, index);
      return {c.name, c.unit};
    }
  }
  return {"", ""};
}

void check_index(const Model& model, Quantity kind, int index) {
  if (index < 0 || index >= count_of(model, kind)) throw std::out_of_range("biodyn: quantity index out of range");
}

}  // namespace

int count_of(const Model& model, Quantity kind) {
  const ModelInfo& info = model.info();
  switch (kind) {
    case Quantity::kCoordinate: return info.num_coordinates;
    case Quantity::kInput: return info.num_inputs;
    case Quantity::kParameter: return info.num_parameters;
    case Quantity::kOutput: return info.num_outputs;
    case Quantity::kConstraintForce: return info.constraint_info ? info.num_dependent : 0;
  }
  return 0;
}

std::string name_of(const Model& model, Quantity kind, int index) {
  check_index(model, kind, index);
  if (kind == Quantity::kConstraintForce) {
    const ConstraintInfo& c = constraint_of_row(model.info(), index);
    if (c.coincide) return std::string(c.name) + (index == c.first_row ? "_x" : "_y");
  }
  return raw(model.info(), kind, index).first;
}

std::string unit_of(const Model& model, Quantity kind, int index) {
  check_index(model, kind, index);
  const char* unit = raw(model.info(), kind, index).second;
  if (unit && *unit) return unit;
  switch (kind) {
    case Quantity::kCoordinate: return "rad";
    case Quantity::kInput: return "N m";
    case Quantity::kConstraintForce: return "N";
    default: return "1";
  }
}

std::vector<std::string> units_of(const Model& model, Quantity kind) {
  std::vector<std::string> out;
  for (int i = 0; i < count_of(model, kind); ++i) out.push_back(unit_of(model, kind, i));
  return out;
}

std::string coordinate_unit(const Model& model, int i) { return unit_of(model, Quantity::kCoordinate, i); }
std::string rate_unit(const Model& model, int i) { return time_derivative_unit(coordinate_unit(model, i), 1); }
std::string acceleration_unit(const Model& model, int i) { return time_derivative_unit(coordinate_unit(model, i), 2); }
std::string input_unit(const Model& model, int j) { return unit_of(model, Quantity::kInput, j); }
std::string parameter_unit(const Model& model, int k) { return unit_of(model, Quantity::kParameter, k); }
std::string output_unit(const Model& model, int k) { return unit_of(model, Quantity::kOutput, k); }

std::string time_derivative_unit(std::string_view unit, int order) {
  if (order <= 0) return std::string(unit);
  const std::string per = order == 1 ? "s" : "s^" + std::to_string(order);
  return ratio_unit(unit, per);
}

std::string generalized_force_unit(std::string_view unit) {
  if (unit == "rad" || unit.empty()) return "N m";
  if (unit == "m") return "N";
  return ratio_unit("J", unit);
}

std::string ratio_unit(std::string_view numerator, std::string_view denominator) {
  if (numerator == denominator) return "1";
  if (denominator == "1" || denominator.empty()) return std::string(numerator);
  const bool compound = denominator.find_first_of(" /") != std::string_view::npos;
  std::string out(numerator);
  out += '/';
  if (compound) out += '(';
  out += denominator;
  if (compound) out += ')';
  return out;
}

std::vector<std::vector<std::string>> ratio_units(const std::vector<std::string>& rows,
                                                  const std::vector<std::string>& cols) {
  std::vector<std::vector<std::string>> out;
  for (const auto& r : rows) {
    out.emplace_back();
    for (const auto& c : cols) out.back().push_back(ratio_unit(r, c));
  }
  return out;
}

std::string common_unit(const std::vector<std::string>& units) {
  for (const auto& u : units)
    if (u != units.front()) return "";
  return units.empty() ? "" : units.front();
}

std::string header_cell(std::string_view name, std::string_view unit) {
  std::string out(name);
  out += " [";
  out += unit.empty() ? std::string_view("1") : unit;
  out += ']';
  return out;
}

std::vector<std::string> header_cells(const Model& model, Quantity kind, std::string_view suffix,
                                      int derivative_order) {
  std::vector<std::string> out;
  for (int i = 0; i < count_of(model, kind); ++i)
    out.push_back(header_cell(name_of(model, kind, i) + std::string(suffix),
                              time_derivative_unit(unit_of(model, kind, i), derivative_order)));
  return out;
}

Units& Units::set(const std::string& key, const std::string& unit) {
  for (auto& [k, e] : entries_)
    if (k == key) return e = unit, *this;
  entries_.emplace_back(key, unit);
  return *this;
}

Units& Units::set(const std::string& key, std::vector<std::string> units) {
  for (auto& [k, e] : entries_)
    if (k == key) return e = std::move(units), *this;
  entries_.emplace_back(key, std::move(units));
  return *this;
}

Units& Units::set(const std::string& key, std::vector<std::vector<std::string>> units) {
  for (auto& [k, e] : entries_)
    if (k == key) return e = std::move(units), *this;
  entries_.emplace_back(key, std::move(units));
  return *this;
}

Units& Units::state(const Model& model, const std::string& prefix, std::string_view which) {
  auto wanted = [&](std::string_view key) {
    size_t start = 0;
    while (start <= which.size()) {
      size_t end = which.find(',', start);
      if (end == std::string_view::npos) end = which.size();
      if (which.substr(start, end - start) == key) return true;
      start = end + 1;
    }
    return false;
  };
  const std::vector<std::string> q = units_of(model, Quantity::kCoordinate);
  for (int order = 0; order < 3; ++order) {
    const char* key = order == 0 ? "q" : order == 1 ? "qd" : "qdd";
    if (!wanted(key)) continue;
    std::vector<std::string> units;
    for (const auto& u : q) units.push_back(time_derivative_unit(u, order));
    set(prefix + key, std::move(units));
  }
  if (wanted("u")) set(prefix + "u", units_of(model, Quantity::kInput));
  return *this;
}

Units& Units::merge(const Units& other, const std::string& prefix) {
  for (const auto& item : other.entries_) {
    const std::string& key = item.first;  // (clang 14 cannot capture a structured binding)
    std::visit([&](const auto& e) { set(prefix + key, e); }, item.second);
  }
  return *this;
}

}  // namespace biodyn
