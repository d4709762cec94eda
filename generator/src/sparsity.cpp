#include "sparsity.hpp"

#include <functional>
#include <numeric>
#include <sstream>

namespace biodyn::gen {
namespace {

Pattern pattern_of(const GiNaC::matrix& m) {
  Pattern p{static_cast<int>(m.rows()), static_cast<int>(m.cols()), {}};
  p.nonzero.resize(static_cast<size_t>(p.rows) * p.cols);
  for (int j = 0; j < p.cols; ++j)
    for (int i = 0; i < p.rows; ++i) p.nonzero[static_cast<size_t>(j) * p.rows + i] = !m(i, j).is_zero();
  return p;
}

Pattern product(const Pattern& a, const Pattern& b, bool transpose_a = false) {
  const int rows = transpose_a ? a.cols : a.rows, inner = transpose_a ? a.rows : a.cols;
  Pattern c{rows, b.cols, std::vector<bool>(static_cast<size_t>(rows) * b.cols, false)};
  for (int j = 0; j < b.cols; ++j)
    for (int k = 0; k < inner; ++k) {
      if (!b.at(k, j)) continue;
      for (int i = 0; i < rows; ++i)
        if (transpose_a ? a.at(k, i) : a.at(i, k)) c.nonzero[static_cast<size_t>(j) * rows + i] = true;
    }
  return c;
}

void emit_pattern(std::ostringstream& s, const std::string& name, const Pattern& p) {
  std::vector<int> start{0}, rows;
  for (int j = 0; j < p.cols; ++j) {
    for (int i = 0; i < p.rows; ++i)
      if (p.at(i, j)) rows.push_back(i);
    start.push_back(static_cast<int>(rows.size()));
  }
  s << "const int k" << name << "Start[] = {";
  for (size_t k = 0; k < start.size(); ++k) s << (k ? ", " : "") << start[k];
  s << "};\nconst int k" << name << "Row[] = {";
  for (size_t k = 0; k < rows.size(); ++k) s << (k ? ", " : "") << rows[k];
  s << (rows.empty() ? "-1" : "") << "};\n";
}

}  // namespace

Sparsity sparsity_of(const Model& model, const Dynamics& d) {
  const auto ind = model.independent();
  const auto dep = model.dependent();
  const int nd = static_cast<int>(dep.size()), ni = static_cast<int>(ind.size()), nq = nd + ni;
  Sparsity s;
  s.mass_matrix = pattern_of(d.mass_matrix);
  s.constraint_jacobian = pattern_of(d.constraint_jacobian);
  const Pattern& jac = s.constraint_jacobian;

  // Coupled blocks of J_dep: connected components of its bipartite graph
  // (constraints, dependent coordinates), as eliminate.cpp inverts them.
  std::vector<int> parent(2 * nd);
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> find = [&](int x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
  for (int r = 0; r < nd; ++r)
    for (int c = 0; c < nd; ++c)
      if (jac.at(r, dep[c])) parent[find(r)] = find(nd + c);
  std::vector<int> block_size(2 * nd, 0);
  for (int c = 0; c < nd; ++c) s.largest_dependent_block = std::max(s.largest_dependent_block, ++block_size[find(nd + c)]);

  // A(c, j) != 0 when a constraint of c's block involves independent j.
  s.velocity_map = {nd, ni, std::vector<bool>(static_cast<size_t>(nd) * ni, false)};
  for (int c = 0; c < nd; ++c)
    for (int r = 0; r < nd; ++r) {
      if (find(r) != find(nd + c)) continue;
      for (int j = 0; j < ni; ++j)
        if (jac.at(r, ind[j])) s.velocity_map.nonzero[static_cast<size_t>(j) * nd + c] = true;
    }
  // N = [I; A] in coordinate order, M_r = N^T M N.
  Pattern basis{nq, ni, std::vector<bool>(static_cast<size_t>(nq) * ni, false)};
  for (int j = 0; j < ni; ++j) {
    basis.nonzero[static_cast<size_t>(j) * nq + ind[j]] = true;
    for (int c = 0; c < nd; ++c)
      if (s.velocity_map.at(c, j)) basis.nonzero[static_cast<size_t>(j) * nq + dep[c]] = true;
  }
  s.reduced_mass_matrix = product(basis, product(s.mass_matrix, basis), true);
  return s;
}

std::string emit_sparsity(const Sparsity& sp, bool reduced_kernels) {
  std::ostringstream s;
  const std::pair<const char*, const Pattern*> patterns[] = {{"MassPattern", &sp.mass_matrix},
                                                            {"JacobianPattern", &sp.constraint_jacobian},
                                                            {"VelocityMapPattern", &sp.velocity_map},
                                                            {"ReducedMassPattern", &sp.reduced_mass_matrix}};
  for (const auto& [name, p] : patterns) emit_pattern(s, name, *p);
  auto entry = [&](const char* name, const Pattern& p) {
    size_t nnz = 0;
    for (bool b : p.nonzero) nnz += b;
    s << "    {" << p.rows << ", " << p.cols << ", " << nnz << ", k" << name << "Start, k" << name << "Row},\n";
  };
  s << "const biodyn::SparsityInfo kSparsity = {\n";
  for (const auto& [name, p] : patterns) entry(name, *p);
  s << "    " << sp.largest_dependent_block << ", " << (reduced_kernels ? "true" : "false") << ",\n};\n";
  return s.str();
}

}  // namespace biodyn::gen
