#include "derivatives.hpp"

#include <map>
#include <set>

namespace biodyn::gen {
namespace {

using GiNaC::ex;
using Sparse = std::map<size_t, ex>;  // variable index -> derivative

}  // namespace

std::vector<ex> symbols_of(const ex& e) {
  std::set<ex, GiNaC::ex_is_less> out;
  for (GiNaC::const_preorder_iterator it = e.preorder_begin(); it != e.preorder_end(); ++it)
    if (GiNaC::is_a<GiNaC::symbol>(*it)) out.insert(*it);
  return {out.begin(), out.end()};
}

ProgramJacobian differentiate(const Program& program, const std::vector<GiNaC::symbol>& variables,
                              const std::string& prefix) {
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
      if (GiNaC::is_a<GiNaC::numeric>(d) || GiNaC::is_a<GiNaC::symbol>(d)) {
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

}  // namespace biodyn::gen
