// Compiled into the registry library (biodyn::models), beside the table it
// searches, so static linking needs no particular library order.
#include "biodyn/registry.hpp"

#include <string>
#include <vector>

#include "biodyn/error.hpp"
#include "biodyn/input/suggest.hpp"
#include "biodyn/load_model.hpp"

namespace biodyn {

const ModelInfo& find_model(std::string_view name) {
  if (is_model_file(name)) return load_model_info(std::string(name));
  std::vector<std::string> known;
  for (const ModelInfo* m : registered_models()) {
    check_kernel_abi(*m);
    if (name == m->name) return *m;
    known.emplace_back(m->name);
  }
  throw Error("unknown model " + quote(name) + input::hint(name, known) +
              " (biodyn models lists them; or a model file: a path ending in .yaml)");
}

}  // namespace biodyn
