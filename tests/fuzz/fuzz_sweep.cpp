// libFuzzer target: the sweep-file reader (cli/sweep.cpp) on arbitrary text:
// reads and checks the file and expands its points, runs nothing.
#include <cstdint>
#include <exception>
#include <string>

#include "biodyn/error.hpp"
#include "cli.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = biodyn::fuzz::input_file(data, size, ".yaml");
  try {
    biodyn::cli::check_sweep_file(path);
  } catch (const biodyn::Error& e) {
    if (biodyn::fuzz::strict()) biodyn::fuzz::check_message(e.what(), path, "the sweep reader");
  } catch (const std::exception& e) {
    if (biodyn::fuzz::strict()) biodyn::fuzz::library_exception(e.what(), "the sweep reader");
  }
  return 0;
}
