#include "biodyn/model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "biodyn/error.hpp"
#include "biodyn/input/suggest.hpp"

namespace biodyn {
namespace {

// The position of `name` among the items; an unknown name is answered with
// the closest valid ones.
template <typename Item, typename Name>
int index_of(std::string_view name, const Item* items, int count, Name get_name, const char* kind,
             const char* model) {
  std::vector<std::string> known;
  for (int i = 0; i < count; ++i) {
    if (name == get_name(items[i])) return i;
    known.emplace_back(get_name(items[i]));
  }
  throw Error(std::string("unknown ") + kind + " " + quote(name) + " of model " + model + input::hint(name, known));
}

}  // namespace

Model::Model(const ModelInfo& info) : info_(&info), parameters_(info.num_parameters) {
  for (int i = 0; i < info.num_parameters; ++i) parameters_[i] = info.parameters[i].default_value;
}

Model Model::with_parameters(const std::vector<std::pair<std::string, double>>& values) const {
  Model copy = *this;
  for (const auto& [name, value] : values) {
    const int i = parameter_index(name);
    if (!std::isfinite(value))
      throw Error(std::string(info_->name) + ": parameter '" + name + "' must be a finite number");
    copy.parameters_[i] = value;
  }
  copy.check_parameters();
  return copy;
}

Model Model::with_parameter(std::string_view name, double value) const {
  return with_parameters({{std::string(name), value}});
}

void Model::check_parameters() const {
  const int n = info_->num_parameter_checks;
  if (n == 0) return;
  std::vector<double> values(n);
  info_->parameter_check_values(args(nullptr), values.data());
  for (int k = 0; k < n; ++k) {
    if (values[k] > 0) continue;
    const std::string changed = changed_parameters();
    char value[64];
    std::snprintf(value, sizeof value, "%.6g", values[k]);
    throw Error(std::string(info_->name) + ": invalid parameters" + (changed.empty() ? "" : " (" + changed + ")") +
                ": " + info_->parameter_checks[k].doc + " (check value " + value + ", expected > 0)");
  }
}

std::string Model::changed_parameters() const {
  std::string s;
  char buf[64];
  for (int i = 0; i < info_->num_parameters; ++i) {
    const ParameterInfo& p = info_->parameters[i];
    if (parameters_[i] == p.default_value) continue;
    const bool angle = std::string_view(p.unit) == "rad";
    std::snprintf(buf, sizeof buf, "%.6g", angle ? parameters_[i] * 180.0 / M_PI : parameters_[i]);
    if (!s.empty()) s += ", ";
    s.append(p.name).append(" = ").append(buf);
    if (angle) s += " deg";
    else if (p.unit[0]) s.append(" ").append(p.unit);
  }
  return s;
}

Model Model::with_preset(std::string_view preset) const { return with_presets(std::vector<std::string>{std::string(preset)}); }

Model Model::with_presets(const std::vector<std::string>& presets) const {
  Model copy = *this;
  for (const std::string& preset : presets) {
    const int k = index_of(
        preset, info_->presets, info_->num_presets, [](const PresetInfo& p) { return p.name; }, "preset", info_->name);
    const PresetInfo& p = info_->presets[k];
    for (int i = 0; i < p.num_values; ++i) copy.parameters_[p.values[i].parameter] = p.values[i].value;
  }
  copy.check_parameters();
  return copy;
}

Model Model::with_presets(std::string_view list) const {
  std::vector<std::string> presets;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = list.find(',', start);
    presets.emplace_back(list.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return with_presets(presets);
}

KernelArgs Model::args(std::span<const double> q, std::span<const double> qd, std::span<const double> qdd,
                       std::span<const double> u) const {
  auto check = [&](std::span<const double> values, int expected, const char* what) {
    if (!values.empty() && values.size() != static_cast<size_t>(expected))
      throw Error(std::string(info_->name) + ": kernel argument " + what + " has " + std::to_string(values.size()) +
                  " values, expected " + std::to_string(expected));
    return values.empty() ? nullptr : values.data();
  };
  return {check(q, info_->num_coordinates, "q"), check(qd, info_->num_coordinates, "qd"),
          check(qdd, info_->num_coordinates, "qdd"), check(u, info_->num_inputs, "u"), parameters_.data()};
}

void throw_data_mismatch(const Model& model, const Data& data) {
  std::string made_for = "no model";
  if (data.model_info) made_for = std::string("'").append(data.model_info->name).append("'");
  throw Error("a Data made for model " + made_for + " was given with model '" + model.name() + "'" +
              (data.model_info && std::string_view(data.model_info->name) == model.name()
                   ? " (another build of it: make a Data for each Model)"
                   : " (make a Data for each Model: Data data(model))"));
}

int Model::coordinate_index(std::string_view name) const {
  return index_of(
      name, info_->coordinates, info_->num_coordinates, [](const CoordinateInfo& c) { return c.name; },
      "coordinate", info_->name);
}

int Model::independent_position(std::string_view name) const {
  std::vector<std::string> known;
  for (int k = 0; k < info_->num_independent; ++k) {
    const char* n = info_->coordinates[info_->independent_index[k]].name;
    if (name == n) return k;
    known.emplace_back(n);
  }
  coordinate_index(name);  // an unknown name: says so, with the closest names
  throw Error(std::string(info_->name) + ": " + quote(name) + " is not an independent coordinate" +
              input::hint(name, known));
}

int Model::parameter_index(std::string_view name) const {
  return index_of(
      name, info_->parameters, info_->num_parameters, [](const ParameterInfo& p) { return p.name; }, "parameter",
      info_->name);
}

int Model::input_index(std::string_view name) const {
  return index_of(
      name, info_->inputs, info_->num_inputs, [](const NamedInfo& p) { return p.name; }, "input", info_->name);
}

int Model::output_index(std::string_view name) const {
  return index_of(
      name, info_->outputs, info_->num_outputs, [](const NamedInfo& p) { return p.name; }, "output", info_->name);
}

// The factorisations are sized here, in the initialiser list: assigning a
// default-constructed one later copies its unset status (UBSan reports it).
Data::Data(const Model& model)
    : model_info(&model.info()),
      dependent_lu(model.num_dependent()),
      reduced_llt(model.num_independent()),
      augmented_lu(model.info().reduced_mass_matrix ? 0 : model.num_coordinates() + model.num_dependent()) {
  const int nq = model.num_coordinates(), ni = model.num_independent(), nd = model.num_dependent();
  const int nu = model.num_inputs(), ns = model.num_segments();
  q.resize(nq);
  for (int i = 0; i < nq; ++i) q[i] = model.info().coordinates[i].guess;
  qd = Eigen::VectorXd::Zero(nq);
  qdd = Eigen::VectorXd::Zero(nq);
  u = Eigen::VectorXd::Zero(nu);
  mass_matrix.resize(nq, nq);
  forcing.resize(nq);
  input_matrix.resize(nq, nu);
  constraints.resize(nd);
  constraint_jacobian.resize(nd, nq);
  constraint_bias.resize(nd);
  velocity_map.resize(nd, ni);
  acceleration_bias.resize(nd);
  reduced_mass_matrix.resize(ni, ni);
  reduced_forcing.resize(ni);
  reduced_input_matrix.resize(ni, nu);
  g_matrix.resize(ni, nu);
  drift.resize(ni);
  qdd_independent.resize(ni);
  energy.resize(2 * ns + 3);
  outputs.resize(model.num_outputs());
  branch.resize(model.info().num_branch_conditions);
  passive_forces.resize(nq);
  const int nm = model.info().num_muscles;
  for (Eigen::VectorXd* v : {&excitation, &activation, &muscle_length, &muscle_velocity, &fiber_length,
                             &fiber_velocity, &tendon_force, &muscle_power})
    *v = Eigen::VectorXd::Zero(nm);
  muscle_parameters = Eigen::VectorXd::Zero(kNumMuscleParameters * nm);
  dependent_jacobian.resize(nd, nd);
  newton_step.resize(nd);
  rhs.resize(ni);
  q_saved.resize(nq);
  reduced_dynamics.resize(nd * ni + 2 * nd + ni * ni + ni + ni * nu + 1);
  if (!model.info().reduced_mass_matrix) augmented.resize(nq + nd, nq + nd);
  augmented_rhs.resize(nq + nd);
  augmented_solution.resize(nq + nd);
  dependent_rhs.resize(nd);
  lambda.resize(nd);
}

}  // namespace biodyn
