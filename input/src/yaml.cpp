#include "biodyn/input/yaml.hpp"

#include <yaml-cpp/depthguard.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>

#include "biodyn/input/number.hpp"
#include "biodyn/input/suggest.hpp"

namespace biodyn::input {

void fail_at(const std::string& path, const YAML::Node& node, const std::string& message) {
  YAML::Mark m = YAML::Mark::null_mark();
  if (node.IsDefined()) m = node.Mark();
  if (m.is_null()) throw FileError(path, 1, 1, message);
  throw FileError(path, m.line + 1, m.column + 1, message);
}

Document Document::load(const std::string& path, const std::string& what, const Limits& limits) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw FileError(path, 1, 1, "cannot read the " + what + ": no such file");
  if (fs::is_directory(st)) throw FileError(path, 1, 1, "cannot read the " + what + ": it is a directory");
  if (!fs::is_regular_file(st)) throw FileError(path, 1, 1, "cannot read the " + what + ": not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, 1, 1, "cannot read the " + what + ": " + std::strerror(errno));
  // At most one chunk past the limit is read.
  std::string text;
  char chunk[65536];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    text.append(chunk, static_cast<size_t>(in.gcount()));
    if (text.size() > limits.max_file_bytes)
      throw FileError(path, 1, 1, "the " + what + " has more than " + std::to_string(limits.max_file_bytes) + " bytes");
  }
  if (in.bad()) throw FileError(path, 1, 1, "cannot read the " + what + ": a read error");
  return Document(path, std::move(text), what, limits);
}

Document::Document(std::string path, std::string text, std::string what, const Limits& limits)
    : path_(std::move(path)), text_(std::move(text)), what_(std::move(what)) {
  if (text_.size() > limits.max_file_bytes)
    fail_at(1, 1, "the " + what_ + " has " + std::to_string(text_.size()) + " bytes; at most " +
                      std::to_string(limits.max_file_bytes) + " are read");
  parse(limits);
  check_tree(limits);
}

void Document::fail_at(long line, long column, const std::string& message) const {
  throw FileError(path_, line, column, message);
}

void Document::fail(const YAML::Node& node, const std::string& message, size_t offset) const {
  YAML::Mark m = YAML::Mark::null_mark();
  if (node.IsDefined()) m = node.Mark();
  if (m.is_null()) fail_at(1, 1, message);
  long line = m.line + 1, column = m.column + 1;
  // The source may quote the value or fold it over lines: walk it from the
  // node's start to the offset.
  if (offset > 0 && node.IsScalar()) {
    const std::string& value = node.Scalar();
    size_t j = static_cast<size_t>(m.pos);
    if (j < text_.size() && (text_[j] == '"' || text_[j] == '\'')) ++j, ++column;
    for (size_t i = 0; i < offset && i < value.size() && j < text_.size(); ++i) {
      if (value[i] != text_[j] && std::isspace(static_cast<unsigned char>(text_[j]))) {
        while (j < text_.size() && std::isspace(static_cast<unsigned char>(text_[j]))) {
          if (text_[j] == '\n') ++line, column = 0;
          ++j, ++column;
        }
      } else {
        ++j, ++column;
      }
    }
  }
  fail_at(line, column, message);
}

void Document::parse(const Limits& limits) {
  try {
    root_ = YAML::Load(text_);
  } catch (const YAML::DeepRecursion& e) {
    fail_at(e.mark.line + 1, e.mark.column + 1,
            "YAML lists and mappings nest too deep here; at most " + std::to_string(limits.max_depth) +
                " levels are allowed");
  } catch (const YAML::Exception& e) {
    // yaml-cpp reports an unclosed [ or { where it gave up; point at the
    // opener instead, the innermost one still open there.
    if (e.msg.find("flow not found") != std::string::npos && e.mark.pos >= 0) {
      std::vector<std::pair<long, long>> open;  // line, column
      long line = 1, column = 1;
      char quote_char = 0;
      bool comment = false;
      for (size_t i = 0; i < static_cast<size_t>(e.mark.pos) && i < text_.size(); ++i, ++column) {
        const char c = text_[i];
        if (c == '\n') {
          ++line, column = 0, comment = false;
          continue;
        }
        if (comment) continue;
        if (quote_char) {
          if (c == quote_char) quote_char = 0;
        } else if (c == '"' || c == '\'') {
          quote_char = c;
        } else if (c == '#') {
          comment = true;
        } else if (c == '[' || c == '{') {
          open.emplace_back(line, column);
        } else if ((c == ']' || c == '}') && !open.empty()) {
          open.pop_back();
        }
      }
      if (!open.empty())
        fail_at(open.back().first, open.back().second,
                "malformed YAML: this bracket is never closed (" + escape_control(e.msg) + ")");
    }
    const long line = e.mark.is_null() ? 1 : e.mark.line + 1, column = e.mark.is_null() ? 1 : e.mark.column + 1;
    fail_at(line, column, "malformed YAML: " + escape_control(e.msg));
  }
}

// Nesting depth, entries per list or mapping, nodes and characters in all
// (an alias counts at every use, so a few lines cannot stand for billions);
// every key a plain scalar, unique in its mapping.
void Document::check_tree(const Limits& limits) const {
  size_t nodes = 0, characters = 0;
  const std::function<void(const YAML::Node&, int)> walk = [&](const YAML::Node& node, int depth) {
    if (depth > limits.max_depth)
      fail(node, "YAML lists and mappings nest " + std::to_string(depth) + " deep here; at most " +
                     std::to_string(limits.max_depth) + " levels are allowed");
    if (++nodes > limits.max_nodes)
      fail(node, "the " + what_ + " has more than " + std::to_string(limits.max_nodes) +
                     " YAML values (counting every use of an alias)");
    if (node.IsScalar()) {
      characters += node.Scalar().size();
      if (characters > limits.max_file_bytes)
        fail(node, "the " + what_ + "'s values add up to more than " + std::to_string(limits.max_file_bytes) +
                       " characters (counting every use of an alias)");
      return;
    }
    if (!node.IsMap() && !node.IsSequence()) return;
    if (limits.max_entries > 0 && node.size() > limits.max_entries)
      fail(node, "this " + std::string(node.IsMap() ? "mapping" : "list") + " has " + std::to_string(node.size()) +
                     " entries; at most " + std::to_string(limits.max_entries) + " are allowed" +
                     limits.entries_advice);
    if (node.IsSequence()) {
      for (const auto& item : node) walk(item, depth + 1);
      return;
    }
    std::map<std::string, YAML::Mark> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) fail(kv.first, "a key must be a plain name, not a list or a mapping");
      const std::string& key = kv.first.Scalar();
      const auto [it, fresh] = seen.emplace(key, kv.first.Mark());
      if (!fresh)
        fail(kv.first, "key " + quote(key) + " is given twice (first at line " + std::to_string(it->second.line + 1) +
                           ")");
      walk(kv.first, depth + 1);
      walk(kv.second, depth + 1);
    }
  };
  walk(root_, 1);
}

void Document::check_keys(const YAML::Node& map, const std::string& what, const std::set<std::string>& allowed,
                          const std::set<std::string>& required) const {
  if (!map.IsMap()) fail(map, what + " must be a mapping (KEY: value)");
  const std::vector<std::string> names(allowed.begin(), allowed.end());
  for (const auto& kv : map) {
    const std::string& key = kv.first.Scalar();
    if (!allowed.count(key)) fail(kv.first, "unknown key " + quote(key) + " in " + what + hint(key, names));
  }
  for (const auto& key : required) require(map, key, what);
}

YAML::Node Document::require(const YAML::Node& map, const std::string& key, const std::string& what) const {
  if (!map.IsMap()) fail(map, what + " must be a mapping (KEY: value)");
  if (!map[key]) fail(map, what + " has no " + quote(key));
  return map[key];
}

std::string Document::scalar(const YAML::Node& node, const std::string& what) const {
  if (!node.IsDefined() || node.IsNull()) fail(node, what + " is empty; expected a value");
  if (!node.IsScalar()) fail(node, what + " must be a single value");
  return node.Scalar();
}

NumberResult Document::evaluate(const YAML::Node& node, const std::string& what) const {
  const std::string text = scalar(node, what);
  const NumberResult r = evaluate_number(text);
  if (r.problem) fail(node, number_message(text, what, *r.problem), r.problem->offset);
  return r;
}

double Document::number(const YAML::Node& node, const std::string& what, double bare_scale) const {
  const NumberResult r = evaluate(node, what);
  return r.unit ? r.value : r.value * bare_scale;
}

bool Document::boolean(const YAML::Node& node, const std::string& what) const {
  const std::string s = scalar(node, what);
  if (s == "true" || s == "yes") return true;
  if (s == "false" || s == "no") return false;
  fail(node, what + " must be true or false, got " + quote(s));
}

}  // namespace biodyn::input
