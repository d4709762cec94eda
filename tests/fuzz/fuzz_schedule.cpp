// libFuzzer target: the input-schedule reader (runtime/src/schedule_file.cpp) on
// arbitrary text, for bicycle_1dof (the model of examples/inputs/).
#include <cstdint>
#include <exception>
#include <string>

#include "biodyn/error.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/schedule_file.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const biodyn::Model model(biodyn::find_model("bicycle_1dof"));
  const std::string& path = biodyn::fuzz::input_file(data, size, ".yaml");
  try {
    (void)biodyn::read_schedule_file(path, model);
  } catch (const biodyn::Error& e) {
    if (biodyn::fuzz::strict()) biodyn::fuzz::check_message(e.what(), path, "the schedule reader");
  } catch (const std::exception& e) {
    if (biodyn::fuzz::strict()) biodyn::fuzz::library_exception(e.what(), "the schedule reader");
  }
  return 0;
}
