// The models linked into this program, found by name.
#pragma once

#include <span>
#include <string_view>

#include "biodyn/model_info.hpp"

namespace biodyn {

/// Every model of the build (defined by the registry that
/// biodyn_model_registry() makes).
std::span<const ModelInfo* const> registered_models();

/// The model called `name`; throws biodyn::Error listing the known models.
const ModelInfo& find_model(std::string_view name);

}  // namespace biodyn
