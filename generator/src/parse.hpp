// Stage 1: read a model file (YAML) into a validated Model. Every user error
// throws ModelError with a "file:line:col: error: ..." message.
#pragma once

#include <string>

#include "model.hpp"

namespace biodyn::gen {

/// Limits checked before any work, so that every model file is read or
/// refused in bounded time and memory (and the recursive parsers never run
/// out of stack). The first three can be raised on biodyn-gen's command line.
struct ParseLimits {
  int max_expression_depth = 64;         ///< nested parentheses, unary signs and powers (--max-expression-depth)
  size_t max_expression_length = 4000;   ///< characters in one expression (--max-expression-length)
  size_t max_count = 5000;               ///< entries in one section: parameters, coordinates, ... (--max-count)
  size_t max_file_bytes = 16u << 20;     ///< the model file's size
  int max_yaml_depth = 32;               ///< nested YAML lists and mappings
  size_t max_yaml_nodes = 200000;        ///< YAML nodes, counting every use of an alias
  size_t max_name_length = 64;           ///< characters in a declared name
};

/// Reads and validates the model file at `path`. The returned model's
/// dependent-coordinate guesses are refined by Newton so that the reference
/// configuration closes every loop.
Model parse_model_file(const std::string& path, const ParseLimits& limits = {});

/// The same, from text already in memory; `path` is used in messages only.
Model parse_model_text(const std::string& text, const std::string& path, const ParseLimits& limits = {});

}  // namespace biodyn::gen
