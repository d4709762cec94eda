// User-facing errors of the runtime: one line a person can act on (which
// model, coordinate, value, and what was expected).
//
// Two forms reach the user (cli/main.cpp prints them):
//   FILE:LINE:COL: error: MESSAGE   a FileError, about a place in an input file
//   biodyn: error: MESSAGE          any other Error
// Text echoed from an input goes through quote(), so a message stays one
// line of printable characters however the input looks.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>

namespace biodyn {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Control characters escaped (\n, \t, \r, \\xHH; DEL and the C1 range of
/// UTF-8 too), so that text from an input file or the command line can never
/// break a message over lines or send escape sequences to a terminal.
inline std::string escape_control(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    // C1 controls in UTF-8 are 0xC2 0x80..0x9F.
    const bool c1 = c == 0xC2 && i + 1 < text.size() && static_cast<unsigned char>(text[i + 1]) >= 0x80 &&
                    static_cast<unsigned char>(text[i + 1]) <= 0x9F;
    if (c == '\n') out += "\\n";
    else if (c == '\t') out += "\\t";
    else if (c == '\r') out += "\\r";
    else if (c < 0x20 || c == 0x7F || c1) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c1 ? static_cast<unsigned char>(text[++i]) : c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

/// 'text' for a message: escaped, and cut to about `limit` characters
/// ("..." and the full length added) when longer.
inline std::string quote(std::string_view text, size_t limit = 60) {
  // Appended piece by piece: "'" + std::string&& makes GCC 12 warn falsely (-Wrestrict).
  std::string out = "'";
  if (text.size() <= limit) return out.append(escape_control(text)).append("'");
  size_t cut = limit;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;  // not inside a UTF-8 character
  return out.append(escape_control(text.substr(0, cut)))
      .append("...' (")
      .append(std::to_string(text.size()))
      .append(" characters)");
}

/// An error at a place in an input file; what() is the whole line
/// "FILE:LINE:COL: error: MESSAGE" (line and column from 1).
class FileError : public Error {
 public:
  FileError(const std::string& path, long line, long column, const std::string& message)
      : Error(escape_control(path) + ":" + std::to_string(line) + ":" + std::to_string(column) + ": error: " +
              message) {}
  /// A line already in that form, such as biodyn-gen's (passed on as it is).
  explicit FileError(const std::string& formatted_line) : Error(formatted_line) {}
};

}  // namespace biodyn
