#include "derivatives.hpp"

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <sstream>
#include <set>
#include <unordered_map>

namespace biodyn::gen {
namespace {

using GiNaC::ex;
using Sparse = std::map<size_t, ex>;  // variable index -> derivative

// `program` with every let and output broken into elementary operations
// (one sum, product, power or function of leaves each), the subexpressions
// that GiNaC shares (or that are equal) computed once. Differentiating a
// let then costs a constant, where differentiating a large tree in each of
// its symbols costs its size times their number.
class Flattener {
 public:
  Flattener(Program& out, std::string prefix) : out_(out), prefix_(std::move(prefix)) {}

  // `e` with its operands replaced by leaves.
  ex rebuild(const ex& e) {
    if (GiNaC::is_a<GiNaC::add>(e)) {
      GiNaC::exvector terms;
      for (const ex& t : in_structural_order(e)) terms.push_back(term(t));
      return GiNaC::add(terms);
    }
    if (GiNaC::is_a<GiNaC::mul>(e)) {
      GiNaC::exvector factors;
      for (const ex& f : in_structural_order(e)) factors.push_back(factor(f));
      return GiNaC::mul(factors);
    }
    if (GiNaC::is_a<GiNaC::power>(e)) return factor(e);
    struct Operands : GiNaC::map_function {
      Flattener& flat;
      explicit Operands(Flattener& f) : flat(f) {}
      ex operator()(const ex& x) override { return flat(x); }
    } operands(*this);
    return e.map(operands);  // a function of flattened arguments
  }

  // A leaf (symbol or number), or a number times a leaf, that stands for `e`.
  ex operator()(const ex& e) {
    if (is_leaf(e)) return e;
    if (auto it = cache_.find(e); it != cache_.end()) return it->second;
    ex body = rebuild(e);
    if (!is_leaf(body) && !scaled_leaf(body)) {
      // A product's number stays with its reader, whichever sign GiNaC chose.
      ex sign = 1;
      if (GiNaC::is_a<GiNaC::mul>(body) && GiNaC::is_a<GiNaC::numeric>(body.op(body.nops() - 1))) {
        sign = body.op(body.nops() - 1);
        body = body / sign;
      } else if (GiNaC::is_a<GiNaC::add>(body)) {
        const ex negated = -body;
        if (structural_hash(negated) < structural_hash(body)) {
          body = negated;
          sign = -1;
        }
      }
      if (auto it = cache_.find(body); it != cache_.end()) {
        body = sign * it->second;
      } else {
        GiNaC::symbol s(prefix_ + "_" + std::to_string(next_++));
        out_.lets.emplace_back(s, body);
        cache_.emplace(body, s);
        hash_.emplace(s, structural_hash(body));  // a let hashes as its body, not its name
        body = sign * s;
      }
    }
    cache_.emplace(e, body);
    return body;
  }

 private:
  static bool is_leaf(const ex& e) { return GiNaC::is_a<GiNaC::symbol>(e) || GiNaC::is_a<GiNaC::numeric>(e); }
  static bool scaled_leaf(const ex& e) {
    return GiNaC::is_a<GiNaC::mul>(e) && e.nops() == 2 && is_leaf(e.op(0)) && GiNaC::is_a<GiNaC::numeric>(e.op(1));
  }
  // A term of a sum: its numeric coefficient stays in the sum.
  ex term(const ex& t) {
    if (GiNaC::is_a<GiNaC::mul>(t) && GiNaC::is_a<GiNaC::numeric>(t.op(t.nops() - 1))) {
      const ex c = t.op(t.nops() - 1);
      return c * (*this)(t / c);
    }
    return (*this)(t);
  }
  // A factor of a product: a numeric power stays in the product.
  ex factor(const ex& f) {
    if (GiNaC::is_a<GiNaC::power>(f)) {
      const ex exponent = f.op(1);
      return GiNaC::pow((*this)(f.op(0)), GiNaC::is_a<GiNaC::numeric>(exponent) ? exponent : (*this)(exponent));
    }
    return (*this)(f);
  }

  // The operands of a sum or product in an order that does not depend on
  // GiNaC's (which follows addresses, so changes from run to run): the lets
  // are then made, and numbered, in the same order in every run.
  GiNaC::exvector in_structural_order(const ex& e) {
    GiNaC::exvector ops(e.begin(), e.end());
    std::vector<std::pair<uint64_t, size_t>> keys;
    for (size_t i = 0; i < ops.size(); ++i) keys.emplace_back(structural_hash(ops[i]), i);
    std::sort(keys.begin(), keys.end());
    GiNaC::exvector out;
    for (const auto& [key, i] : keys) out.push_back(ops[i]);
    return out;
  }
  // A hash of the structure of `e` from symbol names and printed numbers,
  // with the operands of sums and products taken as sets.
  uint64_t structural_hash(const ex& e) {
    if (auto it = hash_.find(e); it != hash_.end()) return it->second;
    auto mix = [](uint64_t h, uint64_t v) { return (h ^ v) * 0x100000001b3ULL + (h >> 29); };
    uint64_t h = 0xcbf29ce484222325ULL;
    if (GiNaC::is_a<GiNaC::symbol>(e)) {
      h = mix(h, std::hash<std::string>()(GiNaC::ex_to<GiNaC::symbol>(e).get_name()));
    } else if (GiNaC::is_a<GiNaC::numeric>(e)) {
      std::ostringstream text;
      text << e;
      h = mix(h + 1, std::hash<std::string>()(text.str()));
    } else {
      const bool unordered = GiNaC::is_a<GiNaC::add>(e) || GiNaC::is_a<GiNaC::mul>(e);
      std::vector<uint64_t> children;
      for (size_t i = 0; i < e.nops(); ++i) children.push_back(structural_hash(e.op(i)));
      if (unordered) std::sort(children.begin(), children.end());
      h = mix(h, GiNaC::is_a<GiNaC::add>(e) ? 2 : GiNaC::is_a<GiNaC::mul>(e) ? 3 : GiNaC::is_a<GiNaC::power>(e) ? 4 : 5);
      if (GiNaC::is_a<GiNaC::function>(e))
        h = mix(h, std::hash<std::string>()(GiNaC::ex_to<GiNaC::function>(e).get_name()));
      for (uint64_t c : children) h = mix(h, c);
    }
    hash_.emplace(e, h);
    return h;
  }

  struct Hash {
    size_t operator()(const ex& e) const { return e.gethash(); }
  };
  std::unordered_map<ex, uint64_t, Hash, GiNaC::ex_is_equal> hash_;
  Program& out_;
  std::string prefix_;
  std::unordered_map<ex, ex, Hash, GiNaC::ex_is_equal> cache_;
  size_t next_ = 0;
};

Program flatten(const Program& program, const std::string& prefix) {
  Program out;
  Flattener flat(out, prefix);
  for (const auto& [s, e] : program.lets) {
    const ex body = flat.rebuild(e);
    out.lets.emplace_back(s, body);
  }
  for (const ex& o : program.outputs) out.outputs.push_back(flat.rebuild(o));

  // The lets in an order, and the new ones under names, that do not depend
  // on GiNaC's term order: by depth, then by a hash of their structure in
  // which a let stands for its own hash.
  const size_t n = out.lets.size();
  std::map<ex, size_t, GiNaC::ex_is_less> index;
  for (size_t k = 0; k < n; ++k) index[out.lets[k].first] = k;
  std::vector<uint64_t> key(n);
  std::vector<int> level(n, 0);
  auto mix = [](uint64_t h, uint64_t v) { return (h ^ v) * 0x100000001b3ULL + (h >> 29); };
  std::function<uint64_t(const ex&, int&)> hash = [&](const ex& e, int& depth) -> uint64_t {
    uint64_t h = 0xcbf29ce484222325ULL;
    if (GiNaC::is_a<GiNaC::symbol>(e)) {
      if (auto it = index.find(e); it != index.end()) {
        depth = std::max(depth, level[it->second] + 1);
        return key[it->second];
      }
      return mix(h, std::hash<std::string>()(GiNaC::ex_to<GiNaC::symbol>(e).get_name()));
    }
    if (GiNaC::is_a<GiNaC::numeric>(e)) {
      std::ostringstream text;
      text << e;
      return mix(h + 1, std::hash<std::string>()(text.str()));
    }
    std::vector<uint64_t> children;
    for (size_t i = 0; i < e.nops(); ++i) children.push_back(hash(e.op(i), depth));
    if (GiNaC::is_a<GiNaC::add>(e) || GiNaC::is_a<GiNaC::mul>(e)) std::sort(children.begin(), children.end());
    h = mix(h, GiNaC::is_a<GiNaC::add>(e) ? 2 : GiNaC::is_a<GiNaC::mul>(e) ? 3 : GiNaC::is_a<GiNaC::power>(e) ? 4 : 5);
    if (GiNaC::is_a<GiNaC::function>(e)) h = mix(h, std::hash<std::string>()(GiNaC::ex_to<GiNaC::function>(e).get_name()));
    for (uint64_t c : children) h = mix(h, c);
    return h;
  };
  for (size_t k = 0; k < n; ++k) {
    int depth = 0;
    key[k] = hash(out.lets[k].second, depth);
    level[k] = depth;
    if (GiNaC::ex_to<GiNaC::symbol>(out.lets[k].first).get_name().rfind(prefix + "_", 0) != 0)  // a let of the input
      key[k] = mix(key[k], std::hash<std::string>()(GiNaC::ex_to<GiNaC::symbol>(out.lets[k].first).get_name()));
  }
  std::vector<size_t> order(n);
  for (size_t k = 0; k < n; ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return level[a] != level[b] ? level[a] < level[b] : key[a] < key[b]; });
  Program sorted;
  sorted.outputs = out.outputs;
  size_t next = 0;
  for (size_t k : order) {
    sorted.lets.push_back(out.lets[k]);
    GiNaC::symbol& s = sorted.lets.back().first;
    if (s.get_name().rfind(prefix + "_", 0) == 0) s.set_name(prefix + "_" + std::to_string(next++));
  }
  return sorted;
}


// Whether a derivative is written where it is used instead of being named:
// a leaf always; with `small`, also one operation on at most two leaves
// (the emitter shares it). Measured on pendulum_chain_20: the Jacobian is
// 26% smaller after CSE with small derivatives inlined, the Hessian 13%
// larger (a sum scaled by a number is distributed by GiNaC).
bool inline_derivative(const ex& d, bool small) {
  auto leaf = [](const ex& e) { return GiNaC::is_a<GiNaC::symbol>(e) || GiNaC::is_a<GiNaC::numeric>(e); };
  if (leaf(d)) return true;
  if (!small || d.nops() > 2) return false;
  for (size_t i = 0; i < d.nops(); ++i)
    if (!leaf(d.op(i))) return false;
  return true;
}

}  // namespace

std::vector<ex> symbols_of(const ex& e) {
  std::set<ex, GiNaC::ex_is_less> out;
  for (GiNaC::const_preorder_iterator it = e.preorder_begin(); it != e.preorder_end(); ++it)
    if (GiNaC::is_a<GiNaC::symbol>(*it)) out.insert(*it);
  return {out.begin(), out.end()};
}

namespace {

// Forward mode over a flattened program (see differentiate).
ProgramJacobian forward(const Program& program, const std::vector<GiNaC::symbol>& variables, const std::string& prefix,
                        bool inline_small) {
  std::map<ex, size_t, GiNaC::ex_is_less> variable_index, let_index;
  for (size_t j = 0; j < variables.size(); ++j) variable_index[variables[j]] = j;
  for (size_t k = 0; k < program.lets.size(); ++k) let_index[program.lets[k].first] = k;

  // Total derivative of e: partial derivatives in the variables, plus the
  // chain rule through the lets it reads.
  std::vector<Sparse> let_derivatives(program.lets.size());
  auto total = [&](const ex& e) {
    Sparse out;
    for (const ex& s : symbols_of(e)) {
      const GiNaC::symbol& sym = GiNaC::ex_to<GiNaC::symbol>(s);
      if (auto v = variable_index.find(s); v != variable_index.end()) {
        out[v->second] += e.diff(sym);
      } else if (auto l = let_index.find(s); l != let_index.end()) {
        const Sparse& inner = let_derivatives[l->second];
        if (inner.empty()) continue;
        const ex outer = e.diff(sym);
        if (outer.is_zero()) continue;
        for (const auto& [j, d] : inner) out[j] += outer * d;
      }
    }
    for (auto it = out.begin(); it != out.end();) it = it->second.is_zero() ? out.erase(it) : std::next(it);
    return out;
  };

  ProgramJacobian result;
  result.program.lets = program.lets;
  for (size_t k = 0; k < program.lets.size(); ++k) {
    for (auto& [j, d] : total(program.lets[k].second)) {
      if (inline_derivative(d, inline_small)) {
        let_derivatives[k][j] = d;
        continue;
      }
      GiNaC::symbol s(prefix + "_" + std::to_string(k) + "_" + std::to_string(j));
      result.program.lets.emplace_back(s, d);
      let_derivatives[k][j] = s;
    }
  }
  for (const ex& o : program.outputs) {
    std::vector<ex> row(variables.size(), 0);
    for (auto& [j, d] : total(o)) row[j] = d;
    result.jacobian.push_back(std::move(row));
  }
  return result;
}

}  // namespace

ProgramJacobian differentiate(const Program& program, const std::vector<GiNaC::symbol>& variables,
                              const std::string& prefix) {
  return forward(flatten(program, prefix + "f"), variables, prefix, true);
}

Program gradient_program(const Program& program, const std::vector<ex>& weights, const std::vector<GiNaC::symbol>& variables,
                         const std::string& prefix) {
  std::map<ex, size_t, GiNaC::ex_is_less> variable_index, let_index;
  for (size_t j = 0; j < variables.size(); ++j) variable_index[variables[j]] = j;
  for (size_t k = 0; k < program.lets.size(); ++k) let_index[program.lets[k].first] = k;

  // The terms of each let's adjoint and of each gradient entry, collected
  // from the consumers (later lets and the outputs) before the let is reached.
  std::vector<std::vector<ex>> let_terms(program.lets.size()), gradient_terms(variables.size());
  auto propagate = [&](const ex& e, const ex& adjoint) {
    for (const ex& s : symbols_of(e)) {
      const auto v = variable_index.find(s);
      const auto l = v == variable_index.end() ? let_index.find(s) : let_index.end();
      if (v == variable_index.end() && l == let_index.end()) continue;  // a parameter or a multiplier
      const ex partial = e.diff(GiNaC::ex_to<GiNaC::symbol>(s));
      if (partial.is_zero()) continue;
      (v != variable_index.end() ? gradient_terms[v->second] : let_terms[l->second]).push_back(adjoint * partial);
    }
  };
  for (size_t k = 0; k < program.outputs.size() && k < weights.size(); ++k)
    if (!weights[k].is_zero()) propagate(program.outputs[k], weights[k]);

  Program out;
  out.lets = program.lets;
  for (size_t k = program.lets.size(); k-- > 0;) {
    if (let_terms[k].empty()) continue;  // the weighted sum does not read this let
    ex adjoint = GiNaC::add(GiNaC::exvector(let_terms[k].begin(), let_terms[k].end()));
    let_terms[k].clear();
    if (adjoint.is_zero()) continue;
    if (!GiNaC::is_a<GiNaC::numeric>(adjoint) && !GiNaC::is_a<GiNaC::symbol>(adjoint)) {
      GiNaC::symbol s(prefix + "_" + std::to_string(k));
      out.lets.emplace_back(s, adjoint);
      adjoint = s;
    }
    propagate(program.lets[k].second, adjoint);
  }
  for (auto& terms : gradient_terms) out.outputs.push_back(GiNaC::add(GiNaC::exvector(terms.begin(), terms.end())));
  return out;
}

ProgramHessian weighted_hessian(const Program& program, const std::vector<ex>& weights,
                                const std::vector<GiNaC::symbol>& variables, const std::string& prefix) {
  const Program gradient = gradient_program(flatten(program, prefix + "f"), weights, variables, prefix + "a");
  const ProgramJacobian d = forward(gradient, variables, prefix, false);
  ProgramHessian out;
  out.program = d.program;
  for (size_t i = 0; i < variables.size(); ++i)
    for (size_t j = 0; j <= i; ++j)
      if (!d.jacobian[j][i].is_zero()) {  // d/dz_i of the gradient's entry j
        out.values.push_back(d.jacobian[j][i]);
        out.pattern.emplace_back(static_cast<int>(i), static_cast<int>(j));
      }
  return out;
}

}  // namespace biodyn::gen
