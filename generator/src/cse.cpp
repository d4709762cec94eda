#include "cse.hpp"

#include <cmath>
#include <cstdio>
#include <functional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace biodyn::gen {
namespace {

using GiNaC::ex;

using ExCount = std::unordered_map<ex, int, std::hash<ex>, GiNaC::ex_is_equal>;
using ExText = std::unordered_map<ex, std::string, std::hash<ex>, GiNaC::ex_is_equal>;
using ExCost = std::unordered_map<ex, double, std::hash<ex>, GiNaC::ex_is_equal>;

bool is_leaf(const ex& e) {
  return GiNaC::is_a<GiNaC::symbol>(e) || GiNaC::is_a<GiNaC::numeric>(e) || GiNaC::is_a<GiNaC::constant>(e);
}

// A double literal that reads back to the same value.
std::string literal(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  // Shortest form that round-trips, for readable output.
  for (int digits = 1; digits < 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) {
      s = buf;
      break;
    }
  }
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

double numeric_double(const ex& e) { return GiNaC::ex_to<GiNaC::numeric>(e).to_double(); }

bool is_integer(const ex& e) { return GiNaC::is_a<GiNaC::numeric>(e) && GiNaC::ex_to<GiNaC::numeric>(e).is_integer(); }

// Operations to evaluate the node itself, its operands given.
double own_operations(const ex& e) {
  if (is_leaf(e)) return 0;
  if (GiNaC::is_a<GiNaC::add>(e) || GiNaC::is_a<GiNaC::mul>(e)) return static_cast<double>(e.nops()) - 1;
  if (GiNaC::is_a<GiNaC::power>(e)) {
    const ex n = e.op(1);
    if (is_integer(n)) {
      const long k = std::labs(GiNaC::ex_to<GiNaC::numeric>(n).to_long());
      return (k <= 4 ? static_cast<double>(k - 1) : 1.0) + (n.info(GiNaC::info_flags::negative) ? 1 : 0);
    }
    return 1;
  }
  return 1;  // a function call
}

bool is_negative_term(const ex& e) {
  if (GiNaC::is_a<GiNaC::numeric>(e)) return numeric_double(e) < 0;
  if (GiNaC::is_a<GiNaC::mul>(e)) {
    const ex c = e.op(e.nops() - 1);
    return GiNaC::is_a<GiNaC::numeric>(c) && numeric_double(c) < 0;
  }
  return false;
}

std::string cpp_function(const std::string& name) {
  static const std::map<std::string, std::string> table = {
      {"sin", "std::sin"},   {"cos", "std::cos"},   {"tan", "std::tan"},   {"asin", "std::asin"},
      {"acos", "std::acos"}, {"atan", "std::atan"}, {"atan2", "std::atan2"}, {"exp", "std::exp"},
      {"log", "std::log"},   {"abs", "std::abs"},   {"sinh", "std::sinh"}, {"cosh", "std::cosh"},
      {"tanh", "std::tanh"}};
  auto it = table.find(name);
  if (it == table.end()) throw std::runtime_error("no C++ equivalent for the function '" + name + "'");
  return it->second;
}

// Precedence of a printed expression: 0 sum or negation, 1 product, 2 atom.
struct Text {
  std::string s;
  int precedence;
};

class Printer {
 public:
  Printer(const std::map<ex, std::string, GiNaC::ex_is_less>& names, std::ostringstream& code)
      : names_(names), code_(code) {}

  void count_uses(const ex& e) {
    if (is_leaf(e)) return;
    if (uses_[e]++ > 0) return;
    for (size_t i = 0; i < e.nops(); ++i) count_uses(e.op(i));
  }

  // Printed as an operand that needs at least `precedence`.
  std::string operand(const ex& e, int precedence) {
    Text t = print(e);
    return t.precedence >= precedence ? t.s : "(" + t.s + ")";
  }

  Text print(const ex& e) {
    if (GiNaC::is_a<GiNaC::symbol>(e)) {
      auto it = names_.find(e);
      if (it == names_.end()) throw std::logic_error("unnamed symbol " + GiNaC::ex_to<GiNaC::symbol>(e).get_name());
      return {it->second, 2};
    }
    if (GiNaC::is_a<GiNaC::numeric>(e)) {
      const double v = numeric_double(e);
      return {literal(v), v < 0 ? 0 : 2};
    }
    if (GiNaC::is_a<GiNaC::constant>(e)) return {literal(GiNaC::ex_to<GiNaC::numeric>(GiNaC::evalf(e)).to_double()), 2};
    if (auto it = temps_.find(e); it != temps_.end()) return {it->second, 2};

    Text t = print_composite(e);
    ops_ += own_operations(e);
    auto u = uses_.find(e);
    if (u != uses_.end() && u->second >= 2) {
      const std::string name = "w" + std::to_string(next_temp_++);
      code_ << "  const double " << name << " = " << t.s << ";\n";
      temps_[e] = name;
      return {name, 2};
    }
    return t;
  }

  // A temporary for `e` even when it is used once (the base of x*x).
  std::string atom(const ex& e) {
    Text t = print(e);
    if (t.precedence == 2) return t.s;
    const std::string name = "w" + std::to_string(next_temp_++);
    code_ << "  const double " << name << " = " << t.s << ";\n";
    temps_[e] = name;
    return name;
  }

  double operations() const { return ops_; }

 private:
  Text print_composite(const ex& e) {
    if (GiNaC::is_a<GiNaC::add>(e)) {
      std::string s;
      for (size_t i = 0; i < e.nops(); ++i) {
        const ex term = e.op(i);
        const bool shared = temps_.count(term) || (uses_.count(term) && uses_.at(term) >= 2);
        if (i > 0 && !shared && is_negative_term(term)) {
          s += " - " + operand(-term, 1);
        } else {
          Text t = print(term);
          s += (i > 0 ? (t.s[0] == '-' ? " + (" + t.s + ")" : " + " + t.s) : t.s);
        }
      }
      return {s, 0};
    }
    if (GiNaC::is_a<GiNaC::mul>(e)) {
      double coefficient = 1.0;
      std::vector<ex> numerator, denominator;
      for (size_t i = 0; i < e.nops(); ++i) {
        const ex f = e.op(i);
        if (GiNaC::is_a<GiNaC::numeric>(f)) {
          coefficient *= numeric_double(f);
        } else if (GiNaC::is_a<GiNaC::power>(f) && GiNaC::is_a<GiNaC::numeric>(f.op(1)) &&
                   f.op(1).info(GiNaC::info_flags::negative)) {
          denominator.push_back(GiNaC::pow(f.op(0), -f.op(1)));
        } else {
          numerator.push_back(f);
        }
      }
      std::string s;
      const double magnitude = std::abs(coefficient);
      if (magnitude != 1.0) s = literal(magnitude);
      for (const ex& f : numerator) s += (s.empty() ? "" : " * ") + operand(f, 1);
      if (s.empty()) s = "1.0";
      if (!denominator.empty()) {
        std::string d;
        for (const ex& f : denominator) d += (d.empty() ? "" : " * ") + operand(f, 1);
        s += " / " + (denominator.size() == 1 && print_is_atom(denominator[0]) ? d : "(" + d + ")");
      }
      if (coefficient < 0) return {"-" + s, 0};
      return {s, 1};
    }
    if (GiNaC::is_a<GiNaC::power>(e)) {
      const ex base = e.op(0), exponent = e.op(1);
      if (is_integer(exponent)) {
        const long n = GiNaC::ex_to<GiNaC::numeric>(exponent).to_long();
        const long k = std::labs(n);
        std::string s;
        if (k <= 4) {
          const std::string b = atom(base);
          for (long i = 0; i < k; ++i) s += (i ? " * " : "") + b;
        } else {
          s = "std::pow(" + print(base).s + ", " + std::to_string(k) + ".0)";
        }
        if (n < 0) return {"1.0 / " + (k == 1 || k > 4 ? s : "(" + s + ")"), 1};
        return {s, k == 1 || k > 4 ? 2 : 1};
      }
      const double x = GiNaC::is_a<GiNaC::numeric>(exponent) ? numeric_double(exponent) : NAN;
      if (x == 0.5) return {"std::sqrt(" + print(base).s + ")", 2};
      if (x == -0.5) return {"1.0 / std::sqrt(" + print(base).s + ")", 1};
      return {"std::pow(" + print(base).s + ", " + print(exponent).s + ")", 2};
    }
    if (GiNaC::is_a<GiNaC::function>(e)) {
      std::string s = cpp_function(GiNaC::ex_to<GiNaC::function>(e).get_name()) + "(";
      for (size_t i = 0; i < e.nops(); ++i) s += (i ? ", " : "") + print(e.op(i)).s;
      return {s + ")", 2};
    }
    std::ostringstream os;
    os << e;
    throw std::runtime_error("cannot emit the expression " + os.str());
  }

  bool print_is_atom(const ex& e) const {
    return is_leaf(e) || temps_.count(e) || GiNaC::is_a<GiNaC::function>(e);
  }

  const std::map<ex, std::string, GiNaC::ex_is_less>& names_;
  std::ostringstream& code_;
  ExCount uses_;
  ExText temps_;
  int next_temp_ = 0;
  double ops_ = 0;
};

double tree_cost(const ex& e, ExCost& memo, const std::map<ex, ex, GiNaC::ex_is_less>& lets) {
  if (GiNaC::is_a<GiNaC::symbol>(e)) {
    auto it = lets.find(e);
    return it == lets.end() ? 0 : tree_cost(it->second, memo, lets);
  }
  if (is_leaf(e)) return 0;
  if (auto it = memo.find(e); it != memo.end()) return it->second;
  double c = own_operations(e);
  for (size_t i = 0; i < e.nops(); ++i) c += tree_cost(e.op(i), memo, lets);
  memo[e] = c;
  return c;
}

}  // namespace

double tree_operations(const ex& e) {
  ExCost memo;
  return tree_cost(e, memo, {});
}

EmittedBody emit_body(const Program& program, const std::map<ex, std::string, GiNaC::ex_is_less>& free_names) {
  // Which lets the outputs need, transitively.
  std::map<ex, size_t, GiNaC::ex_is_less> let_index;
  std::map<ex, ex, GiNaC::ex_is_less> let_definition;
  for (size_t k = 0; k < program.lets.size(); ++k) {
    let_index[program.lets[k].first] = k;
    let_definition[program.lets[k].first] = program.lets[k].second;
  }
  std::vector<bool> needed(program.lets.size(), false);
  std::set<ex, GiNaC::ex_is_less> visited;
  std::function<void(const ex&)> mark = [&](const ex& e) {
    if (!visited.insert(e).second) return;
    if (GiNaC::is_a<GiNaC::symbol>(e)) {
      auto it = let_index.find(e);
      if (it != let_index.end() && !needed[it->second]) {
        needed[it->second] = true;
        mark(program.lets[it->second].second);
      }
      return;
    }
    for (size_t i = 0; i < e.nops(); ++i) mark(e.op(i));
  };
  for (const ex& o : program.outputs) mark(o);

  std::map<ex, std::string, GiNaC::ex_is_less> names = free_names;
  for (size_t k = 0; k < program.lets.size(); ++k)
    if (needed[k]) names[program.lets[k].first] = GiNaC::ex_to<GiNaC::symbol>(program.lets[k].first).get_name();

  std::ostringstream code;
  Printer printer(names, code);
  for (size_t k = 0; k < program.lets.size(); ++k)
    if (needed[k]) printer.count_uses(program.lets[k].second);
  for (const ex& o : program.outputs) printer.count_uses(o);

  EmittedBody out;
  ExCost memo;
  for (const ex& o : program.outputs) out.ops_before_cse += tree_cost(o, memo, let_definition);

  for (size_t k = 0; k < program.lets.size(); ++k) {
    if (!needed[k]) continue;
    const std::string value = printer.print(program.lets[k].second).s;
    code << "  const double " << names[program.lets[k].first] << " = " << value << ";\n";
  }
  for (size_t k = 0; k < program.outputs.size(); ++k) {
    const std::string value = printer.print(program.outputs[k]).s;
    code << "  out[" << k << "] = " << value << ";\n";
  }
  out.code = code.str();
  out.ops_after_cse = printer.operations();
  return out;
}

}  // namespace biodyn::gen
