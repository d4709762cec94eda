#include "parse.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "biodyn/error.hpp"
#include "biodyn/input/number.hpp"
#include "biodyn/input/suggest.hpp"
#include "biodyn/input/yaml.hpp"
#include "numeric_eval.hpp"

namespace biodyn::gen {
namespace {

using GiNaC::ex;

// What an expression may refer to, by context.
enum Allow : unsigned {
  kParameters = 1u << 0,
  kCoordinates = 1u << 1,
  kRates = 1u << 2,
  kAccelerations = 1u << 3,
  kInputs = 1u << 4,
};

// Functions an expression may call, with their number of arguments. No abs
// or sign: the equations of motion need derivatives everywhere.
const std::map<std::string, int>& known_functions() {
  static const std::map<std::string, int> arity = {
      {"sin", 1},  {"cos", 1},  {"tan", 1},  {"asin", 1}, {"acos", 1}, {"atan", 1}, {"atan2", 2},
      {"exp", 1},  {"log", 1},  {"sqrt", 1}, {"sinh", 1}, {"cosh", 1}, {"tanh", 1}, {"pow", 2}};
  return arity;
}

const std::set<std::string>& cpp_keywords() {
  static const std::set<std::string> words = {
      "alignas", "alignof", "and", "asm", "auto", "bool", "break", "case", "catch", "char", "class", "const",
      "constexpr", "continue", "decltype", "default", "delete", "do", "double", "else", "enum", "explicit",
      "export", "extern", "false", "float", "for", "friend", "goto", "if", "inline", "int", "long", "mutable",
      "namespace", "new", "noexcept", "not", "nullptr", "operator", "or", "private", "protected", "public",
      "register", "return", "short", "signed", "sizeof", "static", "struct", "switch", "template", "this",
      "throw", "true", "try", "typedef", "typeid", "typename", "union", "unsigned", "using", "virtual", "void",
      "volatile", "while", "xor", "std", "biodyn"};
  return words;
}

bool is_reserved(const std::string& name) {
  static const std::set<std::string> reserved = {"pi", "deg", "t", "I", "Pi",
                                                 "Euler", "Catalan"};
  return reserved.count(name) || known_functions().count(name) ||
         name.find("__") != std::string::npos;
}

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])))) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

// Text from the model file as it may appear in a one-line message: control
// characters escaped, shortened to about 60 characters.
std::string echo(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (out.size() >= 60) return out + "...";
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}

// How deep GiNaC's recursive-descent parser will recurse on `text`: each
// parenthesis (a group or a function's arguments) opens a level, and so does
// each unary sign until its operand ends. Chains of binary operators do not
// nest. Returns the deepest level and the offset where it first exceeds
// `limit`.
std::pair<int, size_t> nesting_depth(const std::string& text, int limit) {
  std::vector<int> open;  // levels each unclosed '(' holds, with the signs before it
  int depth = 0, pending = 0, deepest = 0;
  bool after_operand = false;
  size_t at = 0;
  for (size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    if (std::isspace(static_cast<unsigned char>(c))) continue;
    if (c == '(') {
      open.push_back(pending + 1);
      depth += pending + 1;
      pending = 0;
      after_operand = false;
    } else if (c == ')') {
      if (!open.empty()) depth -= open.back(), open.pop_back();
      pending = 0;
      after_operand = true;
    } else if ((c == '-' || c == '+') && !after_operand) {
      ++pending;
    } else if (c == '-' || c == '+' || c == '*' || c == '/' || c == '^' || c == ',') {
      pending = 0;
      after_operand = false;
    } else {
      after_operand = true;  // a name or number
      continue;
    }
    if (depth + pending > limit && deepest <= limit) at = k;
    deepest = std::max(deepest, depth + pending);
  }
  return {deepest, at};
}

class Reader {
 public:
  Reader(input::Document doc, const ParseLimits& limits)
      : doc_(std::move(doc)), path_(doc_.path()), text_(doc_.text()), limits_(limits) {}

  Model read();

 private:
  // ----- errors ---------------------------------------------------------
  [[noreturn]] void fail_at(int line, int column, const std::string& message) const {
    std::ostringstream os;
    os << path_ << ":" << line << ":" << column << ": error: " << message;
    throw ModelError(os.str());
  }
  // `offset` counts characters of the scalar's value (the layer finds its
  // line and column in the source).
  [[noreturn]] void fail(const YAML::Node& node, const std::string& message, int offset = 0) const {
    doc_.fail(node, message, static_cast<size_t>(std::max(offset, 0)));
  }
  SourceLocation where(const YAML::Node& node) const {
    const YAML::Mark m = node.Mark();
    if (m.is_null()) return {1, 1};
    return {m.line + 1, m.column + 1};
  }

  // ----- structure helpers -----------------------------------------------
  void expect_map(const YAML::Node& node, const std::string& what) const {
    if (!node.IsMap()) fail(node, what + " must be a mapping (key: value)");
  }
  // Keys are plain and unique already (the layer checks them at loading).
  void expect_keys(const YAML::Node& node, const std::string& what,
                   const std::set<std::string>& allowed) const {
    doc_.check_keys(node, what, allowed);
  }
  std::string scalar(const YAML::Node& node, const std::string& what) const { return doc_.scalar(node, what); }
  std::string optional_string(const YAML::Node& map, const char* key) const {
    const YAML::Node n = map[key];
    if (!n) return "";
    return scalar(n, std::string("'") + key + "'");
  }
  bool boolean(const YAML::Node& node, const std::string& what) const { return doc_.boolean(node, what); }
  std::string declare(const YAML::Node& key, const std::string& kind) {
    const std::string name = scalar(key, kind + " name");
    check_name_length(key, name, kind);
    if (!is_identifier(name))
      fail(key, kind + " name '" + echo(name) +
                    "' is not an identifier (a letter, then letters, digits or _)");
    if (is_reserved(name))
      fail(key, kind + " name '" + name + "' is reserved (constants pi, deg, t, I, functions, or a '__')");
    auto [it, fresh] = declared_.emplace(name, where(key));
    if (!fresh) {
      fail(key, kind + " '" + name + "' is already declared at line " +
                    std::to_string(it->second.line));
    }
    return name;
  }

  void check_name_length(const YAML::Node& key, const std::string& name, const std::string& kind) const {
    if (name.size() > limits_.max_name_length)
      fail(key, kind + " name '" + echo(name) + "' has " + std::to_string(name.size()) + " characters; at most " +
                    std::to_string(limits_.max_name_length) + " are allowed");
  }
  void check_finite(const YAML::Node& node, const std::string& what, const ex& e) const;

  // ----- expressions ------------------------------------------------------
  ex expression(const YAML::Node& node, const std::string& what, unsigned allow);
  double constant(const YAML::Node& node, const std::string& what);
  std::pair<ex, ex> vector2(const YAML::Node& node, const std::string& what, unsigned allow);
  std::pair<ex, ex> point_or_vector(const YAML::Node& node, const std::string& what);

  // ----- sections ---------------------------------------------------------
  void read_parameters(const YAML::Node& node);
  void read_presets(const YAML::Node& node);
  void read_coordinates(const YAML::Node& node);
  void read_points(const YAML::Node& node);
  void read_segments(const YAML::Node& node);
  void read_constraints(const YAML::Node& node);
  std::vector<Condition> read_conditions(const YAML::Node& node, const std::string& section, const std::string& label,
                                         bool parameters_only);
  bool involves_coordinates(const ex& e) const {
    for (const auto& q : model_.coordinates)
      if (e.has(q.q)) return true;
    return false;
  }
  void read_drawing(const YAML::Node& node);
  void read_inputs(const YAML::Node& node);
  void read_loads(const YAML::Node& node);
  void read_muscles(const YAML::Node& node);
  std::pair<ex, ex> muscle_path_point(const YAML::Node& node, const std::string& what);
  ex muscle_value(const YAML::Node& muscle, const char* key, const std::string& what, double fallback,
                  bool zero_allowed, double below = 0);
  void read_outputs(const YAML::Node& node);
  void check_partition(const YAML::Node& root);
  void assemble_reference(const YAML::Node& root);

  input::Document doc_;
  std::string path_, text_;
  ParseLimits limits_;
  Model model_;
  std::map<std::string, SourceLocation> declared_;
  // symbol table: name -> expression, and what kind of name it is
  GiNaC::symtab symbols_;
  std::map<std::string, unsigned> kind_;
  std::map<std::string, std::pair<ex, ex>> points_;
  std::map<std::string, std::string> later_;  // name -> kind, for names declared below
};

// Rewrites the model syntax into GiNaC's: "knee.x" -> "knee__x",
// "q3''" -> "q3__dd", "q3'" -> "q3__d", and checks every name against the
// symbol table and the context, so that an error names the symbol and its
// column.
ex Reader::expression(const YAML::Node& node, const std::string& what, unsigned allow) {
  std::string text = scalar(node, what);
  const bool degrees = input::strip_degrees(text);  // "90 deg", "(a + b) deg": as every input reads it
  if (text.find_first_not_of(" \t") == std::string::npos)
    fail(node, what + " is empty; expected an expression");
  if (text.size() > limits_.max_expression_length)
    fail(node, what + " has " + std::to_string(text.size()) + " characters; at most " +
                   std::to_string(limits_.max_expression_length) +
                   " are allowed (split it with points or parameters, or raise --max-expression-length)");
  if (const auto [depth, at] = nesting_depth(text, limits_.max_expression_depth); depth > limits_.max_expression_depth)
    fail(node, what + " nests parentheses and signs " + std::to_string(depth) + " deep; at most " +
                   std::to_string(limits_.max_expression_depth) + " are allowed (raise --max-expression-depth)",
         static_cast<int>(at));

  std::string out;
  size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (std::isdigit(static_cast<unsigned char>(c)) ||
        (c == '.' && i + 1 < text.size() && std::isdigit(static_cast<unsigned char>(text[i + 1])))) {
      size_t j = i;
      while (j < text.size() && (std::isdigit(static_cast<unsigned char>(text[j])) || text[j] == '.')) ++j;
      if (j < text.size() && (text[j] == 'e' || text[j] == 'E')) {
        size_t k = j + 1;
        if (k < text.size() && (text[k] == '+' || text[k] == '-')) ++k;
        if (k < text.size() && std::isdigit(static_cast<unsigned char>(text[k]))) {
          j = k;
          while (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j]))) ++j;
        }
      }
      const std::string literal = text.substr(i, j - i);
      if (!std::isfinite(std::strtod(literal.c_str(), nullptr)))
        fail(node, "number '" + echo(literal) + "' in " + what + " is too large for a double (at most about 1.8e308)",
             static_cast<int>(i));
      out += literal;
      i = j;
      continue;
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      const size_t start = i;
      while (i < text.size() && (std::isalnum(static_cast<unsigned char>(text[i])) || text[i] == '_')) ++i;
      std::string name = text.substr(start, i - start);
      const int column = static_cast<int>(start);
      size_t k = i;
      while (k < text.size() && text[k] == ' ') ++k;
      if (k < text.size() && text[k] == '(') {
        auto f = known_functions().find(name);
        if (f == known_functions().end()) {
          std::string list;
          for (const auto& [n, a] : known_functions()) list += (list.empty() ? "" : ", ") + n;
          fail(node, "unknown function '" + name + "' in " + what + "; known: " + list, column);
        }
        // Count the top-level arguments up to the matching parenthesis.
        int depth = 0, arguments = 0;
        bool content = false;
        size_t close = k;
        for (; close < text.size(); ++close) {
          const char ch = text[close];
          if (ch == '(') {
            if (depth++ == 0) continue;
          } else if (ch == ')') {
            if (--depth == 0) break;
          } else if (ch == ',' && depth == 1) {
            ++arguments;
            content = false;
            continue;
          }
          if (depth >= 1 && !std::isspace(static_cast<unsigned char>(ch))) content = true;
        }
        if (close < text.size()) arguments += content ? 1 : 0;
        if (close < text.size() && arguments != f->second)
          fail(node, "'" + name + "' takes " + std::to_string(f->second) + " argument" + (f->second > 1 ? "s" : "") +
                         ", got " + std::to_string(arguments) + " in " + what, column);
        out += name;
        continue;
      }
      if (i + 1 < text.size() && text[i] == '.' && (text[i + 1] == 'x' || text[i + 1] == 'y') &&
          (i + 2 == text.size() || !(std::isalnum(static_cast<unsigned char>(text[i + 2])) || text[i + 2] == '_'))) {
        if (!points_.count(name))
          fail(node, "'" + name + "." + text[i + 1] + "' in " + what + ": '" + name +
                         "' is not a point declared above", column);
        if (!(allow & kCoordinates))
          fail(node, "a point (a function of the coordinates) may not be used in " + what, column);
        out += name + "__" + text[i + 1];
        i += 2;
        continue;
      }
      int primes = 0;
      while (i < text.size() && text[i] == '\'') ++primes, ++i;
      if (primes > 2) fail(node, "'" + name + "''' : at most two primes (acceleration) in " + what, column);
      if (primes > 0) {
        if (!kind_.count(name) || kind_[name] != kCoordinates)
          fail(node, "'" + name + std::string(primes, '\'') + "' in " + what + ": only coordinates have rates, and '" +
                         name + "' is not a coordinate", column);
        const unsigned need = primes == 1 ? kRates : kAccelerations;
        if (!(allow & need))
          fail(node, std::string(primes == 1 ? "rate" : "acceleration") + " '" + name +
                         std::string(primes, '\'') + "' is not allowed in " + what, column);
        out += name + (primes == 1 ? "__d" : "__dd");
        continue;
      }
      if (name == "pi" || name == "deg") {
        out += name;
        continue;
      }
      auto it = kind_.find(name);
      if (allow == 0)
        fail(node, what + " must be a number (with the constants pi and deg), got '" + echo(text) + "'", column);
      if (it == kind_.end() && later_.count(name)) {
        const std::string kind = later_.at(name);
        fail(node, kind + " '" + name + "' is not allowed in " + what, column);
      }
      if (it == kind_.end()) {
        if (points_.count(name))
          fail(node, "point '" + name + "' used as a number in " + what + "; write " + name + ".x or " + name + ".y", column);
        fail(node, "unknown symbol '" + name + "' in " + what +
                       " (not a declared parameter, coordinate or input)", column);
      }
      if (!(allow & it->second)) {
        const char* kind = it->second == kParameters ? "parameter"
                           : it->second == kCoordinates ? "coordinate"
                                                        : "input";
        fail(node, std::string(kind) + " '" + name + "' is not allowed in " + what, column);
      }
      out += name;
      continue;
    }
    out += c;
    ++i;
  }

  ex result;
  try {
    GiNaC::parser reader(symbols_, true);
    result = reader(out);
  } catch (const std::exception& e) {
    std::string reason = e.what();
    reason = reason.substr(0, reason.find('\n'));
    for (const char* noise : {" at line 0, column 0", "at line 0, column 0: "}) {
      const size_t at = reason.find(noise);
      if (at != std::string::npos) reason.erase(at, std::string(noise).size());
    }
    // GiNaC's wording for a^b^c is about its internals: say what to write.
    if (reason.find("power should have exactly 2 operands") != std::string::npos)
      reason = "'^' cannot be chained; write (a^b)^c or a^(b^c)";
    const std::string hint = text.find("**") != std::string::npos ? " (use ^ for powers)" : "";
    fail(node, what + ": cannot parse '" + echo(text) + "': " + reason + hint);
  }
  if (degrees) result = result * GiNaC::Pi / 180;
  check_finite(node, what, result);
  return result;
}

// No constant in an expression may overflow a double: the number itself
// (10^400 is exact in GiNaC) or a function of numbers (exp(1000)), so that
// no inf can reach the emitted code.
void Reader::check_finite(const YAML::Node& node, const std::string& what, const ex& e) const {
  for (auto it = e.preorder_begin(); it != e.preorder_end(); ++it) {
    const ex& sub = *it;
    if (GiNaC::is_a<GiNaC::symbol>(sub) || GiNaC::is_a<GiNaC::constant>(sub)) continue;
    bool finite = true;
    if (GiNaC::is_a<GiNaC::numeric>(sub)) {
      const GiNaC::numeric& n = GiNaC::ex_to<GiNaC::numeric>(sub);
      finite = std::isfinite(GiNaC::real(n).to_double()) && std::isfinite(GiNaC::imag(n).to_double());
    } else if (GiNaC::is_a<GiNaC::function>(sub) || GiNaC::is_a<GiNaC::power>(sub)) {
      try {
        const ex v = GiNaC::evalf(sub);
        if (GiNaC::is_a<GiNaC::numeric>(v)) {
          const GiNaC::numeric& n = GiNaC::ex_to<GiNaC::numeric>(v);
          finite = std::isfinite(GiNaC::real(n).to_double()) && std::isfinite(GiNaC::imag(n).to_double());
        }
      } catch (const std::exception&) {
        finite = false;
      }
    }
    if (!finite) {
      std::ostringstream os;
      os << sub;
      fail(node, what + ": the constant " + echo(os.str()) + " overflows a double (magnitude above about 1.8e308)");
    }
  }
}

// A plain number: the reading layer's, as in every input file.
double Reader::constant(const YAML::Node& node, const std::string& what) { return doc_.number(node, what); }

std::pair<ex, ex> Reader::vector2(const YAML::Node& node, const std::string& what, unsigned allow) {
  if (!node.IsSequence() || node.size() != 2)
    fail(node, what + " must be a list of two expressions [x, y] (the model is planar)");
  return {expression(node[0], what + " (x)", allow), expression(node[1], what + " (y)", allow)};
}

std::pair<ex, ex> Reader::point_or_vector(const YAML::Node& node, const std::string& what) {
  if (node.IsScalar()) {
    const std::string name = node.Scalar();
    auto it = points_.find(name);
    if (it == points_.end()) fail(node, what + ": '" + echo(name) + "' is not a declared point");
    return it->second;
  }
  return vector2(node, what, kParameters | kCoordinates);
}

void Reader::read_parameters(const YAML::Node& node) {
  expect_map(node, "'parameters'");
  for (auto it = node.begin(); it != node.end(); ++it) {
    Parameter p;
    p.name = declare(it->first, "parameter");
    p.where = where(it->first);
    const YAML::Node v = it->second;
    const std::string what = "parameter '" + p.name + "'";
    if (v.IsMap()) {
      expect_keys(v, what, {"value", "unit", "doc"});
      if (!v["value"]) fail(v, what + " has no 'value'");
      p.value = constant(v["value"], what + " value");
      p.unit = optional_string(v, "unit");
      p.doc = optional_string(v, "doc");
    } else {
      p.value = constant(v, what + " value");
    }
    p.symbol = GiNaC::symbol(p.name);
    symbols_[p.name] = p.symbol;
    kind_[p.name] = kParameters;
    model_.parameters.push_back(p);
  }
}

void Reader::read_presets(const YAML::Node& node) {
  expect_map(node, "'presets'");
  std::set<std::string> names;
  for (auto it = node.begin(); it != node.end(); ++it) {
    Preset preset;
    preset.name = scalar(it->first, "preset name");
    if (!is_identifier(preset.name)) fail(it->first, "preset name '" + echo(preset.name) + "' is not an identifier");
    if (!names.insert(preset.name).second) fail(it->first, "preset '" + preset.name + "' is declared twice");
    YAML::Node values = it->second;
    expect_map(values, "preset '" + preset.name + "'");
    if (values["values"]) {
      expect_keys(values, "preset '" + preset.name + "'", {"values", "doc"});
      preset.doc = optional_string(values, "doc");
      values = values["values"];
      expect_map(values, "preset '" + preset.name + "' values");
    }
    for (auto v = values.begin(); v != values.end(); ++v) {
      const std::string pname = scalar(v->first, "parameter name");
      auto found = std::find_if(model_.parameters.begin(), model_.parameters.end(),
                                [&](const Parameter& p) { return p.name == pname; });
      if (found == model_.parameters.end())
        fail(v->first, "preset '" + preset.name + "': '" + echo(pname) + "' is not a declared parameter");
      preset.values.emplace_back(static_cast<int>(found - model_.parameters.begin()),
                                 constant(v->second, "preset '" + preset.name + "' value of " + pname));
    }
    model_.presets.push_back(preset);
  }
}

void Reader::read_coordinates(const YAML::Node& node) {
  expect_map(node, "'coordinates'");
  for (auto it = node.begin(); it != node.end(); ++it) {
    Coordinate c;
    c.name = declare(it->first, "coordinate");
    c.where = where(it->first);
    const YAML::Node v = it->second;
    const std::string what = "coordinate '" + c.name + "'";
    if (!v.IsNull()) {
      expect_keys(v, what, {"unit", "independent", "guess", "doc"});
      c.unit = optional_string(v, "unit");
      c.doc = optional_string(v, "doc");
      if (v["independent"]) c.independent = boolean(v["independent"], what + " 'independent'");
      if (v["guess"]) c.guess = constant(v["guess"], what + " guess");
    }
    if (c.unit.empty()) c.unit = "rad";
    c.q = GiNaC::symbol(c.name);
    c.qd = GiNaC::symbol(c.name + "'");
    c.qdd = GiNaC::symbol(c.name + "''");
    symbols_[c.name] = c.q;
    symbols_[c.name + "__d"] = c.qd;
    symbols_[c.name + "__dd"] = c.qdd;
    kind_[c.name] = kCoordinates;
    model_.coordinates.push_back(c);
  }
  if (model_.coordinates.empty()) fail(node, "the model declares no coordinates");
}

void Reader::read_points(const YAML::Node& node) {
  expect_map(node, "'points'");
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string name = declare(it->first, "point");
    auto xy = vector2(it->second, "point '" + name + "'", kParameters | kCoordinates);
    points_[name] = xy;
    model_.points.push_back({name, xy.first, xy.second});
    symbols_[name + "__x"] = xy.first;
    symbols_[name + "__y"] = xy.second;
  }
}

void Reader::read_segments(const YAML::Node& node) {
  expect_map(node, "'segments'");
  const GiNaC::exmap defaults = model_.parameter_defaults();
  for (auto it = node.begin(); it != node.end(); ++it) {
    Segment s;
    s.name = declare(it->first, "segment");
    s.where = where(it->first);
    const YAML::Node v = it->second;
    const std::string what = "segment '" + s.name + "'";
    expect_keys(v, what, {"mass", "inertia", "angle", "com", "doc"});
    s.doc = optional_string(v, "doc");
    if (!v["mass"]) fail(v, what + " has no 'mass' (kg)");
    s.mass = expression(v["mass"], what + " mass", kParameters);
    const auto mass = numeric_value(s.mass, defaults);
    if (!mass || !(*mass > 0))
      fail(v["mass"], what + " mass must be positive, got " +
                          (mass ? std::to_string(*mass) : std::string("a non-number")) +
                          " at the default parameters");
    if (!v["com"]) fail(v, what + " has no 'com' (centre of mass [x, y] or a point name)");
    std::tie(s.com_x, s.com_y) = point_or_vector(v["com"], what + " com");
    s.inertia = 0;
    s.angle = 0;
    if (v["inertia"]) {
      s.inertia = expression(v["inertia"], what + " inertia", kParameters);
      const auto inertia = numeric_value(s.inertia, defaults);
      if (!inertia || !(*inertia > 0))
        fail(v["inertia"], what + " inertia must be positive (omit it for a point mass), got " +
                               (inertia ? std::to_string(*inertia) : std::string("a non-number")) +
                               " at the default parameters");
      if (!v["angle"]) fail(v, what + " has an inertia but no 'angle' (its orientation)");
    }
    if (v["angle"]) s.angle = expression(v["angle"], what + " angle", kParameters | kCoordinates);
    model_.segments.push_back(s);
  }
  if (model_.segments.empty()) fail(node, "the model declares no segments");
}

void Reader::read_constraints(const YAML::Node& node) {
  if (!node.IsSequence()) fail(node, "'constraints' must be a list");
  model_.constraints_where = where(node);
  for (size_t k = 0; k < node.size(); ++k) {
    const YAML::Node c = node[k];
    const std::string what = "constraint " + std::to_string(k + 1);
    auto add = [&](const ex& e, const YAML::Node& at) {
      if (!involves_coordinates(e)) fail(at, what + " does not involve any coordinate");
      model_.constraints.push_back(e);
      model_.constraint_where.push_back(where(at));
    };
    if (c.IsScalar()) {
      add(expression(c, what, kParameters | kCoordinates), c);
    } else if (c.IsMap() && c["coincide"]) {
      expect_keys(c, what, {"coincide", "doc"});
      const YAML::Node pair = c["coincide"];
      if (!pair.IsSequence() || pair.size() != 2)
        fail(pair, what + ": 'coincide' takes two points [A, B] (names or [x, y])");
      const auto a = point_or_vector(pair[0], what + " first point");
      const auto b = point_or_vector(pair[1], what + " second point");
      add(a.first - b.first, pair);
      add(a.second - b.second, pair);
    } else if (c.IsMap() && c["expr"]) {
      expect_keys(c, what, {"expr", "doc"});
      add(expression(c["expr"], what, kParameters | kCoordinates), c["expr"]);
    } else {
      fail(c, what + " must be an expression (= 0), {expr: ...} or {coincide: [A, B]}");
    }
  }
}

// A list of {positive: expression, doc}: branch conditions (of coordinates
// and parameters) or parameter checks (of parameters only, which must hold
// at the defaults and need a doc for the runtime's message).
std::vector<Condition> Reader::read_conditions(const YAML::Node& node, const std::string& section,
                                               const std::string& label, bool parameters_only) {
  if (!node.IsSequence()) fail(node, "'" + section + "' must be a list of {positive: expression, doc}");
  const GiNaC::exmap defaults = model_.parameter_defaults();
  std::vector<Condition> out;
  for (size_t k = 0; k < node.size(); ++k) {
    const YAML::Node b = node[k];
    Condition c;
    c.name = label + " " + std::to_string(k + 1);
    expect_keys(b, c.name, {"positive", "doc"});
    if (!b["positive"]) fail(b, c.name + " has no 'positive' expression");
    if (parameters_only && !b["doc"]) fail(b, c.name + " has no 'doc': say what must hold, for the error message");
    c.expr = expression(b["positive"], c.name, parameters_only ? kParameters : kParameters | kCoordinates);
    c.doc = optional_string(b, "doc");
    c.where = where(b);
    if (parameters_only) {
      const auto v = numeric_value(c.expr, defaults);
      if (!v || !(*v > 0))
        fail(b["positive"], c.name + " (" + c.doc + ") fails at the default parameters (value " +
                                (v ? std::to_string(*v) : std::string("not a number")) + ")");
    }
    out.push_back(c);
  }
  return out;
}

void Reader::read_drawing(const YAML::Node& node) {
  if (!node.IsSequence()) fail(node, "'drawing' must be a list of polylines, each a list of point names");
  for (size_t k = 0; k < node.size(); ++k) {
    const YAML::Node line = node[k];
    if (!line.IsSequence() || line.size() < 2) fail(line, "drawing line " + std::to_string(k + 1) + " must list at least two point names");
    std::vector<int> indices;
    for (size_t j = 0; j < line.size(); ++j) {
      const std::string name = scalar(line[j], "drawing point");
      auto it = std::find_if(model_.points.begin(), model_.points.end(), [&](const Point& p) { return p.name == name; });
      if (it == model_.points.end()) fail(line[j], "drawing: '" + echo(name) + "' is not a declared point");
      indices.push_back(static_cast<int>(it - model_.points.begin()));
    }
    model_.drawing.push_back(indices);
  }
}

void Reader::read_inputs(const YAML::Node& node) {
  expect_map(node, "'inputs'");
  // All inputs are declared before any conjugate is read: conjugates may not
  // refer to inputs, but outputs read later may.
  for (auto it = node.begin(); it != node.end(); ++it) {
    Input in;
    in.name = declare(it->first, "input");
    in.where = where(it->first);
    const YAML::Node v = it->second;
    const std::string what = "input '" + in.name + "'";
    expect_keys(v, what, {"unit", "conjugate", "doc"});
    if (!v["conjugate"]) fail(v, what + " has no 'conjugate' (the angle or length it does work on)");
    in.conjugate = expression(v["conjugate"], what + " conjugate", kParameters | kCoordinates);
    if (!involves_coordinates(in.conjugate))
      fail(v["conjugate"], what + " conjugate does not involve any coordinate, so the input does no work");
    in.unit = optional_string(v, "unit");
    in.doc = optional_string(v, "doc");
    in.symbol = GiNaC::symbol(in.name);
    model_.inputs.push_back(in);
  }
  for (const auto& in : model_.inputs) {
    symbols_[in.name] = in.symbol;
    kind_[in.name] = kInputs;
  }
}

void Reader::read_loads(const YAML::Node& node) {
  expect_map(node, "'loads'");
  for (auto it = node.begin(); it != node.end(); ++it) {
    Load load;
    load.name = declare(it->first, "load");
    load.where = where(it->first);
    const YAML::Node v = it->second;
    const std::string what = "load '" + load.name + "'";
    expect_keys(v, what, {"torque", "force", "conjugate", "at", "doc"});
    load.doc = optional_string(v, "doc");
    const unsigned allow = kParameters | kCoordinates | kRates;
    if (v["at"]) {
      if (!v["force"] || v["torque"] || v["conjugate"])
        fail(v, what + ": a load 'at' a point takes 'force: [fx, fy]' only");
      load.at_point = true;
      std::tie(load.force_x, load.force_y) = vector2(v["force"], what + " force", allow);
      std::tie(load.point_x, load.point_y) = point_or_vector(v["at"], what + " point");
    } else {
      const YAML::Node magnitude = v["torque"] ? v["torque"] : v["force"];
      if (v["torque"] && v["force"]) fail(v["force"], what + " has both 'torque' and 'force'; give one");
      if (!magnitude)
        fail(v, what + " needs one of 'torque' or 'force' (with 'conjugate'), or 'force: [fx, fy]' with 'at'");
      if (!v["conjugate"]) fail(v, what + " has no 'conjugate' (the angle or length it does work on)");
      load.magnitude = expression(magnitude, what, allow);
      load.conjugate = expression(v["conjugate"], what + " conjugate", kParameters | kCoordinates);
      if (!involves_coordinates(load.conjugate))
        fail(v["conjugate"], what + " conjugate does not involve any coordinate, so the load does no work");
    }
    model_.loads.push_back(load);
  }
}

// A point of a muscle's path: a named point, or {segment: S, from: P, at:
// [a, b]}, the world point P + R(angle_S) [a, b] (from: the origin when
// omitted; segment: ground, or a segment without an angle, the world's axes).
std::pair<ex, ex> Reader::muscle_path_point(const YAML::Node& node, const std::string& what) {
  std::vector<std::string> point_names;
  for (const auto& p : model_.points) point_names.push_back(p.name);
  if (node.IsScalar()) {
    const std::string name = node.Scalar();
    auto it = points_.find(name);
    if (it == points_.end())
      fail(node, what + ": unknown point '" + echo(name) + "'" + input::hint(name, point_names));
    return it->second;
  }
  if (!node.IsMap())
    fail(node, what + " must be a point name or {segment: S, from: P, at: [a, b]}");
  expect_keys(node, what, {"segment", "from", "at"});
  if (!node["segment"]) fail(node, what + " has no 'segment' (the segment the point is fixed in, or ground)");
  if (!node["at"]) fail(node, what + " has no 'at: [a, b]' (the offset in the segment's axes, m)");
  const std::string segment = scalar(node["segment"], what + " segment");
  ex angle = 0;
  if (segment != "ground") {
    std::vector<std::string> names = {"ground"};
    for (const auto& sg : model_.segments) names.push_back(sg.name);
    auto it = std::find_if(model_.segments.begin(), model_.segments.end(),
                           [&](const Segment& sg) { return sg.name == segment; });
    if (it == model_.segments.end())
      fail(node["segment"], what + ": unknown segment '" + echo(segment) + "'" + input::hint(segment, names));
    angle = it->angle;  // 0 for a segment without one: the world's axes
  }
  ex x0 = 0, y0 = 0;
  if (node["from"]) {
    const std::string from = scalar(node["from"], what + " 'from'");
    auto it = points_.find(from);
    if (it == points_.end())
      fail(node["from"], what + ": unknown point '" + echo(from) + "' in 'from'" + input::hint(from, point_names));
    std::tie(x0, y0) = it->second;
  }
  const auto [a, b] = vector2(node["at"], what + " 'at'", kParameters);
  return {x0 + GiNaC::cos(angle) * a - GiNaC::sin(angle) * b, y0 + GiNaC::sin(angle) * a + GiNaC::cos(angle) * b};
}

// A muscle's value: a number or an expression of the parameters, positive
// (or >= 0 when `zero_allowed`) at the defaults; an angle below `below`
// (rad) when below > 0.
ex Reader::muscle_value(const YAML::Node& muscle, const char* key, const std::string& what, double fallback,
                        bool zero_allowed, double below) {
  const YAML::Node v = muscle[key];
  if (!v) {
    if (fallback < 0) fail(muscle, what + " has no '" + key + "'");
    return fallback;
  }
  const std::string label = what + " " + key;
  const ex e = expression(v, label, kParameters);
  const auto value = numeric_value(e, model_.parameter_defaults());
  if (!value) fail(v, label + " is not a real number at the default parameters");
  bool parametric = false;
  for (const auto& p : model_.parameters) parametric = parametric || e.has(p.symbol);
  const auto shown = [&](double x) {  // an angle (below > 0) in degrees
    char text[64];
    std::snprintf(text, sizeof text, below > 0 ? "%.6g deg" : "%.6g", below > 0 ? x * 180 / M_PI : x);
    return std::string(text);
  };
  const std::string got = ", got " + shown(*value) + (parametric ? " at the default parameters" : "");
  if (zero_allowed ? !(*value >= 0) : !(*value > 0))
    fail(v, label + " must be " + (zero_allowed ? "zero or positive" : "positive") + got);
  if (below > 0 && !(*value < below)) fail(v, label + " must be below " + shown(below) + got);
  return e;
}

void Reader::read_muscles(const YAML::Node& node) {
  expect_map(node, "'muscles'");
  for (auto it = node.begin(); it != node.end(); ++it) {
    Muscle m;
    m.name = declare(it->first, "muscle");
    m.where = where(it->first);
    const YAML::Node v = it->second;
    const std::string what = "muscle '" + m.name + "'";
    expect_map(v, what);
    expect_keys(v, what,
                {"doc", "path", "max_isometric_force", "optimal_fiber_length", "tendon_slack_length", "pennation_angle",
                 "max_contraction_velocity", "activation_time", "deactivation_time", "tendon", "tendon_stiffness"});
    m.doc = optional_string(v, "doc");
    m.unit = "1";
    const YAML::Node path = v["path"];
    if (!path) fail(v, what + " has no 'path' (origin, optional via points, insertion)");
    if (!path.IsSequence() || path.size() < 2)
      fail(path, what + " path must be a list of at least two points (origin, via points, insertion)");
    m.length = 0;
    for (size_t k = 0; k < path.size(); ++k) {
      m.path.push_back(muscle_path_point(path[k], what + " path point " + std::to_string(k + 1)));
      if (k > 0) {
        const ex dx = m.path[k].first - m.path[k - 1].first, dy = m.path[k].second - m.path[k - 1].second;
        const auto d = numeric_value(dx * dx + dy * dy, reference_values(model_));
        if (d && !(*d > 0))
          fail(path[k], what + " path point " + std::to_string(k + 1) +
                            " coincides with the previous one at the reference configuration (the length has no "
                            "derivative there)");
        m.length += GiNaC::sqrt(dx * dx + dy * dy);
      }
    }
    if (!involves_coordinates(m.length))
      fail(path, what + " path does not move with any coordinate, so the muscle does no work");
    m.max_isometric_force = muscle_value(v, "max_isometric_force", what, -1, false);
    m.optimal_fiber_length = muscle_value(v, "optimal_fiber_length", what, -1, false);
    m.tendon_slack_length = muscle_value(v, "tendon_slack_length", what, -1, false);
    m.pennation_angle = muscle_value(v, "pennation_angle", what, 0, true, M_PI / 2);
    m.max_contraction_velocity = muscle_value(v, "max_contraction_velocity", what, 10, false);
    m.activation_time = muscle_value(v, "activation_time", what, 0.015, false);
    m.deactivation_time = muscle_value(v, "deactivation_time", what, 0.060, false);
    m.tendon_stiffness = muscle_value(v, "tendon_stiffness", what, 35, false);
    if (v["tendon"]) {
      const std::string tendon = scalar(v["tendon"], what + " tendon");
      if (tendon != "rigid" && tendon != "compliant")
        fail(v["tendon"], what + ": unknown tendon '" + echo(tendon) + "'" + input::hint(tendon, {"rigid", "compliant"}));
      m.compliant_tendon = tendon == "compliant";
    }
    // The mechanics' input: the tendon force, conjugate to -L.
    Input in;
    in.name = m.name;
    in.unit = "1";
    in.doc = "excitation of muscle " + m.name + (m.doc.empty() ? "" : " (" + m.doc + ")");
    in.where = m.where;
    in.symbol = GiNaC::symbol(m.name);
    in.conjugate = -m.length;
    m.input = static_cast<int>(model_.inputs.size());
    model_.inputs.push_back(in);
    model_.muscles.push_back(m);
  }
}

void Reader::read_outputs(const YAML::Node& node) {
  expect_map(node, "'outputs'");
  for (auto it = node.begin(); it != node.end(); ++it) {
    Output out;
    out.name = declare(it->first, "output");
    out.where = where(it->first);
    const YAML::Node v = it->second;
    const std::string what = "output '" + out.name + "'";
    const unsigned allow = kParameters | kCoordinates | kRates | kAccelerations | kInputs;
    if (v.IsMap()) {
      expect_keys(v, what, {"expr", "unit", "doc"});
      if (!v["expr"]) fail(v, what + " has no 'expr'");
      out.expr = expression(v["expr"], what, allow);
      out.unit = optional_string(v, "unit");
      out.doc = optional_string(v, "doc");
    } else {
      out.expr = expression(v, what, allow);
    }
    model_.outputs.push_back(out);
  }
}

// Each dependent coordinate needs one constraint equation, and the
// constraints must be able to determine them: the structure of dphi/dq_dep
// must admit a perfect matching (constraint i determines coordinate j).
void Reader::check_partition(const YAML::Node& root) {
  const auto dep = model_.dependent();
  const auto ind = model_.independent();
  const YAML::Node& coords = root["coordinates"];
  if (ind.empty()) fail(coords, "no coordinate is marked 'independent: true'; at least one must be");
  for (const auto& c : model_.coordinates) {
    bool used = false;
    for (const auto& s : model_.segments) used |= s.com_x.has(c.q) || s.com_y.has(c.q) || s.angle.has(c.q);
    for (const auto& e : model_.constraints) used |= e.has(c.q);
    if (!used)
      fail_at(c.where.line, c.where.column,
              "coordinate '" + c.name + "' moves no segment and appears in no constraint (its equation would be 0 = 0)");
  }
  const size_t nc = model_.constraints.size();
  if (dep.size() != nc) {
    std::string names;
    for (int j : dep) names += (names.empty() ? "" : ", ") + model_.coordinates[j].name;
    std::ostringstream os;
    os << dep.size() << " dependent coordinate(s)" << (dep.empty() ? "" : " (" + names + ")") << " but " << nc
       << " scalar constraint equation(s); each dependent coordinate needs exactly one";
    if (root["constraints"]) fail(root["constraints"], os.str());
    fail(coords, os.str());
  }
  // Kuhn's augmenting paths on the bipartite graph constraint -> coordinate.
  std::vector<std::vector<int>> adjacent(nc);
  for (size_t i = 0; i < nc; ++i)
    for (size_t j = 0; j < dep.size(); ++j)
      if (!GiNaC::diff(model_.constraints[i], model_.coordinates[dep[j]].q).is_zero())
        adjacent[i].push_back(static_cast<int>(j));
  std::vector<int> match_of_coordinate(dep.size(), -1);
  std::function<bool(int, std::vector<bool>&)> augment = [&](int i, std::vector<bool>& seen) {
    for (int j : adjacent[i]) {
      if (seen[j]) continue;
      seen[j] = true;
      if (match_of_coordinate[j] < 0 || augment(match_of_coordinate[j], seen)) {
        match_of_coordinate[j] = i;
        return true;
      }
    }
    return false;
  };
  for (size_t i = 0; i < nc; ++i) {
    std::vector<bool> seen(dep.size(), false);
    if (!augment(static_cast<int>(i), seen)) {
      std::string unmatched;
      for (size_t j = 0; j < dep.size(); ++j)
        if (match_of_coordinate[j] < 0) unmatched += (unmatched.empty() ? "" : ", ") + model_.coordinates[dep[j]].name;
      const SourceLocation at = model_.constraint_where[i];
      fail_at(at.line, at.column,
              "the constraints cannot determine the dependent coordinate(s) " + unmatched +
                  ": their Jacobian in the dependent coordinates is structurally singular (constraint " +
                  std::to_string(i + 1) + " is redundant with the others)");
    }
  }
}

// Closes the loops at the reference configuration by Newton from the guesses,
// so that the runtime starts on the branch the author meant.
void Reader::assemble_reference(const YAML::Node& root) {
  const auto dep = model_.dependent();
  if (!dep.empty()) {
    const auto closed = close_loops(model_, 1e-13, 60);
    if (!closed.converged) {
      const SourceLocation at = model_.constraints_where;
      std::ostringstream os;
      os.precision(3);
      os << "the constraints cannot be satisfied near the coordinates' guesses (residual " << closed.residual
         << " after Newton): " << closed.message << "; check the 'guess' of the dependent coordinates";
      fail_at(at.line, at.column, os.str());
    }
    // Rounded to 12 digits: GiNaC sums terms in an order that changes from
    // run to run, so the last bits of the Newton result do too, and the
    // emitted reference configuration must not (the runtime polishes it).
    for (size_t j = 0; j < dep.size(); ++j) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.12g", closed.values[j]);
      model_.coordinates[dep[j]].guess = std::strtod(buf, nullptr);
    }
  }
  const GiNaC::exmap values = reference_values(model_);
  for (const auto& b : model_.branch) {
    const auto v = numeric_value(b.expr, values);
    if (!v || !(*v > 0)) {
      (void)root;
      fail_at(b.where.line, b.where.column,
              b.name + " is not positive at the reference configuration (value " +
                  (v ? std::to_string(*v) : std::string("not a number")) + "); fix the guesses or the condition");
    }
  }
}

Model Reader::read() {
  const YAML::Node& root = doc_.root();  // loaded within the limits (input::Document)
  if (!root.IsMap()) fail_at(1, 1, "a model file must be a YAML mapping with keys such as name, coordinates, segments");
  expect_keys(root, "the model file",
              {"name", "description", "planar", "gravity", "parameters", "presets", "coordinates", "points",
               "segments", "constraints", "branch", "checks", "inputs", "loads", "muscles", "outputs", "drawing"});
  model_.file = path_;
  model_.source_text = text_;
  if (!root["name"]) fail_at(1, 1, "the model file has no 'name'");
  model_.name = scalar(root["name"], "'name'");
  check_name_length(root["name"], model_.name, "model");
  if (!is_identifier(model_.name) || cpp_keywords().count(model_.name))
    fail(root["name"], "model name '" + echo(model_.name) +
                           "' must be an identifier and not a C++ keyword (it names a C++ namespace)");
  model_.description = optional_string(root, "description");
  if (!root["planar"] || !boolean(root["planar"], "'planar'"))
    fail(root["planar"] ? root["planar"] : root, "only planar models are supported: set 'planar: true'");

  // Names declared further down, so that using one too early (or in the
  // wrong place) is reported as such rather than as unknown.
  for (const auto& [section, kind] : {std::pair<const char*, const char*>{"coordinates", "coordinate"},
                                      {"inputs", "input"}, {"muscles", "muscle"}}) {
    const YAML::Node n = root[section];
    if (n && n.IsMap())
      for (auto it = n.begin(); it != n.end(); ++it)
        if (it->first.IsScalar()) later_.emplace(it->first.Scalar(), kind);
  }
  for (auto it = root.begin(); it != root.end(); ++it)
    if (it->second.IsNull()) fail(it->first, "'" + it->first.Scalar() + "' is empty");
  symbols_["pi"] = GiNaC::Pi;
  symbols_["deg"] = GiNaC::Pi / 180;
  if (root["parameters"]) read_parameters(root["parameters"]);
  if (root["presets"]) read_presets(root["presets"]);
  if (root["gravity"]) std::tie(model_.gravity_x, model_.gravity_y) = vector2(root["gravity"], "'gravity'", kParameters);
  if (!root["coordinates"]) fail_at(1, 1, "the model file has no 'coordinates'");
  read_coordinates(root["coordinates"]);
  if (root["points"]) read_points(root["points"]);
  if (!root["segments"]) fail_at(1, 1, "the model file has no 'segments'");
  read_segments(root["segments"]);
  if (root["constraints"]) read_constraints(root["constraints"]);
  if (root["branch"]) model_.branch = read_conditions(root["branch"], "branch", "branch", false);
  if (root["checks"]) model_.checks = read_conditions(root["checks"], "checks", "check", true);
  if (root["drawing"]) read_drawing(root["drawing"]);
  if (root["inputs"]) read_inputs(root["inputs"]);
  if (root["loads"]) read_loads(root["loads"]);
  if (root["muscles"]) read_muscles(root["muscles"]);
  if (root["outputs"]) read_outputs(root["outputs"]);
  check_partition(root);
  assemble_reference(root);
  return model_;
}

// The reading layer's limits for a model file.
input::Limits yaml_limits(const ParseLimits& limits) {
  input::Limits l;
  l.max_file_bytes = limits.max_file_bytes;
  l.max_depth = limits.max_yaml_depth;
  l.max_nodes = limits.max_yaml_nodes;
  l.max_entries = limits.max_count;
  l.entries_advice = " (raise --max-count)";
  return l;
}

Model read(const std::function<input::Document()>& load, const std::string& path, const ParseLimits& limits) {
  try {
    return Reader(load(), limits).read();
  } catch (const FileError& e) {
    throw ModelError(e.what());
  } catch (const YAML::Exception& e) {
    // A YAML shape the checks above do not expect; never yaml-cpp's wording.
    const int line = e.mark.is_null() ? 1 : e.mark.line + 1, column = e.mark.is_null() ? 1 : e.mark.column + 1;
    throw ModelError(FileError(path, line, column,
                               "a list, mapping or value where the model file format does not allow one").what());
  }
}

}  // namespace

Model parse_model_text(const std::string& text, const std::string& path, const ParseLimits& limits) {
  return read([&] { return input::Document(path, text, "model file", yaml_limits(limits)); }, path, limits);
}

Model parse_model_file(const std::string& path, const ParseLimits& limits) {
  return read([&] { return input::Document::load(path, "model file", yaml_limits(limits)); }, path, limits);
}

}  // namespace biodyn::gen
