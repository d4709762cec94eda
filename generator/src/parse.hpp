// Stage 1: read a model file (YAML) into a validated Model. Every user error
// throws ModelError with a "file:line:col: error: ..." message.
#pragma once

#include <string>

#include "model.hpp"

namespace biodyn::gen {

/// Reads and validates the model file at `path`. The returned model's
/// dependent-coordinate guesses are refined by Newton so that the reference
/// configuration closes every loop.
Model parse_model_file(const std::string& path);

/// The same, from text already in memory; `path` is used in messages only.
Model parse_model_text(const std::string& text, const std::string& path);

}  // namespace biodyn::gen
