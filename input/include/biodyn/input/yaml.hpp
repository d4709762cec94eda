// Loading and checking the YAML input files (model, problem, schedule and
// sweep files): every file read or refused in bounded time and memory, and
// every error one line "FILE:LINE:COL: error: ..." (a biodyn::FileError).
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <vector>

#include "biodyn/error.hpp"
#include "biodyn/input/number.hpp"

namespace biodyn::input {

/// What a file may hold, checked before anything is read from it.
struct Limits {
  size_t max_file_bytes = 16u << 20;  ///< the file's size, and its values' characters in all
  int max_depth = 32;                 ///< nested lists and mappings
  size_t max_nodes = 200000;          ///< YAML values, every use of an alias counted
  size_t max_entries = 0;             ///< entries in one list or mapping (0: no limit)
  std::string entries_advice;         ///< appended to that message, e.g. " (raise --max-count)"
};

/// A YAML file read and checked: a missing, unreadable, oversized or
/// non-regular file, malformed YAML, a key that is not a plain scalar or is
/// given twice in its mapping, and the limits above are each refused.
class Document {
 public:
  /// Reads the file at `path`; `what` names it in messages ("problem file").
  static Document load(const std::string& path, const std::string& what, const Limits& limits = {});
  /// The same from text in memory; `path` is used in messages only.
  Document(std::string path, std::string text, std::string what, const Limits& limits = {});

  const YAML::Node& root() const { return root_; }
  const std::string& path() const { return path_; }
  const std::string& text() const { return text_; }

  /// A FileError at the node (1:1 when it has no position); `offset` counts
  /// characters into a scalar's value (quoted or folded over lines).
  [[noreturn]] void fail(const YAML::Node& node, const std::string& message, size_t offset = 0) const;
  [[noreturn]] void fail_at(long line, long column, const std::string& message) const;

  /// `map` must be a mapping whose keys are all in `allowed` (an unknown key
  /// gets the closest names) and which has every key in `required`
  /// ("WHAT has no 'KEY'"); `what` names the mapping ("the problem", ...).
  void check_keys(const YAML::Node& map, const std::string& what, const std::set<std::string>& allowed,
                  const std::set<std::string>& required = {}) const;

  /// map[key]; "WHAT has no 'KEY'" when it is missing.
  YAML::Node require(const YAML::Node& map, const std::string& key, const std::string& what) const;

  /// The node's text; it must be a single value (not empty, a list or a mapping).
  std::string scalar(const YAML::Node& node, const std::string& what) const;
  /// A number as input::evaluate_number() reads it, the error at the place it
  /// went wrong; a value written without pi or deg is multiplied by
  /// `bare_scale` (pi/180 where a file's angles are in degrees).
  double number(const YAML::Node& node, const std::string& what, double bare_scale = 1.0) const;
  /// The same, with whether the value names pi or deg (NumberResult::unit).
  NumberResult evaluate(const YAML::Node& node, const std::string& what) const;
  /// true/yes or false/no.
  bool boolean(const YAML::Node& node, const std::string& what) const;

 private:
  void parse(const Limits& limits);
  void check_tree(const Limits& limits) const;

  std::string path_, text_, what_;
  YAML::Node root_;
};

/// A FileError at the node's position in `path` (1:1 when it has none), for
/// code that holds a node but not its Document.
[[noreturn]] void fail_at(const std::string& path, const YAML::Node& node, const std::string& message);

}  // namespace biodyn::input
