// The models linked into this program, found by name, and model files.
#pragma once

#include <span>
#include <string_view>

#include "biodyn/model_info.hpp"

namespace biodyn {

/// Every model of the build (defined by the registry that
/// biodyn_model_registry() makes).
std::span<const ModelInfo* const> registered_models();

/// The model called `name`, or, when `name` is a model file (a path ending in
/// .yaml or .yml, or with a '/'), that file's model loaded at run time
/// (biodyn/load_model.hpp); throws biodyn::Error listing the known models.
/// Checks each registered model's kernel ABI version.
const ModelInfo& find_model(std::string_view name);

}  // namespace biodyn
