// Units of every output: the ONE place where biodyn decides the unit string
// of a model quantity, a CSV header cell and the JSON `units` object
// (docs/outputs.md is the convention; every command and study uses this).
//
//   - A model quantity's unit is the model file's `unit:` (ModelInfo carries
//     it). A coordinate without one is an angle, "rad" (the generator's
//     default); an input without one does work on an angle, "N m"; a
//     parameter or output without one is a pure number, "1".
//   - Derivatives: "rad" -> "rad/s", "rad/s^2"; "m" -> "m/s", "m/s^2"; any
//     other unit U -> "U/s", "U/s^2" (time_derivative_unit).
//   - A CSV header cell is `name [unit]` (header_cell): "t [s]",
//     "theta4 [rad]", "u_hl [N m]", "ratio [1]".
//   - JSON: values are SI under bare keys; a top-level "units" object maps
//     each numeric key (a dotted path for nested objects, "optimum.final_time")
//     to its unit string, or to a list of unit strings (one per element, for
//     q, qd, qdd, u, ... of a model with angles and lengths), or to a list of
//     lists (a matrix, row by row); `*` in a key stands for any name
//     ("energy.segments.*.kinetic"), and a number inside an object that has
//     a "unit" field (describe's {name, unit, value}) needs no entry. Array
//     indices are not part of a key. Build it with Units and write it with
//     Units::json<nlohmann::ordered_json>() (a template, so the runtime
//     needs no JSON library).
//
// Example (a command's JSON summary):
//   Units units;
//   units.set("t_end", "s").set("work", "J").state(model);   // q, qd, qdd, u
//   out["coordinates"] = quantities_json<ordered_json>(model, Quantity::kCoordinate);
//   ...
//   out["units"] = units.json<ordered_json>();
// Example (a CSV header):
//   std::vector<std::string> columns = {header_cell("t", "s")};
//   for (int i = 0; i < model.num_coordinates(); ++i)
//     columns.push_back(header_cell(model.info().coordinates[i].name, coordinate_unit(model, i)));
#pragma once

#include <algorithm>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "biodyn/model.hpp"

namespace biodyn {

/// The kinds of named model quantities.
/// kConstraintForce: one per row of phi, the multipliers lambda
/// (biodyn/constraint_forces.hpp): NAME_x, NAME_y of a `coincide`
/// constraint, NAME of a scalar one, in N.
enum class Quantity { kCoordinate, kInput, kParameter, kOutput, kConstraintForce };

/// The unit of the quantity `index` of `kind` (see the rules above).
std::string unit_of(const Model& model, Quantity kind, int index);
/// The name of the quantity `index` of `kind`.
std::string name_of(const Model& model, Quantity kind, int index);
/// The number of quantities of `kind`.
int count_of(const Model& model, Quantity kind);
/// The units of all quantities of `kind`, in model order.
std::vector<std::string> units_of(const Model& model, Quantity kind);

/// Shorthands: unit_of(model, Quantity::kCoordinate, i), and its rate and
/// acceleration units.
std::string coordinate_unit(const Model& model, int i);
std::string rate_unit(const Model& model, int i);
std::string acceleration_unit(const Model& model, int i);
std::string input_unit(const Model& model, int j);
std::string parameter_unit(const Model& model, int k);
std::string output_unit(const Model& model, int k);

/// The unit of the `order`-th time derivative of a quantity in `unit`
/// (order 0: `unit` itself).
std::string time_derivative_unit(std::string_view unit, int order);
/// The generalised force that does work on a coordinate in `unit`:
/// "rad" -> "N m", "m" -> "N", U -> "J/U".
std::string generalized_force_unit(std::string_view unit);
/// `numerator` per `denominator`: "1" when they are equal, `numerator` when
/// the denominator is "1", else "numerator/denominator" with the
/// denominator in parentheses when it is a product or a quotient
/// ("m/rad", "N m/(rad/s^2)").
std::string ratio_unit(std::string_view numerator, std::string_view denominator);

/// The units of a matrix whose entry (i, j) is a `rows[i]` per a `cols[j]`
/// (ratio_unit), row by row: eval's reduced mass matrix is
/// ratio_units(generalised forces, accelerations).
std::vector<std::vector<std::string>> ratio_units(const std::vector<std::string>& rows,
                                                  const std::vector<std::string>& cols);

/// The unit every entry of `units` has, or "" when they differ or there are
/// none (for an axis label or a maximum over quantities: "1" when mixed).
std::string common_unit(const std::vector<std::string>& units);

/// The CSV header cell "name [unit]" (also a plot's axis label or legend entry).
std::string header_cell(std::string_view name, std::string_view unit);
/// The header cells of a model's quantities of `kind`, with `suffix` added
/// to every name (simulate's rates: suffix "_d", derivative order 1).
std::vector<std::string> header_cells(const Model& model, Quantity kind, std::string_view suffix = "",
                                      int derivative_order = 0);

/// The `units` object of a JSON document, in the order the keys were set.
class Units {
 public:
  using Entry = std::variant<std::string, std::vector<std::string>, std::vector<std::vector<std::string>>>;

  /// `key` (a dotted path for a nested value) has the unit `unit`; setting a
  /// key again replaces its unit.
  Units& set(const std::string& key, const std::string& unit);
  /// `key` is an array whose elements have the units `units`, in order.
  Units& set(const std::string& key, std::vector<std::string> units);
  /// `key` is a matrix (a list of rows) with these units, row by row.
  Units& set(const std::string& key, std::vector<std::vector<std::string>> units);
  /// q, qd, qdd (per coordinate) and u (per input) under `prefix` (such as
  /// "initial."); `which` picks the keys ("q,qd" gives only q and qd).
  Units& state(const Model& model, const std::string& prefix = "", std::string_view which = "q,qd,qdd,u");
  /// Every entry of `other`, its keys prefixed with `prefix` (such as "optimum.").
  Units& merge(const Units& other, const std::string& prefix = "");

  /// Drops the entries whose key `keep(key)` rejects (keys a run did not write).
  template <typename Keep>
  Units& retain(Keep keep) {
    std::erase_if(entries_, [&](const auto& entry) { return !keep(entry.first); });
    return *this;
  }

  const std::vector<std::pair<std::string, Entry>>& entries() const { return entries_; }

  /// The object {"key": "unit" | ["unit", ...] | [["unit", ...], ...], ...}.
  template <typename Json>
  Json json() const {
    Json out = Json::object();
    for (const auto& [key, entry] : entries_) {
      if (const auto* s = std::get_if<std::string>(&entry)) {
        out[key] = *s;
      } else if (const auto* v = std::get_if<std::vector<std::string>>(&entry)) {
        out[key] = *v;
      } else {
        Json rows = Json::array();
        for (const auto& row : std::get<std::vector<std::vector<std::string>>>(entry)) rows.push_back(row);
        out[key] = rows;
      }
    }
    return out;
  }

 private:
  std::vector<std::pair<std::string, Entry>> entries_;
};

/// The list [{"name": ..., "unit": ...}, ...] of a model's quantities of
/// `kind` (the shape of `coordinates`, `inputs`, `parameters` and `outputs`
/// in every JSON output; describe adds fields to each object).
template <typename Json>
Json quantities_json(const Model& model, Quantity kind) {
  Json out = Json::array();
  for (int i = 0; i < count_of(model, kind); ++i) {
    Json item = Json::object();
    item["name"] = name_of(model, kind, i);
    item["unit"] = unit_of(model, kind, i);
    out.push_back(item);
  }
  return out;
}

}  // namespace biodyn
