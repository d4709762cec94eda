// Compiled into the registry library (biodyn::models), beside the table it
// searches, so static linking needs no particular library order.
#include "biodyn/registry.hpp"

#include <string>

#include "biodyn/error.hpp"

namespace biodyn {

const ModelInfo& find_model(std::string_view name) {
  std::string known;
  for (const ModelInfo* m : registered_models()) {
    if (name == m->name) return *m;
    known += (known.empty() ? "" : ", ") + std::string(m->name);
  }
  throw Error("unknown model '" + std::string(name) + "'; known models: " + known);
}

}  // namespace biodyn
