// Numbers as every biodyn input writes them (model, problem, schedule and
// sweep files, the command line): a plain number, or arithmetic on numbers
// with the constants pi and deg (= pi/180) and the functions model files
// know: "1.5", "90 deg", "90deg", "pi/2", "2 pi", "-45*deg", "sqrt(2)/2".
// A trailing "deg" turns the whole value into radians ("pi/4 deg" is
// pi/4 * pi/180). One implementation, so that a value means the same
// wherever it is written (docs/model-format.md, "Numbers").
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace biodyn::input {

/// Why a text is not a finite number: the offset of the offending character
/// in the text and a short reason ("division by zero", ...).
struct NumberProblem {
  size_t offset = 0;
  std::string reason;
};

/// The value of `text`, or why it has none. Evaluated in extended precision
/// and rounded once, so "90 deg" is the double nearest pi/2.
struct NumberResult {
  double value = 0.0;
  std::optional<NumberProblem> problem;
  bool unit = false;  ///< the text names pi or deg: an angle in rad already (--degrees leaves it alone)
};
NumberResult evaluate_number(std::string_view text);

/// "WHAT: 'TEXT' is not a finite number (REASON)", the one wording for a bad number.
std::string number_message(std::string_view text, const std::string& what, const NumberProblem& problem);

/// The value of `text`; a biodyn::Error with number_message() when it has none.
double parse_number(std::string_view text, const std::string& what);

/// Removes a trailing "deg" unit ("90 deg", "90deg", "(a + b) deg"; not the
/// end of a longer name such as "xdeg") and trailing blanks; true if there
/// was one. The generator uses it for its symbolic expressions too.
bool strip_degrees(std::string& text);

}  // namespace biodyn::input
