#include "cse.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "model.hpp"

namespace biodyn::gen {
namespace {

using GiNaC::ex;

// ---------------------------------------------------------------------------
// A canonical expression DAG of our own.
//
// GiNaC orders the operands of sums and products by hash values derived from
// addresses, which change from run to run, and it picks between a sum and its
// negation (a - b or b - a) by that order too. Printing GiNaC's trees directly
// would give different bytes in every run. So expressions are first converted
// into this DAG, where every sum's terms are sorted by a structural key and
// its sign is normalised (first term positive, the sign moved to a numeric
// scale), and identical subexpressions are one node (hash-consing): CSE is
// then a matter of counting a node's uses.
// ---------------------------------------------------------------------------

enum class Kind { kSymbol, kNumber, kAdd, kMul, kPow, kFunction };

struct Node {
  Kind kind;
  std::string text{};            // symbol's C++ name, function name
  double value = 0;              // number; add: constant term; mul: coefficient; pow: numeric exponent
  bool symbolic_exponent = false;  // pow: children[1] is the exponent
  std::vector<int> children{};   // add: terms; mul: factors; pow: base (and exponent); function: arguments
  std::vector<double> scales{};  // add: coefficient of each term
  std::uint64_t key = 0;
};

std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  h ^= v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
  return h * 1099511628211ull;
}

std::uint64_t text_key(const std::string& t) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : t) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::uint64_t double_key(double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return mix(0x51ed, bits);
}

// A double literal that reads back to the same value, in its shortest form.
std::string literal(double v) {
  if (!std::isfinite(v)) throw NonFiniteConstant(non_finite_message(v));
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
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

bool is_integer_value(double v) { return v == std::floor(v) && std::abs(v) < 1e9; }

std::string cpp_function(const std::string& name) {
  static const std::map<std::string, std::string> table = {
      {"sin", "std::sin"},   {"cos", "std::cos"},   {"tan", "std::tan"},     {"asin", "std::asin"},
      {"acos", "std::acos"}, {"atan", "std::atan"}, {"atan2", "std::atan2"}, {"exp", "std::exp"},
      {"log", "std::log"},   {"sinh", "std::sinh"}, {"cosh", "std::cosh"},   {"tanh", "std::tanh"}};
  auto it = table.find(name);
  if (it == table.end()) throw std::runtime_error("no C++ equivalent for the function '" + name + "'");
  return it->second;
}

// A value as scale * node. Scales are exact rationals, so that products and
// sums of coefficients do not depend on the order GiNaC lists them in.
using GiNaC::numeric;
struct Scaled {
  numeric scale;
  int node;
};

double as_double(const numeric& n) { return n.to_double(); }

class Dag {
 public:
  explicit Dag(const std::map<ex, std::string, GiNaC::ex_is_less>& names) : names_(names) {}

  const Node& operator[](int id) const { return nodes_[id]; }

  Scaled convert(const ex& e) {
    if (auto it = memo_.find(e); it != memo_.end()) return it->second;
    const Scaled s = convert_uncached(e);
    memo_.emplace(e, s);
    return s;
  }

  // The node whose value is scale * node.
  int materialize(Scaled s) {
    if (s.scale == 1) return s.node;
    if (nodes_[s.node].kind == Kind::kNumber) return number(s.scale * exact_.at(s.node));
    Node m{Kind::kMul};
    if (nodes_[s.node].kind == Kind::kMul && nodes_[s.node].value == 1.0) {
      m.children = nodes_[s.node].children;
    } else {
      m.children = {s.node};
    }
    m.value = as_double(s.scale);
    return intern(std::move(m));
  }

  int number(const numeric& v) {
    Node n{Kind::kNumber};
    n.value = as_double(v);
    const int id = intern(std::move(n));
    exact_.emplace(id, v);
    return id;
  }

 private:
  int intern(Node n) {
    std::uint64_t h = mix(static_cast<std::uint64_t>(n.kind) + 1, text_key(n.text));
    h = mix(h, double_key(n.value));
    h = mix(h, n.symbolic_exponent ? 1 : 0);
    for (size_t i = 0; i < n.children.size(); ++i) {
      h = mix(h, nodes_[n.children[i]].key);
      if (i < n.scales.size()) h = mix(h, double_key(n.scales[i]));
    }
    n.key = h;
    auto& bucket = by_key_[h];
    for (int id : bucket) {
      const Node& o = nodes_[id];
      if (o.kind == n.kind && o.text == n.text && o.value == n.value && o.children == n.children &&
          o.scales == n.scales && o.symbolic_exponent == n.symbolic_exponent)
        return id;
    }
    nodes_.push_back(std::move(n));
    bucket.push_back(static_cast<int>(nodes_.size()) - 1);
    return bucket.back();
  }

  void sort_by_key(std::vector<int>& ids) const {
    std::sort(ids.begin(), ids.end(), [&](int a, int b) {
      return nodes_[a].key != nodes_[b].key ? nodes_[a].key < nodes_[b].key : a < b;
    });
  }

  Scaled convert_uncached(const ex& e) {
    if (GiNaC::is_a<GiNaC::symbol>(e)) {
      auto it = names_.find(e);
      if (it == names_.end()) throw std::logic_error("unnamed symbol " + GiNaC::ex_to<GiNaC::symbol>(e).get_name());
      Node n{Kind::kSymbol};
      n.text = it->second;
      return {1, intern(std::move(n))};
    }
    if (GiNaC::is_a<GiNaC::numeric>(e)) return {GiNaC::ex_to<numeric>(e), number(1)};
    if (GiNaC::is_a<GiNaC::constant>(e)) return {GiNaC::ex_to<numeric>(GiNaC::evalf(e)), number(1)};
    if (GiNaC::is_a<GiNaC::add>(e)) return convert_add(e);
    if (GiNaC::is_a<GiNaC::mul>(e)) return convert_mul(e);
    if (GiNaC::is_a<GiNaC::power>(e)) {
      numeric scale = 1;
      const int factor = power_factor(e, scale);
      return {scale, factor};
    }
    if (GiNaC::is_a<GiNaC::function>(e)) {
      Node n{Kind::kFunction};
      n.text = cpp_function(GiNaC::ex_to<GiNaC::function>(e).get_name());
      for (size_t i = 0; i < e.nops(); ++i) n.children.push_back(materialize(convert(e.op(i))));
      return {1, intern(std::move(n))};
    }
    std::ostringstream os;
    os << e;
    throw std::runtime_error("cannot emit the expression " + os.str());
  }

  Scaled convert_add(const ex& e) {
    numeric constant = 0;
    std::map<int, numeric> terms;  // node -> coefficient, merged
    for (size_t i = 0; i < e.nops(); ++i) {
      const Scaled t = convert(e.op(i));
      if (nodes_[t.node].kind == Kind::kNumber) {
        constant += t.scale * exact_.at(t.node);
      } else {
        terms[t.node] += t.scale;
      }
    }
    std::vector<int> ids;
    for (const auto& [id, c] : terms)
      if (!c.is_zero()) ids.push_back(id);
    if (ids.empty()) return {constant, number(1)};
    sort_by_key(ids);
    if (ids.size() == 1 && constant.is_zero()) return {terms[ids[0]], ids[0]};
    // Sign normalisation: the first term's coefficient is positive.
    const numeric sign = terms[ids[0]].is_negative() ? -1 : 1;
    Node n{Kind::kAdd};
    n.children = ids;
    for (int id : ids) n.scales.push_back(as_double(sign * terms[id]));
    n.value = as_double(sign * constant);
    return {sign, intern(std::move(n))};
  }

  Scaled convert_mul(const ex& e) {
    numeric scale = 1;
    std::map<int, int> count;  // factor node -> multiplicity (merged)
    for (size_t i = 0; i < e.nops(); ++i) {
      const ex f = e.op(i);
      if (GiNaC::is_a<GiNaC::numeric>(f)) {
        scale *= GiNaC::ex_to<numeric>(f);
        continue;
      }
      if (GiNaC::is_a<GiNaC::constant>(f)) {
        scale *= GiNaC::ex_to<numeric>(GiNaC::evalf(f));
        continue;
      }
      const int factor = GiNaC::is_a<GiNaC::power>(f) ? power_factor(f, scale) : [&] {
        const Scaled s = convert(f);
        scale *= s.scale;
        return s.node;
      }();
      if (nodes_[factor].kind == Kind::kNumber) {
        scale *= exact_.at(factor);
        continue;
      }
      count[factor] += 1;
    }
    std::vector<int> ids;
    for (const auto& [id, k] : count)
      for (int j = 0; j < k; ++j) ids.push_back(id);
    if (ids.empty()) return {scale, number(1)};
    if (ids.size() == 1) return {scale, ids[0]};
    sort_by_key(ids);
    Node n{Kind::kMul};
    n.children = ids;
    n.value = 1.0;
    return {scale, intern(std::move(n))};
  }

  // A power as one factor node; a sign or scale pulled out of its base goes
  // into `scale` when the exponent is an integer.
  int power_factor(const ex& e, numeric& scale) {
    const ex exponent = e.op(1);
    const Scaled base = convert(e.op(0));
    Node n{Kind::kPow};
    if (GiNaC::is_a<GiNaC::numeric>(exponent)) {
      const double k = numeric_double(exponent);
      if (is_integer_value(k)) {
        scale *= GiNaC::ex_to<numeric>(GiNaC::pow(base.scale, GiNaC::ex_to<numeric>(exponent)));
        n.children = {base.node};
      } else {
        n.children = {materialize(base)};
      }
      if (k == 1.0) return n.children[0];
      n.value = k;
    } else {
      n.children = {materialize(base), materialize(convert(exponent))};
      n.symbolic_exponent = true;
    }
    if (nodes_[n.children[0]].kind == Kind::kNumber && !n.symbolic_exponent) {
      const ex v = GiNaC::evalf(GiNaC::pow(exact_.at(n.children[0]), GiNaC::ex_to<numeric>(exponent)));
      return number(GiNaC::ex_to<numeric>(v));
    }
    return intern(std::move(n));
  }

  const std::map<ex, std::string, GiNaC::ex_is_less>& names_;
  std::vector<Node> nodes_;
  std::unordered_map<std::uint64_t, std::vector<int>> by_key_;
  std::unordered_map<ex, Scaled, std::hash<ex>, GiNaC::ex_is_equal> memo_;
  std::unordered_map<int, numeric> exact_;  // exact value of each number node
};

// Operations to evaluate a node, its operands given.
double own_operations(const Node& n) {
  switch (n.kind) {
    case Kind::kSymbol:
    case Kind::kNumber: return 0;
    case Kind::kAdd: {
      double ops = static_cast<double>(n.children.size()) - 1 + (n.value != 0.0 ? 1 : 0);
      for (double s : n.scales) ops += std::abs(s) != 1.0 ? 1 : 0;
      return ops;
    }
    case Kind::kMul: return static_cast<double>(n.children.size()) - 1 + (std::abs(n.value) != 1.0 ? 1 : 0);
    case Kind::kPow: {
      if (n.symbolic_exponent || !is_integer_value(n.value)) return 1;
      const double k = std::abs(n.value);
      return (k <= 4 ? k - 1 : 1) + (n.value < 0 ? 1 : 0);
    }
    case Kind::kFunction: return 1;
  }
  return 0;
}

// Precedence of printed text: 0 sum or negation, 1 product, 2 atom.
struct Text {
  std::string s;
  int precedence;
};

class Printer {
 public:
  Printer(const Dag& dag, std::ostringstream& code) : dag_(dag), code_(code) {}

  void count_uses(int id) {
    const Node& n = dag_[id];
    if (n.kind == Kind::kSymbol || n.kind == Kind::kNumber) return;
    if (uses_[id]++ > 0) return;
    for (int c : n.children) count_uses(c);
  }

  Text print(int id) {
    const Node& n = dag_[id];
    if (n.kind == Kind::kSymbol) return {n.text, 2};
    if (n.kind == Kind::kNumber) return {literal(n.value), n.value < 0 ? 0 : 2};
    if (auto it = temps_.find(id); it != temps_.end()) return {it->second, 2};
    Text t = print_composite(n);
    ops_ += own_operations(n);
    if (uses_[id] >= 2) return {make_temp(id, t.s), 2};
    return t;
  }

  double operations() const { return ops_; }

 private:
  std::string make_temp(int id, const std::string& value) {
    const std::string name = "w" + std::to_string(next_temp_++);
    code_ << "  const double " << name << " = " << value << ";\n";
    temps_[id] = name;
    return name;
  }

  std::string operand(int id, int precedence) {
    Text t = print(id);
    return t.precedence >= precedence ? t.s : "(" + t.s + ")";
  }

  // `b` as an atom (a temporary if needed), for b * b.
  std::string atom(int id) {
    Text t = print(id);
    return t.precedence == 2 ? t.s : make_temp(id, t.s);
  }

  // scale * term, the sign printed by the caller.
  std::string scaled(double magnitude, int id) {
    if (magnitude == 1.0) return operand(id, 0 + 1);
    return literal(magnitude) + " * " + operand(id, 1);
  }

  Text print_composite(const Node& n) {
    switch (n.kind) {
      case Kind::kAdd: {
        std::string s;
        for (size_t i = 0; i < n.children.size(); ++i) {
          const double c = n.scales[i];
          const std::string term = scaled(std::abs(c), n.children[i]);
          if (i == 0) s = (c < 0 ? "-" : "") + term;
          else s += (c < 0 ? " - " : " + ") + term;
        }
        if (n.value != 0.0) s += (n.value < 0 ? " - " : " + ") + literal(std::abs(n.value));
        return {s, 0};
      }
      case Kind::kMul: {
        std::vector<std::string> numerator, denominator;
        for (int c : n.children) {
          const Node& f = dag_[c];
          if (f.kind == Kind::kPow && !f.symbolic_exponent && f.value < 0) {
            denominator.push_back(inverse_factor(f));
          } else {
            numerator.push_back(operand(c, 1));
          }
        }
        std::string s;
        const double magnitude = std::abs(n.value);
        if (magnitude != 1.0) s = literal(magnitude);
        for (const auto& f : numerator) s += (s.empty() ? "" : " * ") + f;
        if (s.empty()) s = "1.0";
        if (!denominator.empty()) {
          std::string d;
          for (const auto& f : denominator) d += (d.empty() ? "" : " * ") + f;
          const bool atom = denominator.size() == 1 && d.find_first_of(" */") == std::string::npos;
          s += " / " + (atom ? d : "(" + d + ")");
        }
        if (n.value < 0) return {"-" + s, 0};
        return {s, 1};
      }
      case Kind::kPow: {
        const int base = n.children[0];
        if (n.symbolic_exponent)
          return {"std::pow(" + print(base).s + ", " + print(n.children[1]).s + ")", 2};
        const double k = n.value;
        if (is_integer_value(k)) {
          const std::string p = integer_power(base, std::abs(k));
          if (k < 0) return {"1.0 / " + (p.find(' ') == std::string::npos ? p : "(" + p + ")"), 1};
          return {p, p.find(' ') == std::string::npos ? 2 : 1};
        }
        if (k == 0.5) return {"std::sqrt(" + print(base).s + ")", 2};
        if (k == -0.5) return {"1.0 / std::sqrt(" + print(base).s + ")", 1};
        return {"std::pow(" + print(base).s + ", " + literal(k) + ")", 2};
      }
      case Kind::kFunction: {
        std::string s = n.text + "(";
        for (size_t i = 0; i < n.children.size(); ++i) s += (i ? ", " : "") + print(n.children[i]).s;
        return {s + ")", 2};
      }
      default: break;
    }
    throw std::logic_error("print_composite on a leaf");
  }

  std::string integer_power(int base, double k) {
    if (k > 4) return "std::pow(" + print(base).s + ", " + literal(k) + ")";
    const std::string b = atom(base);
    std::string s;
    for (int i = 0; i < static_cast<int>(k); ++i) s += (i ? " * " : "") + b;
    return s;
  }

  // The factor 1 / f of a power with a negative exponent, as a denominator.
  std::string inverse_factor(const Node& f) {
    const double k = -f.value;
    ops_ += own_operations(f) - 1;  // the division is counted by the product
    if (is_integer_value(k)) {
      const std::string p = integer_power(f.children[0], k);
      return p.find(' ') == std::string::npos ? p : "(" + p + ")";
    }
    if (k == 0.5) return "std::sqrt(" + print(f.children[0]).s + ")";
    return "std::pow(" + print(f.children[0]).s + ", " + literal(k) + ")";
  }

  const Dag& dag_;
  std::ostringstream& code_;
  std::unordered_map<int, int> uses_;
  std::unordered_map<int, std::string> temps_;
  int next_temp_ = 0;
  double ops_ = 0;
};

// Operations of a node evaluated as a tree (no sharing); `let_cost` gives the
// tree cost of the lets, by their names.
double tree_cost(const Dag& dag, int id, std::unordered_map<int, double>& memo,
                 const std::map<std::string, double>& let_cost) {
  const Node& n = dag[id];
  if (n.kind == Kind::kSymbol) {
    auto it = let_cost.find(n.text);
    return it == let_cost.end() ? 0 : it->second;
  }
  if (auto it = memo.find(id); it != memo.end()) return it->second;
  double c = own_operations(n);
  for (int child : n.children) c += tree_cost(dag, child, memo, let_cost);
  memo[id] = c;
  return c;
}

}  // namespace

double tree_operations(const ex& e) {
  std::map<ex, std::string, GiNaC::ex_is_less> names;
  for (GiNaC::const_preorder_iterator it = e.preorder_begin(); it != e.preorder_end(); ++it)
    if (GiNaC::is_a<GiNaC::symbol>(*it)) names[*it] = GiNaC::ex_to<GiNaC::symbol>(*it).get_name();
  Dag dag(names);
  std::unordered_map<int, double> memo;
  return tree_cost(dag, dag.materialize(dag.convert(e)), memo, {});
}

EmittedBody emit_body(const Program& program, const std::map<ex, std::string, GiNaC::ex_is_less>& free_names) {
  // Which lets the outputs need, transitively.
  std::map<ex, size_t, GiNaC::ex_is_less> let_index;
  for (size_t k = 0; k < program.lets.size(); ++k) let_index[program.lets[k].first] = k;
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

  Dag dag(names);
  std::vector<int> let_nodes(program.lets.size(), -1), output_nodes;
  for (size_t k = 0; k < program.lets.size(); ++k)
    if (needed[k]) let_nodes[k] = dag.materialize(dag.convert(program.lets[k].second));
  for (const ex& o : program.outputs) output_nodes.push_back(dag.materialize(dag.convert(o)));

  EmittedBody out;
  std::unordered_map<int, double> memo;
  std::map<std::string, double> let_cost;
  for (size_t k = 0; k < program.lets.size(); ++k)
    if (needed[k]) let_cost[names[program.lets[k].first]] = tree_cost(dag, let_nodes[k], memo, let_cost);
  for (int id : output_nodes) out.ops_before_cse += tree_cost(dag, id, memo, let_cost);

  std::ostringstream code;
  Printer printer(dag, code);
  for (int id : let_nodes)
    if (id >= 0) printer.count_uses(id);
  for (int id : output_nodes) printer.count_uses(id);
  for (size_t k = 0; k < program.lets.size(); ++k) {
    if (!needed[k]) continue;
    const std::string value = printer.print(let_nodes[k]).s;
    code << "  const double " << names[program.lets[k].first] << " = " << value << ";\n";
  }
  // Large sparse outputs (the full matrices of big models): zero everything
  // in a loop, then write the other entries, instead of one line per zero.
  size_t zeros = 0;
  for (const ex& o : program.outputs) zeros += o.is_zero();
  const bool zero_fill = zeros > 64;
  if (zero_fill) code << "  for (int k = 0; k < " << output_nodes.size() << "; ++k) out[k] = 0.0;\n";
  for (size_t k = 0; k < output_nodes.size(); ++k) {
    if (zero_fill && program.outputs[k].is_zero()) continue;
    const std::string value = printer.print(output_nodes[k]).s;
    code << "  out[" << k << "] = " << value << ";\n";
  }
  out.code = code.str();
  out.ops_after_cse = printer.operations();
  return out;
}

}  // namespace biodyn::gen
