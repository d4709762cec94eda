// The YAML input files the CLI reads (problem files, input schedules, sweep
// files): loading, the checks every such file gets, and errors located at a
// node. Model files are the generator's (generator/src/parse.cpp).
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>

#include "biodyn/error.hpp"

namespace biodyn {

/// Loads `path`, a `what` ("problem file", ...), and refuses, each with one
/// line FILE:LINE:COL: error: ..., a missing, unreadable or non-regular
/// file, malformed YAML, a key given twice in a mapping, a key that is not a
/// plain scalar, and more than 100000 nodes (aliases counted each time).
YAML::Node load_yaml_file(const std::string& path, const std::string& what);

/// FileError at the node's position in `path` (1:1 when it has none).
[[noreturn]] void fail_at(const std::string& path, const YAML::Node& node, const std::string& message);

/// Refuses every key of `map` not in `allowed`, listing those; `what` names
/// the mapping ("the problem", "solver", ...). Fails unless `map` is a map.
void check_keys(const std::string& path, const YAML::Node& map, const std::string& what,
                const std::set<std::string>& allowed);

}  // namespace biodyn
