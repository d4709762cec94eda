// Finite in, finite out: the checks that stop a computation whose result is
// not finite (naming the quantity, the state and the time), and the last
// guard before a JSON document is written (nlohmann::json writes a NaN or an
// infinity as null). The JSON check is a template on the JSON type, so the
// runtime needs no JSON library.
#pragma once

#include <cmath>
#include <string>

#include "biodyn/error.hpp"
#include "biodyn/model.hpp"

namespace biodyn {

/// "not a number", "+infinite" or "-infinite": a non-finite value in a
/// message, in words, so that the message itself (in a table's error cell,
/// say) carries no nan or inf.
inline std::string non_finite_text(double v) {
  return std::isnan(v) ? "not a number" : v > 0 ? "+infinite" : "-infinite";
}

/// "q1 = 1.2, ...; rates q1' = 0.3, ...; inputs u1 = 2, ...": the whole state, for messages.
std::string describe_state(const Model& model, const Data& data);

/// Throws Error when an input, coordinate, rate or acceleration in `data`
/// (after forward_dynamics or solve_accelerations) is not finite, naming the
/// first such quantity, the state and, when `t` is finite, the time (s).
/// forward_dynamics calls it; the simulator calls it with the time.
void check_finite_dynamics(const Model& model, const Data& data, double t = NAN);

/// The same for the energies and the outputs (compute_energy and
/// compute_outputs call them).
void check_finite_energy(const Model& model, const Data& data, double t = NAN);
void check_finite_outputs(const Model& model, const Data& data, double t = NAN);

/// Throws Error naming `what` (a file or a command), the key path and the
/// value when a number in `j` is not finite.
template <typename Json>
void check_finite_json(const Json& j, const std::string& what, const std::string& path = "") {
  if (j.is_number_float()) {
    const double v = j.template get<double>();
    if (std::isfinite(v)) return;
    throw Error(what + ": refusing to write a non-finite value (" + non_finite_text(v) + ") as '" +
                (path.empty() ? "." : path) + "'");
  }
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      check_finite_json(it.value(), what, path.empty() ? it.key() : path + "." + it.key());
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i) check_finite_json(j[i], what, path + "[" + std::to_string(i) + "]");
  }
}

}  // namespace biodyn
