// biodyn sweep: a study or simulation at every point of a parameter grid or
// list, on all cores, resumable, shardable (docs/sweeps.md).
//
// Each point runs as a child process of this executable (`biodyn study ...
// --json` or `biodyn simulate ... --json`), so a crash or a failed assembly at
// one point is recorded for that point and the sweep goes on. A finished
// point's result is written atomically to DIR/points/NNNN.json; a restarted
// sweep skips the points found there, so a killed sweep loses none and
// redoes none. The table (DIR/table.csv) is built from those files, in grid
// order, so it does not depend on the order in which points finished.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

#include "biodyn/load_model.hpp"
#include "biodyn/io.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/input/suggest.hpp"
#include "biodyn/input/yaml.hpp"
#include "biodyn/units.hpp"
#include "cli.hpp"
#include "biodyn/analysis/study.hpp"

namespace biodyn::cli {
namespace {

namespace fs = std::filesystem;

// Shortest text that reads back as the same double (0.7, not 0.69999...).
std::string number_text(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

double round15(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", x);
  const double rounded = std::strtod(buf, nullptr);
  return std::isfinite(rounded) ? rounded : x;  // near the largest double, rounding up overflows
}

// What a sweep file says, checked, with every point expanded.
struct Sweep {
  std::string file, name;
  std::string kind;    // "study" or "simulate"
  std::string target;  // the study or model name
  std::vector<std::string> fixed_args;           // options common to all points (--preset, --model)
  std::vector<std::string> fixed_keys;           // fixed: NAME: VALUE, the same kinds of names as keys
  std::vector<double> fixed_values;
  std::vector<std::string> keys;                 // the varied quantities, in file order
  std::vector<std::vector<double>> points;       // values per point, in grid order
  std::vector<std::string> columns;              // summary fields in the table (empty: all numeric scalars)
};

// How a value of a sweep file becomes the value a point runs with: a value
// written without pi or deg is multiplied by `bare` (pi/180 for an angle in
// a file with degrees: true); a study option goes through
// study_option_value (degrees, deg and pi accepted for angle options).
struct ValueScale {
  double bare = 1.0;
  const biodyn::studies::Study* study = nullptr;
  std::string option;
};

class SweepFile {
 public:
  explicit SweepFile(const std::string& path) : doc_(input::Document::load(path, "sweep file")) {}

  const input::Document& doc() const { return doc_; }

  [[noreturn]] void fail(const YAML::Node& node, const std::string& message) const { doc_.fail(node, message); }

  double number(const YAML::Node& node, const std::string& what, const ValueScale& scale = {}) const {
    const input::NumberResult r = doc_.evaluate(node, what);
    if (scale.study) {
      try {
        return biodyn::studies::study_option_value(*scale.study, scale.option, r.value, r.unit);
      } catch (const Error& e) {
        fail(node, e.what());
      }
    }
    return r.unit ? r.value : r.value * scale.bare;
  }

  std::string text(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar() || node.Scalar().empty()) fail(node, what + ": expected a name");
    return node.Scalar();
  }

  // [v1, v2, ...] or {from: A, to: B, step: S} or {from: A, to: B, count: K}.
  // Computed values are rounded to 15 significant digits, so that 0.55 +
  // 0.025 is the 0.575 the user means, not 0.5750000000000001.
  std::vector<double> values(const YAML::Node& node, const std::string& key, const ValueScale& scale) const {
    std::vector<double> out;
    if (node.IsSequence()) {
      for (const auto& v : node) out.push_back(number(v, "grid " + quote(key), scale));
    } else if (node.IsMap()) {
      doc_.check_keys(node, "grid " + quote(key), {"from", "to", "step", "count"});
      if (!node["from"] || !node["to"] || (!node["step"] == !node["count"]))
        fail(node, "grid " + quote(key) + ": expected {from: A, to: B, step: S} or {from: A, to: B, count: K}");
      const double from = number(node["from"], key + ".from", scale), to = number(node["to"], key + ".to", scale);
      if (node["step"]) {
        const double step = number(node["step"], key + ".step", scale);
        if (!(step > 0)) fail(node["step"], "grid " + quote(key) + ": step must be positive");
        if (to < from) fail(node["to"], "grid " + quote(key) + ": to < from");
        // from + k step, not a running sum: no drift; the end point is kept within 1e-9 steps.
        // (to - from) overflows for a grid over the whole double range.
        const double steps = std::isfinite(to - from) ? (to - from) / step : to / step - from / step;
        if (!(steps <= 1000000)) fail(node, "grid " + quote(key) + ": over a million values");
        const long n = static_cast<long>(std::floor(steps + 1e-9));
        for (long k = 0; k <= n; ++k) out.push_back(round15(from + static_cast<double>(k) * step));
      } else {
        const double count = number(node["count"], key + ".count");
        if (!(count >= 1) || count != std::floor(count) || count > 1e6)
          fail(node["count"], "grid " + quote(key) + ": count must be a whole number >= 1");
        const int n = static_cast<int>(count);
        // from + (to - from) f, or from (1 - f) + to f when to - from overflows.
        const auto at = [&](int k) {
          const double f = static_cast<double>(k) / (n - 1);
          return std::isfinite(to - from) ? from + (to - from) * k / (n - 1) : from * (1 - f) + to * f;
        };
        for (int k = 0; k < n; ++k) out.push_back(n == 1 ? from : round15(at(k)));
      }
    } else {
      fail(node, "grid " + quote(key) + ": expected a list of values or {from, to, step}");
    }
    if (out.empty()) fail(node, "grid " + quote(key) + " has no values");
    return out;
  }

 private:
  input::Document doc_;
};

// A varied or fixed quantity: a model parameter NAME, a study option
// set.KEY, or (simulations) q.NAME, qd.NAME, u.NAME, until.NAME (a
// terminal event), t_end. Checked against
// the model; returns the command-line flag it goes to and the name there.
std::pair<std::string, std::string> classify(const SweepFile& f, const YAML::Node& key_node, const Sweep& s,
                                             const Model& model) {
  const std::string key = key_node.Scalar();
  const size_t dot = key.find('.');
  const std::string head = dot == std::string::npos ? "" : key.substr(0, dot);
  const std::string name = dot == std::string::npos ? key : key.substr(dot + 1);
  // The model's lookups throw naming the valid names; add the location.
  const auto check = [&](auto lookup) {
    try {
      lookup();
    } catch (const Error& e) {
      f.fail(key_node, e.what());
    }
  };
  if (head == "set") {
    if (s.kind != "study") f.fail(key_node, quote(key) + ": study options (set.KEY) need 'study:'");
    return {"--set", name};
  }
  if (head == "q" || head == "qd") {
    if (s.kind != "simulate") f.fail(key_node, quote(key) + ": initial states need 'simulate:'");
    check([&] { model.independent_position(name); });
    return {"--" + head, name};
  }
  if (head == "u") {
    if (s.kind != "simulate") f.fail(key_node, quote(key) + ": inputs need 'simulate:'");
    check([&] { model.input_index(name); });
    return {"--u", name};
  }
  if (head == "until") {
    if (s.kind != "simulate") f.fail(key_node, quote(key) + ": events need 'simulate:'");
    check([&] {
      for (int i = 0; i < model.num_coordinates(); ++i)
        if (name == model.info().coordinates[i].name) return;
      model.output_index(name);  // throws, listing the outputs
    });
    return {"--until", name};
  }
  if (key == "t_end") {
    if (s.kind != "simulate") f.fail(key_node, "'t_end' needs 'simulate:'");
    return {"--t-end", ""};
  }
  if (!head.empty())
    f.fail(key_node, quote(key) + ": unknown prefix " + quote(head + ".") +
                         input::hint(head, {"set", "q", "qd", "u", "until"}) + " (expected a parameter of " +
                         model.name() + ", set.KEY, q.NAME, qd.NAME, u.NAME, until.NAME or t_end)");
  check([&] { model.parameter_index(name); });
  return {"--param", name};
}

// The unit of a varied or fixed quantity (SI; a rate has its coordinate's
// unit here); "" for a study option, whose unit its study's summary gives.
std::string key_unit(const Model& model, const std::string& flag, const std::string& name) {
  if (flag == "--param") return parameter_unit(model, model.parameter_index(name));
  if (flag == "--q" || flag == "--qd") return coordinate_unit(model, model.coordinate_index(name));
  if (flag == "--u") return input_unit(model, model.input_index(name));
  if (flag == "--t-end") return "s";
  if (flag == "--until") {
    for (int i = 0; i < model.num_coordinates(); ++i)
      if (name == model.info().coordinates[i].name) return coordinate_unit(model, i);
    return output_unit(model, model.output_index(name));
  }
  return "";
}

// What a value written without pi or deg is multiplied by: pi/180 for an
// angle (or angular rate) in a file with degrees: true (inputs excepted:
// their units are torques), so that every value is SI once read, and one
// written as "90 deg" is not converted twice.
ValueScale bare_scale(const Sweep& s, bool degrees, const Model& model, const std::pair<std::string, std::string>& where) {
  if (where.first == "--set") return {1.0, &biodyn::studies::find_study(s.target), where.second};
  ValueScale scale;
  if (degrees && where.first != "--u" && key_unit(model, where.first, where.second) == "rad") scale.bare = M_PI / 180.0;
  return scale;
}

struct Plan {
  Sweep sweep;
  // Per key and per fixed key: the flag and the name there.
  std::vector<std::pair<std::string, std::string>> where, fixed_where;
};

// The model the points run on.
std::string sweep_model(const Sweep& s) {
  std::string name = s.kind == "simulate" ? s.target : biodyn::studies::find_study(s.target).model;
  for (size_t i = 0; i + 1 < s.fixed_args.size(); ++i)
    if (s.fixed_args[i] == "--model") name = s.fixed_args[i + 1];
  return name;
}

// The command line of point i: the fixed options, then the fixed and the
// point's values grouped by flag (--param a=1,b=2).
std::vector<std::string> point_args(const Plan& plan, const std::vector<double>& values) {
  const Sweep& s = plan.sweep;
  std::vector<std::string> args = {s.kind, s.target};
  args.insert(args.end(), s.fixed_args.begin(), s.fixed_args.end());
  std::map<std::string, std::string> grouped;  // flag -> "a=1,b=2"
  const auto add = [&](const std::pair<std::string, std::string>& where, double value) {
    std::string& list = grouped[where.first];
    if (where.second.empty()) list = number_text(value);
    else list += (list.empty() ? "" : ",") + where.second + "=" + number_text(value);
  };
  for (size_t k = 0; k < plan.fixed_where.size(); ++k) add(plan.fixed_where[k], s.fixed_values[k]);
  for (size_t k = 0; k < plan.where.size(); ++k) add(plan.where[k], values[k]);
  for (const auto& [flag, list] : grouped) args.insert(args.end(), {flag, list});
  return args;
}

// The most points a sweep may have unless --max-points raises it.
constexpr size_t kDefaultMaxPoints = 100000;

Plan read_sweep(const std::string& path, size_t max_points) {
  SweepFile f(path);
  const YAML::Node& root = f.doc().root();
  if (!root.IsMap()) f.fail(root, "expected a mapping with study: or simulate:, and grid: or points:");
  f.doc().check_keys(root, "the sweep file",
             {"name", "study", "simulate", "model", "preset", "degrees", "fixed", "grid", "points", "columns"});
  Plan plan;
  Sweep& s = plan.sweep;
  s.file = path;
  s.name = root["name"] ? f.text(root["name"], "name") : fs::path(path).stem().string();
  // The name is a folder under results/sweeps/: a plain name, never a path.
  if (const std::string why = outside_folder_problem(s.name, true); !why.empty())
    f.fail(root["name"] ? root["name"] : root, "name '" + s.name + "' " + why);
  if (root["study"] && root["simulate"]) f.fail(root["simulate"], "give either study: or simulate:, not both");
  if (!root["study"] && !root["simulate"]) f.fail(root, "no study: or simulate: (what runs at each point)");
  std::string model_name;
  if (root["study"]) {
    s.kind = "study";
    const YAML::Node n = root["study"];
    s.target = f.text(n, "study");
    try {
      model_name = biodyn::studies::find_study(s.target).model;
    } catch (const Error& e) {
      f.fail(n, e.what());
    }
    if (root["model"]) {
      model_name = model_near(f.text(root["model"], "model"), path);
      s.fixed_args.insert(s.fixed_args.end(), {"--model", model_name});
    }
  } else {
    s.kind = "simulate";
    s.target = model_name = model_near(f.text(root["simulate"], "simulate"), path);
    if (root["model"]) f.fail(root["model"], "'model:' is for studies; simulate: names the model");
  }
  const YAML::Node model_node = root["model"] ? root["model"] : root[s.kind];
  Model model = [&] {
    try {
      return Model(find_model(model_name));
    } catch (const Error& e) {
      f.fail(model_node, e.what());
    }
  }();
  if (root["preset"]) {
    const std::string preset = f.text(root["preset"], "preset");
    try {
      Options o;
      o.positional = {model_name};
      o.values["--preset"] = preset;
      model = configured_model(o);
    } catch (const Error& e) {
      f.fail(root["preset"], e.what());
    }
    s.fixed_args.insert(s.fixed_args.end(), {"--preset", preset});
  }
  // degrees: true scales the values as they are read (bare_scale); the
  // points run with SI values.
  const bool degrees = root["degrees"] && f.doc().boolean(root["degrees"], "degrees");

  // Fixed values: the same grammar as the grid's keys, one value each.
  if (root["fixed"]) {
    const YAML::Node n = root["fixed"];
    if (!n.IsMap()) f.fail(n, "fixed: expected a mapping NAME: VALUE");
    for (const auto& kv : n) {
      const std::string key = kv.first.Scalar();
      if (std::find(s.fixed_keys.begin(), s.fixed_keys.end(), key) != s.fixed_keys.end())
        f.fail(kv.first, quote(key) + " is given twice");
      plan.fixed_where.push_back(classify(f, kv.first, s, model));
      s.fixed_values.push_back(f.number(kv.second, "fixed " + quote(key), bare_scale(s, degrees, model, plan.fixed_where.back())));
      s.fixed_keys.push_back(key);
    }
  }

  if (root["grid"] && root["points"]) f.fail(root["points"], "give either grid: or points:, not both");
  auto add_key = [&](const YAML::Node& key_node) {
    const std::string key = key_node.Scalar();
    if (std::find(s.fixed_keys.begin(), s.fixed_keys.end(), key) != s.fixed_keys.end())
      f.fail(key_node, quote(key) + " is both fixed and varied");
    if (std::find(s.keys.begin(), s.keys.end(), key) != s.keys.end()) f.fail(key_node, quote(key) + " is given twice");
    plan.where.push_back(classify(f, key_node, s, model));
    s.keys.push_back(key);
  };
  if (root["grid"]) {
    const YAML::Node grid = root["grid"];
    if (!grid.IsMap() || grid.size() == 0) f.fail(grid, "grid: expected a mapping NAME: [values] (the grid is empty)");
    std::vector<std::vector<double>> axes;
    for (const auto& kv : grid) {
      add_key(kv.first);
      axes.push_back(f.values(kv.second, kv.first.Scalar(), bare_scale(s, degrees, model, plan.where.back())));
    }
    // Cartesian product, the first key varying slowest (nested loops in file order).
    size_t total = 1;
    for (const auto& a : axes) {
      if (total > max_points / a.size())
        f.fail(grid, "the grid has over " + std::to_string(max_points) +
                         " points (the limit; --max-points N raises it)");
      total *= a.size();
    }
    for (size_t i = 0; i < total; ++i) {
      std::vector<double> p(axes.size());
      size_t rest = i;
      for (size_t k = axes.size(); k-- > 0;) {
        p[k] = axes[k][rest % axes[k].size()];
        rest /= axes[k].size();
      }
      s.points.push_back(p);
    }
  } else if (root["points"]) {
    const YAML::Node list = root["points"];
    if (!list.IsSequence() || list.size() == 0) f.fail(list, "points: expected a non-empty list of {NAME: VALUE, ...}");
    if (list.size() > max_points)
      f.fail(list, "points: " + std::to_string(list.size()) + " points, over the limit of " +
                       std::to_string(max_points) + " (--max-points N raises it)");
    if (!list[0].IsMap()) f.fail(list[0], "points: each point is a mapping {NAME: VALUE, ...}");
    for (const auto& kv : list[0]) add_key(kv.first);
    for (const auto& p : list) {
      if (!p.IsMap()) f.fail(p, "points: each point is a mapping {NAME: VALUE, ...}");
      std::vector<double> values(s.keys.size());
      std::vector<bool> seen(s.keys.size(), false);
      for (const auto& kv : p) {
        const auto it = std::find(s.keys.begin(), s.keys.end(), kv.first.Scalar());
        if (it == s.keys.end())
          f.fail(kv.first, quote(kv.first.Scalar()) + " is not in the first point (every point sets the same names)");
        const size_t k = static_cast<size_t>(it - s.keys.begin());
        if (seen[k]) f.fail(kv.first, quote(kv.first.Scalar()) + " is given twice");
        seen[k] = true;
        values[k] = f.number(kv.second, quote(kv.first.Scalar()), bare_scale(s, degrees, model, plan.where[k]));
      }
      for (size_t k = 0; k < seen.size(); ++k)
        if (!seen[k]) f.fail(p, "this point does not set " + quote(s.keys[k]) + " (every point sets the same names)");
      s.points.push_back(values);
    }
  } else {
    f.fail(root, "no grid: or points: (the parameter values to run)");
  }

  if (root["columns"]) {
    const YAML::Node n = root["columns"];
    if (!n.IsSequence() || n.size() == 0) f.fail(n, "columns: expected a non-empty list of summary fields");
    for (const auto& c : n) s.columns.push_back(f.text(c, "columns"));
  }
  return plan;
}

// The identity of a sweep: what must match for saved points to be reused.
ordered_json identity(const Sweep& s) {
  ordered_json points = ordered_json::array();
  for (const auto& p : s.points) points.push_back(p);
  ordered_json fixed = ordered_json::object();
  for (size_t k = 0; k < s.fixed_keys.size(); ++k) fixed[s.fixed_keys[k]] = s.fixed_values[k];
  return {{"name", s.name}, {"run", s.kind},   {"target", s.target}, {"options", s.fixed_args},
          {"fixed", fixed},  {"keys", s.keys}, {"points", points}};
}

std::string point_file(const std::string& dir, size_t i, const char* ext) {
  char name[32];
  std::snprintf(name, sizeof name, "%04zu%s", i + 1, ext);
  return (fs::path(dir) / "points" / name).string();
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// DIR/sweep.json, checked to have the shape this file writes (identity()).
ordered_json read_meta(const std::string& path) {
  const auto refuse = [&](const std::string& why) -> ordered_json {
    throw Error(path + " is not a sweep.json written by biodyn sweep (" + why + "); remove the folder or give another");
  };
  ordered_json meta;
  try {
    meta = ordered_json::parse(read_text(path));
  } catch (const ordered_json::parse_error&) {
    return refuse("not JSON");
  }
  if (!meta.is_object() || !meta.contains("identity") || !meta["identity"].is_object()) return refuse("no identity");
  const ordered_json& id = meta["identity"];
  const auto all = [](const ordered_json& a, auto test) {
    return a.is_array() && std::all_of(a.begin(), a.end(), test);
  };
  const auto is_string = [](const ordered_json& v) { return v.is_string(); };
  if (!id.contains("keys") || !all(id["keys"], is_string)) return refuse("no list of keys");
  const size_t n = id["keys"].size();
  if (!id.contains("points") || !all(id["points"], [&](const ordered_json& p) {
        return p.is_array() && p.size() == n && std::all_of(p.begin(), p.end(), [](const auto& v) { return v.is_number(); });
      }))
    return refuse("no list of points");
  if (!meta.contains("columns") || !all(meta["columns"], is_string)) return refuse("no list of columns");
  return meta;
}

// The saved result of point i, or null when it has not finished (or the file
// belongs to another sweep).
ordered_json load_point(const std::string& dir, size_t i, const std::vector<double>& values) {
  const std::string path = point_file(dir, i, ".json");
  if (!fs::exists(path)) return nullptr;
  try {
    ordered_json j = ordered_json::parse(read_text(path));
    if (j.at("values").get<std::vector<double>>() != values) return nullptr;
    // The shape table() reads; anything else is not a point file of ours.
    const ordered_json& status = j.at("status");
    if (!status.is_string() || (status != "ok" && status != "failed")) return nullptr;
    if (status == "ok" && !j.at("summary").is_object()) return nullptr;
    if (status == "failed" && !j.value("error", ordered_json("")).is_string()) return nullptr;
    return j;
  } catch (const std::exception&) {
    return nullptr;  // not ours or unreadable: run the point again
  }
}

const ordered_json* field(const ordered_json& summary, const std::string& path) {
  const ordered_json* at = &summary;
  size_t start = 0;
  while (start <= path.size()) {
    const size_t dot = path.find('.', start);
    const std::string part = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (at->is_object()) {
      auto it = at->find(part);
      if (it == at->end()) return nullptr;
      at = &*it;
    } else if (at->is_array()) {
      size_t k = 0;
      const auto [ptr, ec] = std::from_chars(part.data(), part.data() + part.size(), k);
      if (ec != std::errc() || ptr != part.data() + part.size() || k >= at->size()) return nullptr;
      at = &(*at)[k];
    } else {
      return nullptr;
    }
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return at;
}

std::string csv_cell(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string cell(const ordered_json* v) {
  if (!v || v->is_null()) return "";
  if (v->is_number_float()) return number_text(v->get<double>());
  if (v->is_number()) return v->dump();
  if (v->is_boolean()) return v->get<bool>() ? "true" : "false";
  if (v->is_string()) return csv_cell(v->get<std::string>());
  return csv_cell(v->dump());
}

// "a.b.0" -> {"a", "b", "0"}.
std::vector<std::string> dotted_parts(const std::string& path) {
  std::vector<std::string> parts;
  for (size_t start = 0;;) {
    const size_t dot = path.find('.', start);
    parts.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) return parts;
    start = dot + 1;
  }
}

// The unit of a summary field (a dotted path as in columns:) from the
// summary's `units` object (docs/outputs.md): the path itself, the path
// with its array indices left out (an element of a list of units), a `*`
// for a name, or the `unit` of the object the field is in; "?" when the
// summary does not say.
std::string field_unit(const ordered_json& summary, const std::string& path) {
  const std::vector<std::string> parts = dotted_parts(path);
  size_t index = 0;
  const auto is_index = [&](const std::string& p) {
    const auto [end, ec] = std::from_chars(p.data(), p.data() + p.size(), index);
    return ec == std::errc() && end == p.data() + p.size() && !p.empty();
  };
  if (summary.contains("units") && summary["units"].is_object()) {
    for (const auto& [key, unit] : summary["units"].items()) {
      // key's parts against the path's parts, indices of the path skipped
      const std::vector<std::string> kp = dotted_parts(key);
      size_t k = 0;
      std::vector<size_t> indices;
      bool match = true;
      for (const auto& part : parts) {
        if (k < kp.size() && (kp[k] == part || kp[k] == "*")) ++k;
        else if (is_index(part)) indices.push_back(index);
        else match = false;
      }
      if (!match || k != kp.size()) continue;
      const ordered_json* u = &unit;
      for (size_t i : indices)
        if (u->is_array() && i < u->size()) u = &(*u)[i];
      if (u->is_string()) return u->get<std::string>();
    }
  }
  if (parts.size() > 1) {
    const std::string parent = path.substr(0, path.rfind('.'));
    if (const ordered_json* p = field(summary, parent); p && p->is_object() && p->contains("unit") &&
                                                        (*p)["unit"].is_string())
      return (*p)["unit"].get<std::string>();
  }
  return "?";
}

// The units of the varied keys (SI), stored in sweep.json for --merge. A
// study option (set.KEY) has the unit of the study's options.KEY (from a
// point's summary): "" here.
std::vector<std::string> key_units(const Plan& plan) {
  const Sweep& s = plan.sweep;
  const Model model(find_model(sweep_model(s)));
  std::vector<std::string> units;
  for (const auto& [flag, name] : plan.where) {
    const std::string unit = key_unit(model, flag, name);
    units.push_back(flag == "--qd" ? time_derivative_unit(unit, 1) : unit);
  }
  return units;
}

// The table: point, the varied values, status, the chosen fields, error.
// Default fields: the numeric and boolean top-level fields of the first
// successful point in grid order (so every run of the same sweep, sharded
// or not, picks the same ones). Header cells of numbers are "name [unit]"
// (docs/outputs.md): the varied values in SI (`key_units`), the fields in
// the units their summaries give; text and boolean columns have bare names.
std::string table(const ordered_json& id, const ordered_json& meta_units, const std::vector<std::string>& chosen,
                  const std::vector<ordered_json>& results) {
  const ordered_json* first = nullptr;
  for (const auto& r : results)
    if (!r.is_null() && r["status"] == "ok") {
      first = &r["summary"];
      break;
    }
  std::vector<std::string> columns = chosen;
  if (columns.empty() && first)
    for (const auto& [k, v] : first->items())
      if (v.is_number() || v.is_boolean()) columns.push_back(k);
  const size_t nk = id["keys"].size();
  std::string out = header_cell("point", "1");
  for (size_t k = 0; k < nk; ++k) {
    const std::string key = id["keys"][k].get<std::string>();
    std::string unit = "?";
    if (meta_units.is_object() && meta_units.contains("units") && meta_units["units"].size() == nk &&
        meta_units["units"][k].is_string())
      unit = meta_units["units"][k].get<std::string>();
    if (unit.empty()) unit = first ? field_unit(*first, "options." + key.substr(key.find('.') + 1)) : "?";
    out += "," + csv_cell(header_cell(key, unit));
  }
  out += ",status";
  for (const auto& c : columns) {
    const ordered_json* v = first ? field(*first, c) : nullptr;
    const bool number = v && v->is_number();
    out += "," + csv_cell(number ? header_cell(c, v->is_number_integer() ? "1" : field_unit(*first, c)) : c);
  }
  out += ",error\n";
  for (size_t i = 0; i < results.size(); ++i) {
    const ordered_json& r = results[i];
    if (r.is_null()) continue;  // another shard's point
    out += std::to_string(i + 1);
    for (size_t k = 0; k < nk; ++k) out.append(",").append(number_text(r["values"][k].get<double>()));
    const bool ok = r["status"] == "ok";
    out += "," + r["status"].get<std::string>();
    for (const auto& c : columns) out.append(",").append(ok ? cell(field(r["summary"], c)) : "");
    out += "," + (ok ? "" : csv_cell(r.value("error", ""))) + "\n";
  }
  return out;
}

// A running point: its standard output (the summary) in a temporary file,
// and its record, points/NNNN.log (when not empty) and points/NNNN.json
// (last), one output set. Nothing of it is shared with another point.
struct Running {
  size_t point;
  std::unique_ptr<OutputSet> record;
  std::unique_ptr<TemporaryFile> out;
  std::string log_path;  // the temporary of NNNN.log
};

// Starts `biodyn ARGS... --json` for a point with stdout and stderr in its
// files. The point dies with the sweep (killed or interrupted: start_process),
// so a restarted sweep never races an orphan writing the same files.
pid_t start_point(const std::string& self, const std::vector<std::string>& args, const Running& r) {
  std::vector<std::string> argv = {self};
  argv.insert(argv.end(), args.begin(), args.end());
  const int out = open(r.out->path().c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int err = open(r.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const auto close_both = [&] {
    if (out >= 0) close(out);
    if (err >= 0) close(err);
  };
  if (out < 0 || err < 0) {
    const std::string why = std::strerror(errno);
    close_both();
    throw Error((out < 0 ? r.out->path() : r.log_path) + ": cannot write the file: " + why);
  }
  try {
    const pid_t pid = start_process(argv, -1, out, err);
    close_both();
    return pid;
  } catch (...) {
    close_both();
    throw;
  }
}

// Holds a sweep folder for one shard of a sweep: a second sweep of the same
// shard, or a sweep split into another number of shards, is refused with
// the folder and the holder's process id (shards I/N of one N may share a
// folder, as on a cluster file system, for they run disjoint points). The
// flock locks go with the process, so a killed sweep holds none.
// What a sweep or point killed by SIGKILL left of the points about to run
// (their temporaries in points/ and points/NNNN/). Only this shard runs
// them, and it holds the folder, so no live process writes these files.
void remove_stale_temporaries(const std::string& dir, const std::vector<size_t>& todo) {
  std::vector<bool> mine;
  for (size_t i : todo) {
    if (mine.size() <= i) mine.resize(i + 1, false);
    mine[i] = true;
  }
  const auto stale = [](const std::string& name) { return name.find(".tmp") != std::string::npos; };
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(dir) / "points", ec)) {
    const std::string name = entry.path().filename().string();
    size_t number = 0;
    const auto [end, err] = std::from_chars(name.data(), name.data() + name.size(), number);
    if (err != std::errc() || number == 0 || number > mine.size() || !mine[number - 1]) continue;
    std::error_code ignored;
    if (*end == '.' && stale(name)) {
      fs::remove(entry.path(), ignored);
    } else if (end == name.data() + name.size() && entry.is_directory(ignored)) {
      for (const auto& inner : fs::directory_iterator(entry.path(), ignored))
        if (stale(inner.path().filename().string())) fs::remove(inner.path(), ignored);
    }
  }
}

class FolderLock {
 public:
  FolderLock(const std::string& dir, int shard, int shards) : dir_(dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw Error(dir + ": cannot create the sweep folder: " + ec.message());
    const std::string count = ".lock.shards_" + std::to_string(shards);
    const int count_fd = open_lock(count);
    while (flock(count_fd, LOCK_SH) != 0 && errno == EINTR) {
    }
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind(".lock.shards_", 0) != 0 || name == count) continue;
      const int other = open(entry.path().c_str(), O_RDONLY | O_CLOEXEC);
      if (other < 0) continue;
      const bool busy = flock(other, LOCK_EX | LOCK_NB) != 0;
      close(other);
      if (busy) refuse(holder(name), name == ".lock.shards_1" ? "" : "split into " + name.substr(13) + " shards");
    }
    const int shard_fd =
        open_lock(".lock.shard_" + std::to_string(shard) + "_of_" + std::to_string(shards));
    if (flock(shard_fd, LOCK_EX | LOCK_NB) != 0)
      refuse(holder(".lock.shard_" + std::to_string(shard) + "_of_" + std::to_string(shards)),
             shards == 1 ? "" : "of shard " + std::to_string(shard) + "/" + std::to_string(shards));
    for (const int fd : fds_) {
      const std::string pid = std::to_string(getpid()) + "\n";
      if (ftruncate(fd, 0) != 0 || pwrite(fd, pid.data(), pid.size(), 0) < 0) {
      }  // the holder's id is for the message only
    }
  }
  ~FolderLock() {
    for (const int fd : fds_) close(fd);
  }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int open_lock(const std::string& name) {
    const std::string path = (fs::path(dir_) / name).string();
    const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw Error(path + ": cannot create the lock file: " + std::strerror(errno));
    fds_.push_back(fd);
    return fd;
  }
  std::string holder(const std::string& name) const {
    std::string pid = read_text((fs::path(dir_) / name).string());
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == '\r')) pid.pop_back();
    return pid.find_first_not_of("0123456789") == std::string::npos && !pid.empty() ? "process " + pid
                                                                                     : "another process";
  }
  [[noreturn]] void refuse(const std::string& who, const std::string& what) {
    for (const int fd : fds_) close(fd);
    fds_.clear();
    throw Error(dir_ + " is in use by another sweep" + (what.empty() ? "" : " " + what) + " (" + who +
                "); wait for it to finish or give another --out");
  }
  std::string dir_;
  std::vector<int> fds_;
};

std::string last_line(const std::string& text) {
  std::string t = text;
  while (!t.empty() && (t.back() == '\n' || t.back() == '\r')) t.pop_back();
  const size_t nl = t.rfind('\n');
  return nl == std::string::npos ? t : t.substr(nl + 1);
}

// The result record of a finished child.
ordered_json finish_point(const Sweep& s, const Running& r, int status) {
  ordered_json j;
  j["point"] = r.point + 1;
  j["values"] = s.points[r.point];
  const std::string log = read_text(r.log_path);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    try {
      j["status"] = "ok";
      j["summary"] = ordered_json::parse(read_text(r.out->path()));
    } catch (const std::exception& e) {
      j["status"] = "failed";
      j["error"] = std::string("the point's output is not JSON: ") + e.what();
    }
  } else {
    j["status"] = "failed";
    if (WIFSIGNALED(status))
      j["error"] = std::string("killed by signal ") + std::to_string(WTERMSIG(status)) + " (" +
                   strsignal(WTERMSIG(status)) + ")" + (log.empty() ? "" : ": " + last_line(log));
    else
      j["error"] = log.empty() ? "exit status " + std::to_string(WEXITSTATUS(status)) : last_line(log);
  }
  return j;
}

class Progress {
 public:
  Progress(std::string name, size_t total, size_t done)
      : name_(std::move(name)), total_(total), done_(done), tty_(isatty(2)), start_(clock::now()) {}

  void update(size_t done, size_t failed, size_t running, const std::string& finished) {
    done_ = done;
    const double elapsed = std::chrono::duration<double>(clock::now() - start_).count();
    if (!tty_) {
      std::fprintf(stderr, "sweep %s: %zu/%zu done, %zu failed: %s\n", name_.c_str(), done, total_, failed,
                   finished.c_str());
      return;
    }
    constexpr int width = 30;
    const int filled = total_ ? static_cast<int>(width * done / total_) : width;
    const size_t ran = done - resumed_;
    const double eta = ran ? elapsed / static_cast<double>(ran) * static_cast<double>(total_ - done) : 0;
    std::fprintf(stderr, "\r%s [%s%s] %zu/%zu, %zu failed, %zu running, %.0f s, eta %.0f s\033[K", name_.c_str(),
                 std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), done, total_, failed,
                 running, elapsed, eta);
    if (done == total_) std::fputc('\n', stderr);
  }
  void resumed(size_t n) { resumed_ = n; }

 private:
  using clock = std::chrono::steady_clock;
  std::string name_;
  size_t total_, done_, resumed_ = 0;
  bool tty_;
  clock::time_point start_;
};

std::pair<int, int> parse_shard(const std::string& text) {
  const size_t slash = text.find('/');
  int i = 0, n = 0;
  const auto ok = [](const std::string& t, int& v) {
    const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    return ec == std::errc() && p == t.data() + t.size() && !t.empty();
  };
  if (slash == std::string::npos || !ok(text.substr(0, slash), i) || !ok(text.substr(slash + 1), n) || n < 1 ||
      i < 1 || i > n)
    throw UsageError("--shard: expected I/N with 1 <= I <= N, got " + quote(text));
  return {i, n};
}

std::string self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("cannot find the biodyn executable (/proc/self/exe): " + ec.message());
  return p.string();
}

int merge(const Options& o) {
  std::vector<std::string> dirs = {o.values.at("--merge")};
  dirs.insert(dirs.end(), o.positional.begin(), o.positional.end());
  ordered_json id, units;
  std::vector<std::string> columns;
  std::vector<ordered_json> results;
  for (const auto& dir : dirs) {
    const std::string path = (fs::path(dir) / "sweep.json").string();
    if (!fs::exists(path)) throw Error(dir + ": not a sweep folder (no sweep.json)");
    const ordered_json meta = read_meta(path);
    if (id.is_null()) {
      id = meta["identity"];
      columns = meta["columns"].get<std::vector<std::string>>();
      units = meta.value("key_units", ordered_json());
      results.assign(id["points"].size(), nullptr);
    } else if (meta["identity"] != id) {
      throw Error(dir + ": holds another sweep than " + dirs[0] + " (different file, points or options)");
    }
    for (size_t i = 0; i < results.size(); ++i)
      if (results[i].is_null()) results[i] = load_point(dir, i, id["points"][i].get<std::vector<double>>());
  }
  size_t missing = 0, first_missing = 0;
  for (size_t i = results.size(); i-- > 0;)
    if (results[i].is_null()) ++missing, first_missing = i;
  if (missing)
    throw Error("merge: " + std::to_string(missing) + " of " + std::to_string(results.size()) +
                " points have no result in these folders (first: point " + std::to_string(first_missing + 1) +
                "); run the missing shards first");
  const std::string text = table(id, units, columns, results);
  if (auto it = o.values.find("--out"); it != o.values.end()) {
    write_file_atomic(it->second, text);
    std::fprintf(stderr, "merged %zu points from %zu folders into %s\n", results.size(), dirs.size(),
                 it->second.c_str());
  } else {
    std::cout << text;
  }
  return 0;
}

}  // namespace

// With the default point limit of `biodyn sweep` (the fuzz target of the reader).
void check_sweep_file(const std::string& path) { (void)read_sweep(path, kDefaultMaxPoints); }

int command_sweep(const Options& o) {
  if (o.values.count("--merge")) {
    for (const char* k : {"--jobs", "--shard"})
      if (o.values.count(k)) throw UsageError(std::string(k) + " does not go with --merge");
    return merge(o);
  }
  if (o.positional.empty()) throw UsageError("no sweep file given (docs/sweeps.md describes them)");
  if (o.positional.size() > 1) throw UsageError("unexpected argument " + quote(o.positional[1]));
  if (o.json || o.degrees) throw UsageError("--json and --degrees are not sweep options (degrees: goes in the file)");
  size_t max_points = kDefaultMaxPoints;
  if (auto it = o.values.find("--max-points"); it != o.values.end()) {
    const double n = parse_number(it->second, "--max-points");
    if (!(n >= 1) || n != std::floor(n) || n > 1e12) throw UsageError("--max-points: expected a whole number >= 1");
    max_points = static_cast<size_t>(n);
  }
  const Plan plan = read_sweep(o.positional[0], max_points);
  const Sweep& s = plan.sweep;
  const std::string dir = o.values.count("--out") ? o.values.at("--out") : "results/sweeps/" + s.name;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (auto it = o.values.find("--jobs"); it != o.values.end()) {
    const double j = parse_number(it->second, "--jobs");
    if (!(j >= 1) || j != std::floor(j) || j > 1024) throw UsageError("--jobs: expected a whole number >= 1");
    jobs = static_cast<int>(j);
  }
  auto [shard, shards] = o.values.count("--shard") ? parse_shard(o.values.at("--shard")) : std::pair{1, 1};

  // The folder is this sweep's while it runs, and it remembers its sweep:
  // refuse to mix results of another one.
  const FolderLock lock(dir, shard, shards);
  const ordered_json id = identity(s);
  const std::string meta_path = (fs::path(dir) / "sweep.json").string();
  if (fs::exists(meta_path)) {
    ordered_json meta;
    try {
      meta = ordered_json::parse(read_text(meta_path));
    } catch (const std::exception&) {
    }
    if (!meta.is_object() || !meta.contains("identity") || meta["identity"] != id)
      throw Error(dir + " holds the results of another sweep (its file, points or options differ from " + s.file +
                  "); give another --out or remove the folder");
  }
  const ordered_json key_units_json = {{"units", key_units(plan)}};
  ordered_json meta = {{"file", s.file}, {"identity", id}, {"columns", s.columns}, {"key_units", key_units_json}};
  write_file_atomic(meta_path, meta.dump(2) + "\n");
  fs::create_directories(fs::path(dir) / "points");

  std::vector<ordered_json> results(s.points.size());
  std::vector<size_t> todo;
  size_t mine = 0, done = 0, failed = 0;
  for (size_t i = 0; i < s.points.size(); ++i) {
    if (static_cast<int>(i % static_cast<size_t>(shards)) != shard - 1) continue;
    ++mine;
    results[i] = load_point(dir, i, s.points[i]);
    if (results[i].is_null()) {
      todo.push_back(i);
    } else {
      ++done;
      if (results[i]["status"] != "ok") ++failed;
    }
  }
  remove_stale_temporaries(dir, todo);
  if (done)
    std::fprintf(stderr, "sweep %s: %zu of %zu points already done in %s, %zu to run\n", s.name.c_str(), done, mine,
                 dir.c_str(), todo.size());
  Progress progress(s.name, mine, done);
  progress.resumed(done);

  const std::string self = self_executable();
  std::map<pid_t, Running> running;
  size_t next = 0;
  while (next < todo.size() || !running.empty()) {
    while (next < todo.size() && static_cast<int>(running.size()) < jobs) {
      const size_t i = todo[next++];
      Running r{i, std::make_unique<OutputSet>(), std::make_unique<TemporaryFile>(point_file(dir, i, ".out")), ""};
      r.log_path = r.record->add(point_file(dir, i, ".log"));
      std::vector<std::string> args = point_args(plan, s.points[i]);
      const std::string out_dir = point_file(dir, i, "");
      args.insert(args.end(), {"--out", s.kind == "study" ? out_dir : out_dir + "/simulate.csv", "--json"});
      const pid_t pid = start_point(self, args, r);
      running.emplace(pid, std::move(r));
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw Error(std::string("waiting for a point: ") + std::strerror(errno));
    }
    forget_process(pid);
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const Running r = std::move(it->second);
    running.erase(it);
    ordered_json result = finish_point(s, r, status);
    std::error_code ignored;
    if (fs::file_size(r.log_path, ignored) == 0) fs::remove(r.log_path, ignored);  // an empty log is not kept
    write_file_atomic(r.record->add_summary(point_file(dir, r.point, ".json")), result.dump(2) + "\n");
    r.record->commit();
    ++done;
    const bool ok = result["status"] == "ok";
    if (!ok) ++failed;
    std::string label = "point " + std::to_string(r.point + 1);
    for (size_t k = 0; k < s.keys.size(); ++k) label += " " + s.keys[k] + "=" + number_text(s.points[r.point][k]);
    label += ok ? ": ok" : ": failed: " + result.value("error", "");
    results[r.point] = std::move(result);
    progress.update(done, failed, running.size(), label);
  }

  const std::string table_path =
      (fs::path(dir) / (shards == 1 ? std::string("table.csv")
                                    : "table_shard_" + std::to_string(shard) + "_of_" + std::to_string(shards) +
                                          ".csv"))
          .string();
  write_file_atomic(table_path, table(id, key_units_json, s.columns, results));
  std::printf("sweep %s: %zu points, %zu failed; wrote %s\n", s.name.c_str(), mine, failed, table_path.c_str());
  // A sweep whose every point failed is misconfigured rather than a result.
  if (mine > 0 && failed == mine) {
    const auto first = std::find_if(results.begin(), results.end(), [](const auto& r) { return !r.is_null(); });
    std::string error = first->value("error", std::string());
    if (error.rfind("biodyn: error: ", 0) == 0) error.erase(0, 15);  // the point's own one-line message
    throw Error("every point of the sweep failed; the first: " + error + " (logs in " + dir + "/points/)");
  }
  return 0;
}

}  // namespace biodyn::cli
