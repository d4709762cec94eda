// Option parsing and the other pieces the commands share (cli.hpp).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>

#include "biodyn/input/number.hpp"
#include "biodyn/input/suggest.hpp"
#include "biodyn/load_model.hpp"
#include "biodyn/registry.hpp"
#include "cli.hpp"
#include "help.hpp"

namespace biodyn::cli {

double parse_number(const std::string& text, const std::string& what) { return input::parse_number(text, what); }

std::vector<std::pair<std::string, double>> parse_assignments(
    const std::string& text, const std::string& flag, const std::function<double(const std::string& name)>& bare_scale) {
  std::vector<std::pair<std::string, double>> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw Error(flag + ": expected NAME=VALUE, got " + quote(item));
    const std::string name = item.substr(0, eq);
    for (const auto& [n, v] : out)
      if (n == name) throw Error(flag + ": " + quote(name) + " is given twice");
    const std::string value = item.substr(eq + 1);
    const input::NumberResult r = input::evaluate_number(value);
    if (r.problem) throw Error(input::number_message(value, flag + " " + name, *r.problem));
    out.emplace_back(name, r.value * (bare_scale && !r.unit ? bare_scale(name) : 1.0));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}


Options parse_options(int argc, char** argv, int first, const CommandHelp& command) {
  Options o;
  std::vector<std::string> valued, known;
  for (const OptionHelp& option : command.options) {
    if (option.value) valued.emplace_back(option.name);
    known.emplace_back(option.name);
  }
  for (int i = first; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") {
      o.json = true;
    } else if (a == "--degrees") {
      o.degrees = true;
    } else if (a == "--help" || a == "-h") {
      o.help = true;
    } else if (a.rfind("--", 0) == 0) {
      std::string key = a, value;
      const size_t eq = a.find('=');
      if (eq != std::string::npos) {
        key = a.substr(0, eq);
        value = a.substr(eq + 1);
      }
      if (std::find(valued.begin(), valued.end(), key) == valued.end())
        throw UsageError("unknown option " + quote(key) + " of biodyn " + command.name + input::hint(key, known));
      if (eq == std::string::npos) {
        if (i + 1 >= argc) throw UsageError(key + " needs a value");
        value = argv[++i];
      }
      if (o.values.count(key)) throw UsageError(key + " is given twice");
      o.values[key] = value;
    } else {
      o.positional.push_back(a);
    }
  }
  return o;
}

ordered_json matrix_json(const Eigen::MatrixXd& m) {
  ordered_json rows = ordered_json::array();
  for (int i = 0; i < m.rows(); ++i) {
    ordered_json row = ordered_json::array();
    for (int j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

ordered_json vector_json(const Eigen::VectorXd& v) {
  ordered_json out = ordered_json::array();
  for (int i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}



Model configured_model(const Options& o) {
  if (o.positional.empty()) throw UsageError("no model given (biodyn models lists them)");
  if (o.positional.size() > 1) throw UsageError("unexpected argument " + quote(o.positional[1]));
  Model model(find_model(o.positional[0]));
  // Several presets apply in order: --preset recumbent,seed_compatible.
  if (auto it = o.values.find("--preset"); it != o.values.end()) model = model.with_presets(it->second);
  if (o.values.count("--param")) model = model.with_parameters(parameter_values(model, o));
  return model;
}

std::vector<std::pair<std::string, double>> parameter_values(const Model& model, const Options& o) {
  const auto it = o.values.find("--param");
  if (it == o.values.end()) return {};
  // --degrees: parameters in rad (seat angle xi, ankle limits) given without a unit are in degrees.
  return parse_assignments(it->second, "--param", [&](const std::string& name) {
    const bool angle = std::string_view(model.info().parameters[model.parameter_index(name)].unit) == "rad";
    return o.degrees && angle ? M_PI / 180.0 : 1.0;
  });
}


InitialState read_initial_state(const Model& model, const Options& o) {
  const ModelInfo& info = model.info();
  const int ni = model.num_independent();
  InitialState s{Eigen::VectorXd(ni), Eigen::VectorXd::Zero(ni), Eigen::VectorXd::Zero(model.num_inputs())};
  for (int k = 0; k < ni; ++k) s.q[k] = info.coordinates[info.independent_index[k]].guess;
  // --degrees: angles (and angular rates) given without a unit are in degrees.
  const auto bare_scale = [&](const std::string& name) {
    const int k = model.independent_position(name);
    const bool angle = std::string_view(info.coordinates[info.independent_index[k]].unit) == "rad";
    return o.degrees && angle ? M_PI / 180.0 : 1.0;
  };
  for (const char* flag : {"--q", "--qd"}) {
    auto it = o.values.find(flag);
    if (it == o.values.end()) continue;
    for (const auto& [name, value] : parse_assignments(it->second, flag, bare_scale))
      (std::string_view(flag) == "--q" ? s.q : s.qd)[model.independent_position(name)] = value;
  }
  if (auto it = o.values.find("--u"); it != o.values.end())
    for (const auto& [name, value] : parse_assignments(it->second, "--u")) s.u[model.input_index(name)] = value;
  return s;
}

void assemble_initial(const Model& model, Data& data, const InitialState& s) {
  assemble_state(model, data, {s.q.data(), static_cast<size_t>(s.q.size())}, {s.qd.data(), static_cast<size_t>(s.qd.size())});
  data.u = s.u;
}

double parse_option_number(const Options& o, const std::string& key, double fallback) {
  auto it = o.values.find(key);
  return it == o.values.end() ? fallback : parse_number(it->second, key);
}

}  // namespace biodyn::cli
