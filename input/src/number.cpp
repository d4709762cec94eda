#include "biodyn/input/number.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>

#include "biodyn/error.hpp"

namespace biodyn::input {
namespace {

using Real = long double;
constexpr Real kPi = 3.141592653589793238462643383279502884L;
constexpr int kMaxDepth = 64;  // nested parentheses and signs (a bounded recursion)

// The functions a model file's expressions know (generator/src/parse.cpp).
const std::map<std::string, int>& functions() {
  static const std::map<std::string, int> arity = {
      {"sin", 1},  {"cos", 1},  {"tan", 1},  {"asin", 1}, {"acos", 1}, {"atan", 1}, {"atan2", 2},
      {"exp", 1},  {"log", 1},  {"sqrt", 1}, {"sinh", 1}, {"cosh", 1}, {"tanh", 1}, {"pow", 2}};
  return arity;
}

Real apply(const std::string& f, Real a, Real b) {
  if (f == "sin") return std::sin(a);
  if (f == "cos") return std::cos(a);
  if (f == "tan") return std::tan(a);
  if (f == "asin") return std::asin(a);
  if (f == "acos") return std::acos(a);
  if (f == "atan") return std::atan(a);
  if (f == "atan2") return std::atan2(a, b);
  if (f == "exp") return std::exp(a);
  if (f == "log") return std::log(a);
  if (f == "sqrt") return std::sqrt(a);
  if (f == "sinh") return std::sinh(a);
  if (f == "cosh") return std::cosh(a);
  if (f == "tanh") return std::tanh(a);
  return std::pow(a, b);
}

struct Failure {
  NumberProblem problem;
};

// expr := term {(+|-) term}; term := factor {(*|/) factor}; factor := sign
// factor | power; power := primary [^ factor]; primary := NUMBER [pi|deg] |
// pi | deg | FUNCTION(expr[, expr]) | (expr).
class Evaluator {
 public:
  explicit Evaluator(std::string_view text) : s_(text) {}
  bool unit() const { return unit_; }

  Real run() {
    const Real v = expr(0);
    skip();
    if (i_ < s_.size()) fail(i_, "unexpected '" + std::string(1, s_[i_]) + "'");
    return v;
  }

 private:
  [[noreturn]] void fail(size_t at, std::string reason) const { throw Failure{{at, std::move(reason)}}; }
  void skip() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool eat(char c) {
    skip();
    if (i_ < s_.size() && s_[i_] == c) return ++i_, true;
    return false;
  }
  void deeper(int depth) const {
    if (depth > kMaxDepth) fail(i_, "nested more than " + std::to_string(kMaxDepth) + " deep");
  }

  Real expr(int depth) {
    deeper(depth);
    Real v = term(depth);
    for (;;) {
      if (eat('+')) v += term(depth);
      else if (eat('-')) v -= term(depth);
      else return v;
    }
  }
  Real term(int depth) {
    Real v = factor(depth);
    for (;;) {
      if (eat('*')) {
        v *= factor(depth);
      } else if (eat('/')) {
        const size_t at = i_;
        const Real d = factor(depth);
        if (d == 0) fail(at, "division by zero");
        v /= d;
      } else {
        return v;
      }
    }
  }
  Real factor(int depth) {
    deeper(depth);
    if (eat('-')) return -factor(depth + 1);
    if (eat('+')) return factor(depth + 1);
    const Real base = primary(depth);
    if (eat('^')) {
      const size_t at = i_;
      const Real e = factor(depth + 1);
      if (base == 0 && e < 0) fail(at, "division by zero");
      return std::pow(base, e);
    }
    return base;
  }
  std::string name() {
    const size_t start = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_')) ++i_;
    return std::string(s_.substr(start, i_ - start));
  }
  // "2 pi", "90deg": a number times a constant.
  Real constant_after(Real v) {
    skip();
    const size_t save = i_;
    if (i_ < s_.size() && std::isalpha(static_cast<unsigned char>(s_[i_]))) {
      const std::string n = name();
      if (n == "pi") return unit_ = true, v * kPi;
      if (n == "deg") return unit_ = true, v * kPi / 180;
    }
    i_ = save;
    return v;
  }
  Real primary(int depth) {
    skip();
    if (i_ >= s_.size()) fail(i_, "a value is missing at the end");
    const size_t start = i_;
    const char c = s_[i_];
    if (std::isdigit(static_cast<unsigned char>(c)) ||
        (c == '.' && i_ + 1 < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_ + 1])))) {
      while (i_ < s_.size() && (std::isdigit(static_cast<unsigned char>(s_[i_])) || s_[i_] == '.')) ++i_;
      if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
        size_t k = i_ + 1;
        if (k < s_.size() && (s_[k] == '+' || s_[k] == '-')) ++k;
        if (k < s_.size() && std::isdigit(static_cast<unsigned char>(s_[k]))) {
          i_ = k;
          while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
        }
      }
      const std::string literal(s_.substr(start, i_ - start));
      char* end = nullptr;
      const Real v = std::strtold(literal.c_str(), &end);
      if (end != literal.c_str() + literal.size()) fail(start, "'" + literal + "' is not a number");
      if (!std::isfinite(static_cast<double>(v))) fail(start, "too large for a double");
      return constant_after(v);
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      const std::string n = name();
      if (n == "pi") return unit_ = true, kPi;
      if (n == "deg") return unit_ = true, kPi / 180;
      const auto f = functions().find(n);
      if (f == functions().end() || !eat('('))
        fail(start, "unknown name " + quote(n) + "; a number may use pi, deg and functions such as sqrt(2)");
      const Real a = expr(depth + 1);
      Real b = 0;
      if (f->second == 2) {
        if (!eat(',')) fail(i_, n + " takes 2 arguments");
        b = expr(depth + 1);
      }
      if (!eat(')')) fail(i_, f->second == 1 && s_.substr(i_, 1) == "," ? n + " takes 1 argument" : "')' is missing");
      if (n == "log" && a == 0) fail(start, "log(0)");
      return apply(n, a, b);
    }
    if (eat('(')) {
      const Real v = expr(depth + 1);
      if (!eat(')')) fail(i_, "')' is missing");
      return constant_after(v);
    }
    fail(start, "expected a number such as 1.5, 90 deg, pi/2 or 2 pi");
  }

  std::string_view s_;
  size_t i_ = 0;
  bool unit_ = false;
};

}  // namespace

bool strip_degrees(std::string& text) {
  size_t end = text.size();
  while (end > 0 && std::isspace(static_cast<unsigned char>(text[end - 1]))) --end;
  if (end < 4 || text.compare(end - 3, 3, "deg") != 0) return false;
  const unsigned char before = static_cast<unsigned char>(text[end - 4]);
  if (!(std::isspace(before) || std::isdigit(before) || before == '.' || before == ')')) return false;
  text.erase(end - 3);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  return true;
}

NumberResult evaluate_number(std::string_view text) {
  NumberResult r;
  std::string body(text);
  const bool degrees = strip_degrees(body);
  if (body.find_first_not_of(" \t\r\n") == std::string::npos) {
    r.problem = NumberProblem{0, "expected a number such as 1.5, 90 deg, pi/2 or 2 pi"};
    return r;
  }
  try {
    Evaluator evaluator(body);
    Real v = evaluator.run();
    if (degrees) v = v * kPi / 180;
    r.unit = degrees || evaluator.unit();
    const double d = static_cast<double>(v);
    if (std::isnan(d)) r.problem = NumberProblem{0, "not a real number"};
    else if (!std::isfinite(d)) r.problem = NumberProblem{0, "too large for a double"};
    else r.value = d;
  } catch (const Failure& f) {
    r.problem = f.problem;
  }
  return r;
}

std::string number_message(std::string_view text, const std::string& what, const NumberProblem& problem) {
  return what + ": " + quote(text) + " is not a finite number (" + problem.reason + ")";
}

double parse_number(std::string_view text, const std::string& what) {
  const NumberResult r = evaluate_number(text);
  if (r.problem) throw Error(number_message(text, what, *r.problem));
  return r.value;
}

}  // namespace biodyn::input
