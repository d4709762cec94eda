#include "biodyn/problem_file.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "biodyn/constraint_forces.hpp"
#include "biodyn/error.hpp"
#include "biodyn/input/number.hpp"
#include "biodyn/input/suggest.hpp"
#include "biodyn/input/yaml.hpp"
#include "biodyn/units.hpp"

namespace biodyn {
namespace {

std::map<std::string, OptimalControlProblem::UserTerm>& user_terms() {
  static std::map<std::string, OptimalControlProblem::UserTerm> terms;
  return terms;
}

class Reader {
 public:
  explicit Reader(const std::string& path) : doc_(input::Document::load(path, "problem file")) {}

  const YAML::Node& root() const { return doc_.root(); }

  [[noreturn]] void fail(const YAML::Node& node, const std::string& message) const { doc_.fail(node, message); }

  std::string text(const YAML::Node& n, const std::string& what) const { return doc_.scalar(n, what); }

  // A number as every input writes it (biodyn/input/number.hpp: 90 deg, 2 pi, ...).
  double number(const YAML::Node& n, const std::string& what) const { return doc_.number(n, what); }

  // A number >= 0 (weights).
  double weight(const YAML::Node& n, const std::string& what) const {
    const double v = number(n, what);
    if (!(v >= 0)) fail(n, what + " must be >= 0, got " + quote(n.Scalar()));
    return v;
  }

  // A whole number in [lower, upper].
  int integer(const YAML::Node& n, const std::string& what, int lower, int upper) const {
    const std::string s = text(n, what);
    const input::NumberResult r = input::evaluate_number(s);
    const double v = r.value;
    if (r.problem || !(v >= lower && v <= upper) || v != std::floor(v))
      fail(n, what + " must be a whole number from " + std::to_string(lower) + " to " + std::to_string(upper) +
                  ", got " + quote(s));
    return static_cast<int>(v);
  }

  // [lower, upper], either may be null (unbounded).
  Bounds bounds(const YAML::Node& n, const std::string& what) const {
    if (!n.IsSequence() || n.size() != 2) fail(n, what + ": expected [lower, upper] (null for none)");
    Bounds b;
    if (!n[0].IsNull()) b.lower = number(n[0], what + " lower bound");
    if (!n[1].IsNull()) b.upper = number(n[1], what + " upper bound");
    if (b.lower > b.upper)
      fail(n, what + ": the lower bound " + std::to_string(b.lower) + " is above the upper bound " +
                  std::to_string(b.upper));
    return b;
  }

  void keys(const YAML::Node& map, const std::string& what, const std::set<std::string>& allowed) const {
    doc_.check_keys(map, what, allowed);
  }

  // "theta4" (coordinate), "theta4'" (rate), or an input name.
  PointVariable variable(const Model& model, const YAML::Node& n, bool inputs_allowed) const {
    const ModelInfo& info = model.info();
    std::string name = n.Scalar();
    const bool rate = !name.empty() && name.back() == '\'';
    if (rate) name.pop_back();
    for (int k = 0; k < info.num_coordinates; ++k)
      if (name == info.coordinates[k].name) {
        if (rate && !info.coordinates[k].independent)
          fail(n, quote(n.Scalar()) + " is the rate of a dependent coordinate; conditions and bounds apply to the "
                  "rates of independent coordinates");
        return {rate ? PointVariable::Kind::kRate : PointVariable::Kind::kCoordinate, k};
      }
    if (!rate && inputs_allowed)
      for (int k = 0; k < info.num_inputs; ++k)
        if (name == info.inputs[k].name) return {PointVariable::Kind::kInput, k};
    std::vector<std::string> names;
    for (int k = 0; k < info.num_coordinates; ++k) names.emplace_back(info.coordinates[k].name);
    if (inputs_allowed)
      for (int k = 0; k < info.num_inputs; ++k) names.emplace_back(info.inputs[k].name);
    fail(n, "unknown " + std::string(inputs_allowed ? "coordinate or input" : "coordinate") + " " + quote(n.Scalar()) +
                " of model " + info.name + input::hint(name, names) + " (rates as NAME')");
  }

  int output(const Model& model, const YAML::Node& n) const {
    const ModelInfo& info = model.info();
    std::vector<std::string> names;
    for (int k = 0; k < info.num_outputs; ++k) {
      if (n.Scalar() == info.outputs[k].name) return k;
      names.emplace_back(info.outputs[k].name);
    }
    // A constraint force (a CSV column, biodyn/constraint_forces.hpp) is bounded
    // through an output of the model file that reads it, whose kernels then
    // carry its exact derivatives.
    for (int r = 0; r < count_of(model, Quantity::kConstraintForce); ++r) {
      if (n.Scalar() != name_of(model, Quantity::kConstraintForce, r)) continue;
      const ConstraintInfo& c = constraint_of_row(info, r);
      const std::string read = c.coincide ? std::string(c.name) + (r == c.first_row ? ".x" : ".y") : c.name;
      fail(n, quote(n.Scalar()) + " is a constraint force of model " + info.name +
                  ", not an output; declare one in the model file (outputs: " + n.Scalar() + ": {expr: " + read +
                  ", unit: N}) to bound it or use it in an objective");
    }
    fail(n, "unknown output " + quote(n.Scalar()) + " of model " + info.name + input::hint(n.Scalar(), names));
  }

  bool boolean(const YAML::Node& n, const std::string& what) const { return doc_.boolean(n, what); }

  std::vector<double> numbers(const YAML::Node& n, const std::string& what) const {
    if (!n.IsSequence()) fail(n, what + " must be a list of numbers");
    std::vector<double> out;
    for (const auto& v : n) out.push_back(number(v, what));
    return out;
  }

  const std::string& path() const { return doc_.path(); }

 private:
  input::Document doc_;
};

}  // namespace

void register_user_term(const std::string& name, OptimalControlProblem::UserTerm term) {
  term.name = name;
  user_terms()[name] = std::move(term);
}

OptimalControlProblem::Guess read_guess_csv(const Model& model, const std::string& path) {
  const ModelInfo& info = model.info();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw FileError(path, 1, 1, std::string("cannot read the guess file: ") +
                                    (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
  std::ifstream in(path);
  if (!in) throw FileError(path, 1, 1, "cannot read the guess file");
  std::string line;
  if (!std::getline(in, line)) throw FileError(path, 1, 1, "the guess file is empty");
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) header.push_back(cell);
  }
  OptimalControlProblem::Guess g;
  int time_column = -1;
  std::vector<int> used;
  // A header cell is NAME or "NAME [UNIT]" (biodyn's own CSV files,
  // docs/outputs.md); a unit given must be the SI unit of that column.
  int column_start = 1;
  for (size_t c = 0; c < header.size(); ++c, column_start += static_cast<int>(header[c - 1].size()) + 1) {
    std::string h = header[c], unit;
    if (const size_t open = h.rfind(" ["); open != std::string::npos && h.back() == ']') {
      unit = h.substr(open + 2, h.size() - open - 3);
      h.resize(open);
    }
    const auto expect = [&](const std::string& si) {
      if (!unit.empty() && unit != si)
        throw FileError(path, 1, column_start, "column '" + header[c] + "': expected the unit " + si + ", got " + unit);
    };
    if (h == "t" || h == "time" || h == "phase") {
      expect(h == "phase" ? "1" : "s");
      time_column = static_cast<int>(c);
      g.phase = h == "phase";
      continue;
    }
    for (int k = 0; k < info.num_coordinates; ++k) {
      if (h == info.coordinates[k].name) {
        expect(coordinate_unit(model, k));
        g.columns.push_back({PointVariable::Kind::kCoordinate, k}), used.push_back(c);
      }
      if (h == std::string(info.coordinates[k].name) + "_d" && info.coordinates[k].independent) {
        expect(rate_unit(model, k));
        g.columns.push_back({PointVariable::Kind::kRate, k}), used.push_back(c);
      }
    }
    for (int k = 0; k < info.num_inputs; ++k)
      if (h == info.inputs[k].name) {
        expect(input_unit(model, k));
        g.columns.push_back({PointVariable::Kind::kInput, k}), used.push_back(c);
      }
  }
  if (time_column < 0) throw FileError(path, 1, 1, "the guess file has no column 't' (s) or 'phase'");
  if (g.columns.empty())
    throw FileError(path, 1, 1, "no column of the guess file names a coordinate (NAME), an independent rate "
                       "(NAME_d) or an input of model " + std::string(info.name));
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    std::vector<double> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0' || !std::isfinite(v))
        throw FileError(path, line_number, 1, quote(cell) + " is not a finite number");
      cells.push_back(v);
    }
    if (cells.size() != header.size())
      throw FileError(path, line_number, 1, std::to_string(cells.size()) + " values, expected " + std::to_string(header.size()) + " (one per column)");
    if (!g.times.empty() && cells[time_column] <= g.times.back())
      throw FileError(path, line_number, 1, "times must increase");
    g.times.push_back(cells[time_column]);
    std::vector<double> row;
    for (int c : used) row.push_back(cells[c]);
    g.rows.push_back(std::move(row));
  }
  if (g.times.size() < 2) throw FileError(path, line_number, 1, "the guess file needs at least 2 rows");
  return g;
}

ProblemFile read_problem_file(const std::string& path,
                              const std::function<const ModelInfo&(std::string_view)>& find_model) {
  Reader r(path);
  const YAML::Node& root = r.root();
  if (!root.IsMap()) r.fail(root, "a problem file is a mapping (model:, duration:, ...)");
  r.keys(root, "the problem",
         {"model", "preset", "parameters", "duration", "mesh", "bounds", "initial", "final", "periodic", "path",
          "objective", "guess", "solver", "output", "description"});
  if (!root["model"]) r.fail(root, "no 'model' given");
  const YAML::Node model_node = root["model"];
  const ModelInfo* info = nullptr;
  const std::string model_name = r.text(model_node, "model");
  try {
    info = &find_model(model_name);
  } catch (const Error& e) {
    r.fail(model_node, e.what());
  }
  Model model(*info);
  if (const auto n = root["preset"]) {
    std::vector<YAML::Node> presets;
    if (n.IsSequence())
      for (const auto& p : n) presets.push_back(p);
    else
      presets.push_back(n);
    for (const auto& p : presets) {
      const std::string name = r.text(p, "preset");
      try {
        model = model.with_preset(name);
      } catch (const Error& e) {
        r.fail(p, e.what());
      }
    }
  }
  if (const auto n = root["parameters"]) {
    if (!n.IsMap()) r.fail(n, "parameters must be a mapping NAME: value");
    std::vector<std::pair<std::string, double>> values;
    for (const auto& kv : n) {
      try {
        model.parameter_index(kv.first.Scalar());
      } catch (const Error& e) {
        r.fail(kv.first, e.what());
      }
      values.emplace_back(kv.first.Scalar(), r.number(kv.second, "parameter " + kv.first.Scalar()));
    }
    try {
      model = model.with_parameters(values);
    } catch (const Error& e) {
      r.fail(n, e.what());
    }
  }

  OptimalControlProblem p;
  const int nq = info->num_coordinates, nu = info->num_inputs;
  if (const auto n = root["duration"]) {
    if (n.IsMap()) {
      r.keys(n, "duration", {"free", "guess", "lower", "upper"});
      p.free_duration = n["free"] ? r.boolean(n["free"], "free") : true;
      if (n["guess"]) p.duration = r.number(n["guess"], "duration guess");
      if (n["lower"]) p.duration_bounds.lower = r.number(n["lower"], "duration lower");
      if (n["upper"]) p.duration_bounds.upper = r.number(n["upper"], "duration upper");
      if (p.duration_bounds.lower > p.duration_bounds.upper)
        r.fail(n, "duration: the lower bound is above the upper bound");
      if (!(p.duration_bounds.lower > 0)) r.fail(n, "duration: the lower bound must be > 0 s");
      if (n["guess"] && !(p.duration >= p.duration_bounds.lower && p.duration <= p.duration_bounds.upper))
        r.fail(n["guess"], "duration: the guess " + quote(n["guess"].Scalar()) + " is outside [lower, upper]");
      if (!n["guess"]) p.duration = std::isfinite(p.duration_bounds.upper)
                                        ? 0.5 * (p.duration_bounds.lower + p.duration_bounds.upper)
                                        : 2 * p.duration_bounds.lower;
    } else {
      p.duration = r.number(n, "duration");
    }
    if (!(p.duration > 0)) r.fail(n, "duration must be > 0 s");
  } else {
    r.fail(root, "no 'duration' given (seconds, or {free: true, lower: .., upper: ..})");
  }
  if (const auto n = root["mesh"]) {
    r.keys(n, "mesh", {"intervals", "transcription"});
    if (n["intervals"]) p.intervals = r.integer(n["intervals"], "intervals", 2, 100000);
    if (n["transcription"]) {
      const std::string t = r.text(n["transcription"], "transcription");
      if (t == "trapezoidal") p.transcription = OptimalControlProblem::Transcription::kTrapezoidal;
      else if (t == "hermite-simpson") p.transcription = OptimalControlProblem::Transcription::kHermiteSimpson;
      else r.fail(n["transcription"], "transcription must be trapezoidal or hermite-simpson, got " + quote(t));
    }
  }
  if (const auto n = root["bounds"]) {
    if (!n.IsMap()) r.fail(n, "bounds must be a mapping NAME: [lower, upper]");
    for (const auto& kv : n) {
      const std::string name = kv.first.Scalar();
      if (name == "inputs") {
        const Bounds b = r.bounds(kv.second, "bounds of the inputs");
        p.input_bounds.assign(nu, b);
        continue;
      }
      const PointVariable v = r.variable(model, kv.first, true);
      const Bounds b = r.bounds(kv.second, "bounds of " + name);
      auto& list = v.kind == PointVariable::Kind::kInput ? p.input_bounds
                   : v.kind == PointVariable::Kind::kRate ? p.rate_bounds : p.coordinate_bounds;
      list.resize(v.kind == PointVariable::Kind::kInput ? nu : nq);
      list[v.index] = b;
    }
  }
  auto conditions = [&](const char* key, std::vector<OptimalControlProblem::Condition>& out) {
    const auto n = root[key];
    if (!n) return;
    if (!n.IsMap()) r.fail(n, std::string(key) + " must be a mapping NAME: value");
    for (const auto& kv : n) out.push_back({r.variable(model, kv.first, true), r.number(kv.second, kv.first.Scalar())});
  };
  conditions("initial", p.initial);
  conditions("final", p.final);
  if (const auto n = root["periodic"]) {
    if (!n.IsMap()) r.fail(n, "periodic must be a mapping NAME: offset (value at the end minus value at the start)");
    for (const auto& kv : n) {
      const OptimalControlProblem::Periodic c{r.variable(model, kv.first, true), r.number(kv.second, "offset")};
      // Fixed values at both ends must differ by the offset.
      double a = NAN, b = NAN;
      for (const auto& i : p.initial)
        if (i.variable.kind == c.variable.kind && i.variable.index == c.variable.index) a = i.value;
      for (const auto& f : p.final)
        if (f.variable.kind == c.variable.kind && f.variable.index == c.variable.index) b = f.value;
      if (std::isfinite(a) && std::isfinite(b) && std::abs(b - a - c.offset) > 1e-9 * std::max(1.0, std::abs(c.offset)))
        r.fail(kv.first, "periodic " + kv.first.Scalar() + " is infeasible: initial " + std::to_string(a) +
                             " and final " + std::to_string(b) + " differ by " + std::to_string(b - a) +
                             ", not by the offset " + std::to_string(c.offset));
      p.periodic.push_back(c);
    }
  }
  if (const auto n = root["path"]) {
    if (!n.IsMap()) r.fail(n, "path must be a mapping OUTPUT: [lower, upper]");
    for (const auto& kv : n) p.path.push_back({r.output(model, kv.first), r.bounds(kv.second, kv.first.Scalar())});
  }
  if (const auto n = root["objective"]) {
    r.keys(n, "objective", {"final_time", "effort", "tracking", "user", "activations"});
    if (n["final_time"]) p.final_time_weight = r.weight(n["final_time"], "final_time weight");
    if (const auto e = n["effort"]) {
      p.effort_weights = Eigen::VectorXd::Zero(nu);
      if (e.IsMap()) {
        for (const auto& kv : e) {
          const PointVariable v = r.variable(model, kv.first, true);
          if (v.kind != PointVariable::Kind::kInput) r.fail(kv.first, "effort weights are per input; " +
                                                                          quote(kv.first.Scalar()) + " is not one");
          p.effort_weights[v.index] = r.weight(kv.second, "effort weight");
        }
      } else {
        p.effort_weights.setConstant(r.weight(e, "effort weight"));
      }
    }
    // Effort on muscle activations: `activations: W` (sum of act^3) or
    // `activations: {weight: W, exponent: 2 or 3}`.
    if (const auto a = n["activations"]) {
      if (model.info().num_muscles == 0)
        r.fail(a, "an activation effort needs a model with muscles; " + quote(model.info().name) + " has none");
      if (a.IsMap()) {
        r.keys(a, "activations", {"weight", "exponent"});
        if (!a["weight"]) r.fail(a, "activations: no 'weight' given");
        p.activation_weight = r.weight(a["weight"], "activation weight");
        if (const auto e = a["exponent"]) {
          const std::string text = e.IsScalar() ? e.Scalar() : "";
          if (text != "2" && text != "3") r.fail(e, "activations: exponent must be 2 or 3, got " + quote(text));
          p.activation_exponent = text == "2" ? 2 : 3;
        }
      } else {
        p.activation_weight = r.weight(a, "activation weight");
      }
    }
    if (const auto t = n["tracking"]) {
      if (!t.IsSequence()) r.fail(t, "tracking must be a list of {output, weight, time or phase, values}");
      for (const auto& item : t) {
        r.keys(item, "tracking", {"output", "weight", "time", "phase", "values"});
        if (!item["output"]) r.fail(item, "tracking: no 'output' given");
        OptimalControlProblem::Tracking tr;
        tr.output = r.output(model, item["output"]);
        if (item["weight"]) tr.weight = r.weight(item["weight"], "tracking weight");
        if (!!item["time"] == !!item["phase"]) r.fail(item, "tracking: give either 'time' (s) or 'phase' (0..1)");
        tr.reference.phase = !!item["phase"];
        tr.reference.times = r.numbers(tr.reference.phase ? item["phase"] : item["time"], "tracking times");
        if (!item["values"]) r.fail(item, "tracking: no 'values' given");
        tr.reference.values = r.numbers(item["values"], "tracking values");
        if (tr.reference.values.size() != tr.reference.times.size() || tr.reference.times.size() < 2)
          r.fail(item["values"], "tracking: 'values' must have one entry per time, at least 2");
        for (size_t k = 1; k < tr.reference.times.size(); ++k)
          if (tr.reference.times[k] <= tr.reference.times[k - 1]) r.fail(item, "tracking: times must increase");
        if (tr.reference.phase && (tr.reference.times.front() < 0 || tr.reference.times.back() > 1))
          r.fail(item["phase"], "tracking: a phase runs from 0 to 1");
        if (p.free_duration && !tr.reference.phase)
          r.fail(item, "tracking over time needs a fixed duration; give the reference over 'phase' (0..1)");
        p.tracking.push_back(std::move(tr));
      }
    }
    if (const auto u = n["user"]) {
      if (!u.IsMap()) r.fail(u, "user must be a mapping NAME: weight");
      for (const auto& kv : u) {
        auto it = user_terms().find(kv.first.Scalar());
        if (it == user_terms().end())
          r.fail(kv.first, "unknown user objective term " + quote(kv.first.Scalar()) +
                               " (register it in C++ with biodyn::register_user_term)");
        auto term = it->second;
        term.weight = r.weight(kv.second, "user term weight");
        p.user_terms.push_back(std::move(term));
      }
    }
  }
  if (p.final_time_weight == 0 && p.effort_weights.size() == 0 && p.tracking.empty() && p.user_terms.empty() &&
      p.activation_weight == 0)
    r.fail(root["objective"] ? root["objective"] : root,
           "the objective has no term (final_time, effort, tracking, user, activations)");
  if (p.final_time_weight != 0 && !p.free_duration)
    r.fail(root["objective"]["final_time"], "a final-time term needs a free duration (duration: {free: true, ...})");

  ProblemFile out{path, model, {}, ""};
  if (const auto g = root["guess"]) {
    r.keys(g, "guess", {"file", "values"});
    if (g["file"]) {
      std::string file = r.text(g["file"], "guess file");
      if (!file.empty() && file[0] != '/') {
        const size_t slash = path.rfind('/');
        if (slash != std::string::npos) file = path.substr(0, slash + 1) + file;
      }
      p.guess = read_guess_csv(model, file);  // its errors point into the guess file
    }
    // Constant values, over the file's times or the whole duration.
    if (const auto v = g["values"]) {
      if (!v.IsMap()) r.fail(v, "guess values must be a mapping NAME: value");
      if (p.guess.times.empty()) {
        p.guess.phase = true;
        p.guess.times = {0, 1};
        p.guess.rows.assign(2, {});
      }
      for (const auto& kv : v) {
        const PointVariable var = r.variable(model, kv.first, true);
        for (const auto& c : p.guess.columns)
          if (c.kind == var.kind && c.index == var.index)
            r.fail(kv.first, "the guess file already gives " + quote(kv.first.Scalar()));
        const double value = r.number(kv.second, kv.first.Scalar());
        p.guess.columns.push_back(var);
        for (auto& row : p.guess.rows) row.push_back(value);
      }
    }
  }
  if (const auto s = root["solver"]) {
    r.keys(s, "solver", {"hessian", "tolerance", "max_iterations", "scaling", "print_level", "derivative_test", "mu_strategy"});
    // Each option as it is read, so that an invalid one is reported at its value.
    const auto option = [&](const char* key, const std::function<void(const YAML::Node&)>& read) {
      if (!s[key]) return;
      read(s[key]);
      try {
        validate_solver_options(p);
      } catch (const Error& e) {
        r.fail(s[key], e.what());
      }
    };
    option("mu_strategy", [&](const YAML::Node& n) { p.mu_strategy = r.text(n, "mu_strategy"); });
    option("print_level", [&](const YAML::Node& n) {
      p.print_level = r.integer(n, "print_level", 0, OptimalControlProblem::kMaxPrintLevel);
    });
    option("derivative_test", [&](const YAML::Node& n) { p.derivative_test = r.text(n, "derivative_test"); });
    option("hessian", [&](const YAML::Node& n) {
      const std::string h = r.text(n, "hessian");
      if (h != "exact" && h != "limited-memory") r.fail(n, "hessian must be exact or limited-memory, got " + quote(h));
      p.exact_hessian = h == "exact";
    });
    option("tolerance", [&](const YAML::Node& n) { p.tolerance = r.number(n, "tolerance"); });
    option("max_iterations", [&](const YAML::Node& n) {
      p.max_iterations = r.integer(n, "max_iterations", 0, OptimalControlProblem::kMaxIterations);
    });
    option("scaling", [&](const YAML::Node& n) { p.scaling = r.boolean(n, "scaling"); });
  }
  if (root["output"]) out.output = r.text(root["output"], "output");
  if (root["description"]) r.text(root["description"], "description");  // free text, but text
  try {
    validate(model, p);
  } catch (const Error& e) {
    r.fail(root, e.what());
  }
  out.problem = std::move(p);
  return out;
}

}  // namespace biodyn
