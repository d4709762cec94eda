// Input-schedule files for `biodyn simulate --inputs FILE` (format in
// docs/simulation.md): per input a constant, a table over time or a
// coordinate (steps, linear or cubic spline, optionally periodic), PD
// feedback on a coordinate, or a list of these, which add up.
#include "biodyn/schedule_file.hpp"

#include <cmath>
#include <set>

#include "biodyn/input/suggest.hpp"
#include "biodyn/input/yaml.hpp"

namespace biodyn {
namespace {

class ScheduleReader {
 public:
  ScheduleReader(std::string path, const Model& model)
      : doc_(input::Document::load(path, "input-schedule file")), model_(model) {}

  [[noreturn]] void fail(const YAML::Node& node, const std::string& message) const { doc_.fail(node, message); }

  // A value written without deg or pi is multiplied by `scale` (degrees: true).
  double number(const YAML::Node& node, const std::string& what, double scale = 1.0) const {
    return doc_.number(node, what, scale);
  }

  std::vector<double> numbers(const YAML::Node& node, const std::string& what, double scale = 1.0) const {
    if (!node.IsSequence() || node.size() == 0) fail(node, what + ": expected a list of numbers");
    std::vector<double> out;
    for (const auto& item : node) out.push_back(number(item, what, scale));
    return out;
  }

  void allow_keys(const YAML::Node& node, const std::set<std::string>& keys, const std::string& what) const {
    doc_.check_keys(node, what, keys);
  }

  YAML::Node required(const YAML::Node& node, const char* key, const std::string& what) const {
    return doc_.require(node, key, what);
  }

  int coordinate(const YAML::Node& node, const std::string& what) const {
    const ModelInfo& info = model_.info();
    const std::string name = doc_.scalar(node, what);
    std::vector<std::string> names;
    for (int i = 0; i < info.num_coordinates; ++i) {
      if (name == info.coordinates[i].name) return i;
      names.emplace_back(info.coordinates[i].name);
    }
    fail(node, what + ": " + model_.name() + " has no coordinate " + quote(name) + input::hint(name, names));
  }

  bool is_angle(int coordinate) const { return std::string_view(model_.info().coordinates[coordinate].unit) == "rad"; }

  // One term of an input: a constant, a table or PD feedback.
  void term(const YAML::Node& node, int input, const std::string& what) {
    if (node.IsScalar()) {
      channels_.push_back({input, InputChannel::Variable::kTime, -1, InputChannel::Shape::kPiecewiseConstant, 0.0,
                           {0.0}, {number(node, what)}});
      return;
    }
    if (!node.IsMap()) fail(node, what + ": expected a number, a table (table: ...) or PD feedback (pd: COORDINATE)");
    if (node["pd"]) {
      allow_keys(node, {"pd", "kp", "kd", "target"}, what);
      const int c = coordinate(node["pd"], what + ": pd");
      const double scale = degrees_ && is_angle(c) ? M_PI / 180.0 : 1.0;
      feedback_.push_back({input, c, number(required(node, "kp", what), what + ": kp"),
                           node["kd"] ? number(node["kd"], what + ": kd") : 0.0,
                           node["target"] ? number(node["target"], what + ": target", scale) : 0.0});
      return;
    }
    allow_keys(node, {"table", "variable", "period", "breaks", "values"}, what);
    InputChannel c;
    c.input = input;
    const YAML::Node shape = required(node, "table", what);
    const std::string s = doc_.scalar(shape, what + ": table");
    if (s == "steps") c.shape = InputChannel::Shape::kPiecewiseConstant;
    else if (s == "linear") c.shape = InputChannel::Shape::kLinear;
    else if (s == "spline") c.shape = InputChannel::Shape::kCubicSpline;
    else fail(shape, what + ": table must be steps, linear or spline, not " + quote(s));
    double scale = 1.0;
    if (node["variable"] && doc_.scalar(node["variable"], what + ": variable") != "time") {
      c.variable = InputChannel::Variable::kCoordinate;
      c.coordinate = coordinate(node["variable"], what + ": variable");
      if (degrees_ && is_angle(c.coordinate)) scale = M_PI / 180.0;
    }
    const YAML::Node breaks = required(node, "breaks", what);
    c.breaks = numbers(breaks, what + ": breaks", scale);
    c.values = numbers(required(node, "values", what), what + ": values");
    if (node["period"]) {
      c.period = number(node["period"], what + ": period", scale);
      if (!(c.period > 0)) fail(node["period"], what + ": the period must be positive");
    }
    try {
      ScheduledInputs check(model_, {c});  // the runtime's own checks, reported at this table
    } catch (const Error& e) {
      std::string message = e.what();
      const std::string prefix = std::string(model_.name()) + ": input schedule for ";
      if (message.rfind(prefix, 0) == 0) message = message.substr(prefix.size());
      fail(breaks, message);
    }
    channels_.push_back(c);
  }

  ScheduledInputs read() {
    const YAML::Node& root = doc_.root();
    if (!root.IsMap()) fail(root, "expected a map with 'inputs' (and optionally 'degrees')");
    allow_keys(root, {"degrees", "inputs"}, "input schedule");
    if (root["degrees"]) degrees_ = doc_.boolean(root["degrees"], "degrees");
    const YAML::Node inputs = required(root, "inputs", "input schedule");
    if (!inputs.IsMap()) fail(inputs, "inputs: expected a map from input names to schedules");
    std::set<std::string> seen;
    for (const auto& kv : inputs) {
      const std::string name = kv.first.Scalar();
      int input = -1;
      std::vector<std::string> names;
      for (int j = 0; j < model_.num_inputs(); ++j) {
        if (name == model_.info().inputs[j].name) input = j;
        names.emplace_back(model_.info().inputs[j].name);
      }
      if (input < 0) fail(kv.first, std::string(model_.name()) + " has no input " + quote(name) + input::hint(name, names));
      if (!seen.insert(name).second) fail(kv.first, "input " + quote(name) + " is given twice");
      if (kv.second.IsSequence()) {
        for (const auto& item : kv.second) term(item, input, name);
      } else {
        term(kv.second, input, name);
      }
    }
    return ScheduledInputs(model_, channels_, feedback_);
  }

 private:
  input::Document doc_;
  const Model& model_;
  bool degrees_ = false;
  std::vector<InputChannel> channels_;
  std::vector<ScheduledInputs::Feedback> feedback_;
};

}  // namespace

ScheduledInputs read_schedule_file(const std::string& path, const Model& model) {
  return ScheduleReader(path, model).read();
}

}  // namespace biodyn
