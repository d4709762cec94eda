// Option parsing and the other pieces the commands share (cli.hpp).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>

#include "biodyn/load_model.hpp"
#include "biodyn/registry.hpp"
#include "cli.hpp"

namespace biodyn::cli {

double parse_number(const std::string& text, const std::string& what) {
  double value = 0.0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || text.empty() || !std::isfinite(value))
    throw Error(what + ": " + quote(text) + " is not a finite number");
  return value;
}

std::vector<std::pair<std::string, double>> parse_assignments(const std::string& text, const std::string& flag) {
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
    out.emplace_back(name, parse_number(item.substr(eq + 1), flag + " " + name));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}


Options parse_options(int argc, char** argv, int first, const std::vector<std::string>& valued) {
  Options o;
  for (int i = first; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") {
      o.json = true;
    } else if (a == "--degrees") {
      o.degrees = true;
    } else if (a.rfind("--", 0) == 0) {
      std::string key = a, value;
      const size_t eq = a.find('=');
      if (eq != std::string::npos) {
        key = a.substr(0, eq);
        value = a.substr(eq + 1);
      }
      if (std::find(valued.begin(), valued.end(), key) == valued.end())
        throw UsageError("unknown option " + quote(key));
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


std::string model_near(const std::string& name, const std::string& file) {
  const std::filesystem::path path(name);
  if (!is_model_file(name) || path.is_absolute()) return name;
  return (std::filesystem::path(file).parent_path() / path).lexically_normal().string();
}

Model configured_model(const Options& o) {
  if (o.positional.empty()) throw UsageError("no model given (biodyn models lists them)");
  if (o.positional.size() > 1) throw UsageError("unexpected argument " + quote(o.positional[1]));
  Model model(find_model(o.positional[0]));
  // Several presets apply in order: --preset recumbent,seed_compatible.
  if (auto it = o.values.find("--preset"); it != o.values.end()) model = model.with_presets(std::string_view(it->second));
  if (auto it = o.values.find("--param"); it != o.values.end()) {
    auto values = parse_assignments(it->second, "--param");
    // --degrees: parameters in rad (seat angle xi, ankle limits) are given in degrees.
    for (auto& [name, value] : values)
      if (o.degrees && std::string_view(model.info().parameters[model.parameter_index(name)].unit) == "rad")
        value *= M_PI / 180.0;
    model = model.with_parameters(values);
  }
  return model;
}


InitialState read_initial_state(const Model& model, const Options& o) {
  const ModelInfo& info = model.info();
  const int ni = model.num_independent();
  InitialState s{Eigen::VectorXd(ni), Eigen::VectorXd::Zero(ni), Eigen::VectorXd::Zero(model.num_inputs())};
  for (int k = 0; k < ni; ++k) s.q[k] = info.coordinates[info.independent_index[k]].guess;
  for (const char* flag : {"--q", "--qd"}) {
    auto it = o.values.find(flag);
    if (it == o.values.end()) continue;
    for (const auto& [name, value] : parse_assignments(it->second, flag)) {
      const int k = model.independent_position(name);
      const bool angle = std::string_view(info.coordinates[info.independent_index[k]].unit) == "rad";
      (std::string_view(flag) == "--q" ? s.q : s.qd)[k] = value * (o.degrees && angle ? M_PI / 180.0 : 1.0);
    }
  }
  if (auto it = o.values.find("--u"); it != o.values.end())
    for (const auto& [name, value] : parse_assignments(it->second, "--u")) s.u[model.input_index(name)] = value;
  return s;
}

void assemble_initial(const Model& model, Data& data, const InitialState& s) {
  try {
    assemble(model, data, s.q.data());
  } catch (const Error& e) {
    const std::string changed = model.changed_parameters();
    throw Error(std::string(e.what()) + (changed.empty() ? "" : " (parameters changed: " + changed + ")"));
  }
  for (int k = 0; k < model.num_independent(); ++k) data.qd[model.info().independent_index[k]] = s.qd[k];
  solve_velocities(model, data);
  data.u = s.u;
}

double parse_option_number(const Options& o, const std::string& key, double fallback) {
  auto it = o.values.find(key);
  return it == o.values.end() ? fallback : parse_number(it->second, key);
}

}  // namespace biodyn::cli
