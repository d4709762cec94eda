// What the fuzz targets share: the input as a file (the readers take a path)
// and the contract every rejection must keep. A rejection is fine; a crash,
// a sanitizer report, a hang or a message that breaks the contract is a
// finding (the target aborts, and scripts/fuzz.sh keeps the input).
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <regex>
#include <string>

namespace biodyn::fuzz {

/// The input written to a file of this process (reused for every input,
/// removed at exit), named with `extension`.
inline const std::string& input_file(const uint8_t* data, size_t size, const char* extension) {
  static const std::string path = [&] {
    const char* dir = std::getenv("TMPDIR");
    std::string p = std::string(dir && *dir ? dir : "/tmp") + "/biodyn_fuzz_" + std::to_string(getpid()) + extension;
    static std::string keep = p;
    std::atexit([] { std::remove(keep.c_str()); });
    return p;
  }();
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

/// BIODYN_FUZZ_STRICT=1: the readers of other layers (problem, schedule and
/// sweep files) must also reject with their own one-line message, never a
/// library's exception; without it only crashes and sanitizer reports count.
inline bool strict() {
  static const bool on = [] {
    const char* s = std::getenv("BIODYN_FUZZ_STRICT");
    return s && std::string(s) == "1";
  }();
  return on;
}

/// Aborts unless `message` is one line "PATH:LINE:COL: error: ...",
/// "PATH: error: ..." or "biodyn: error: ...".
inline void check_message(const std::string& message, const std::string& path, const char* kind) {
  // Appended, not "^" + std::string&& (GCC 12 warns falsely there, -Wrestrict).
  std::string located = "^";
  located.append(std::regex_replace(path, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)"))
      .append(R"((:[0-9]+(:[0-9]+)?)?: error: [^\n]+$)");
  if (std::regex_search(message, std::regex(located)) || std::regex_search(message, std::regex("^biodyn: error: [^\n]+$")))
    return;
  std::fprintf(stderr, "fuzz: %s broke the one-line message contract: %s\n", kind, message.c_str());
  std::abort();
}

/// Aborts: an exception other than biodyn::Error left a reader, so its
/// library's wording would reach the user.
[[noreturn]] inline void library_exception(const char* what, const char* kind) {
  std::fprintf(stderr, "fuzz: a library's exception left %s: %s\n", kind, what);
  std::abort();
}

}  // namespace biodyn::fuzz
