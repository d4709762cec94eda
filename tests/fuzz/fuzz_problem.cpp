// libFuzzer target: the optimal-control problem-file reader
// (optimize/src/problem_file.cpp) on arbitrary text, against the models of
// the build.
#include <cstdint>
#include <exception>
#include <string>

#include "biodyn/error.hpp"
#include "biodyn/problem_file.hpp"
#include "biodyn/registry.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = biodyn::fuzz::input_file(data, size, ".yaml");
  try {
    (void)biodyn::read_problem_file(path, biodyn::find_model);
  } catch (const biodyn::Error& e) {
    if (biodyn::fuzz::strict()) biodyn::fuzz::check_message(e.what(), path, "the problem-file reader");
  } catch (const std::exception& e) {
    if (biodyn::fuzz::strict()) biodyn::fuzz::library_exception(e.what(), "the problem-file reader");
  }
  return 0;
}
