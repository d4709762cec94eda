#include "eliminate.hpp"

#include "sparsity.hpp"

#include <functional>
#include <numeric>
#include <stdexcept>

namespace biodyn::gen {
namespace {

using GiNaC::ex;
using GiNaC::symbol;

// Names every nonzero entry of a symbolic matrix as a let of `program`, so
// later expressions refer to the entry instead of repeating it.
class Lets {
 public:
  explicit Lets(Program& program) : program_(program) {}

  // Returns a matrix of let symbols (or exact zeros) standing for `m`.
  // `symmetric` names only the upper triangle.
  GiNaC::matrix name(const GiNaC::matrix& m, const std::string& prefix, bool symmetric = false) {
    GiNaC::matrix out(m.rows(), m.cols());
    for (unsigned i = 0; i < m.rows(); ++i) {
      for (unsigned j = 0; j < m.cols(); ++j) {
        if (symmetric && j < i) {
          out(i, j) = out(j, i);
          continue;
        }
        out(i, j) = name(m(i, j), prefix + "_" + std::to_string(i) + (m.cols() > 1 ? "_" + std::to_string(j) : ""));
      }
    }
    return out;
  }

  ex name(const ex& e, const std::string& label) {
    if (e.is_zero() || GiNaC::is_a<GiNaC::numeric>(e)) return e;
    symbol s(label);
    program_.lets.emplace_back(s, e);
    return s;
  }

 private:
  Program& program_;
};

std::vector<ex> column_major(const GiNaC::matrix& m) {
  std::vector<ex> out;
  for (unsigned j = 0; j < m.cols(); ++j)
    for (unsigned i = 0; i < m.rows(); ++i) out.push_back(m(i, j));
  return out;
}

GiNaC::matrix minor_of(const GiNaC::matrix& m, unsigned row, unsigned col) {
  GiNaC::matrix out(m.rows() - 1, m.cols() - 1);
  for (unsigned i = 0, r = 0; i < m.rows(); ++i) {
    if (i == row) continue;
    for (unsigned j = 0, c = 0; j < m.cols(); ++j)
      if (j != col) out(r, c++) = m(i, j);
    ++r;
  }
  return out;
}

// The connected components of the structure of the (square, structurally
// nonsingular) dependent Jacobian: each is a square block that can be
// inverted on its own.
struct Block {
  std::vector<int> rows;     // constraint indices
  std::vector<int> columns;  // indices into the dependent coordinates
};

std::vector<Block> blocks_of(const GiNaC::matrix& dependent_jacobian) {
  const int n = static_cast<int>(dependent_jacobian.rows());
  std::vector<int> parent(2 * n);
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> find = [&](int x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (!dependent_jacobian(i, j).is_zero()) parent[find(i)] = find(n + j);
  std::vector<Block> blocks;
  std::vector<int> block_of_root(2 * n, -1);
  for (int k = 0; k < 2 * n; ++k) {
    const int root = find(k);
    if (block_of_root[root] < 0) {
      block_of_root[root] = static_cast<int>(blocks.size());
      blocks.emplace_back();
    }
    Block& b = blocks[block_of_root[root]];
    (k < n ? b.rows : b.columns).push_back(k < n ? k : k - n);
  }
  return blocks;
}

// det by Laplace expansion along the first row: a fixed structure, where
// GiNaC's matrix::inverse would normalise rational functions in an order that
// depends on its hash values.
ex cofactor_determinant(const GiNaC::matrix& m) {
  const unsigned k = m.rows();
  if (k == 1) return m(0, 0);
  ex det = 0;
  for (unsigned c = 0; c < k; ++c) {
    if (m(0, c).is_zero()) continue;
    det += ((c % 2) ? -1 : 1) * m(0, c) * cofactor_determinant(minor_of(m, 0, c));
  }
  return det;
}

// inverse = adj(m) / det(m), with det(m) named as a let.
GiNaC::matrix cofactor_inverse(const GiNaC::matrix& m, Lets& lets, const std::string& det_name) {
  const unsigned k = m.rows();
  const ex det = lets.name(cofactor_determinant(m), det_name);
  if (det.is_zero()) throw std::logic_error("structurally nonsingular block with a zero determinant");
  GiNaC::matrix inverse(k, k);
  if (k == 1) {
    inverse(0, 0) = 1 / det;
    return inverse;
  }
  for (unsigned i = 0; i < k; ++i)
    for (unsigned j = 0; j < k; ++j)
      inverse(i, j) = (((i + j) % 2) ? -1 : 1) * cofactor_determinant(minor_of(m, j, i)) / det;
  return inverse;
}

struct Partition {
  GiNaC::matrix velocity_map;  // A, nd x ni, of let symbols
  GiNaC::matrix bias;          // b, nd x 1, of let symbols
};

// Adds to `program` the lets that compute A (and b when `with_bias`) from
// the constraint Jacobian (and bias), block by block.
Partition partition(const Model& model, const Dynamics& d, Program& program, bool with_bias) {
  const auto ind = model.independent();
  const auto dep = model.dependent();
  const size_t nd = dep.size(), ni = ind.size();
  Lets lets(program);
  const GiNaC::matrix jacobian = lets.name(d.constraint_jacobian, "J");
  GiNaC::matrix gamma;
  if (with_bias) gamma = lets.name(d.constraint_bias, "gamma");

  GiNaC::matrix jac_dep(nd, nd), jac_ind(nd, ni);
  for (size_t r = 0; r < nd; ++r) {
    for (size_t j = 0; j < nd; ++j) jac_dep(r, j) = jacobian(r, dep[j]);
    for (size_t j = 0; j < ni; ++j) jac_ind(r, j) = jacobian(r, ind[j]);
  }
  GiNaC::matrix a(nd, ni), b(nd, 1);
  for (const Block& block : blocks_of(jac_dep)) {
    const size_t k = block.rows.size();
    if (k != block.columns.size()) throw std::logic_error("non-square block in a structurally nonsingular Jacobian");
    if (k > static_cast<size_t>(kMaxSymbolicBlock)) {
      throw std::runtime_error(model.file + ": error: a closed loop couples " + std::to_string(k) +
                               " dependent coordinates; the generator inverts blocks of at most " +
                               std::to_string(kMaxSymbolicBlock) + " symbolically");
    }
    GiNaC::matrix sub(k, k);
    for (size_t r = 0; r < k; ++r)
      for (size_t c = 0; c < k; ++c) sub(r, c) = jac_dep(block.rows[r], block.columns[c]);
    const GiNaC::matrix inverse = cofactor_inverse(sub, lets, "det_" + std::to_string(block.rows[0]));
    for (size_t c = 0; c < k; ++c) {
      const int row_of_a = block.columns[c];
      for (size_t j = 0; j < ni; ++j) {
        ex sum = 0;
        for (size_t r = 0; r < k; ++r) sum -= inverse(c, r) * jac_ind(block.rows[r], j);
        a(row_of_a, j) = sum;
      }
      if (with_bias) {
        ex sum = 0;
        for (size_t r = 0; r < k; ++r) sum += inverse(c, r) * gamma(block.rows[r], 0);
        b(row_of_a, 0) = sum;
      }
    }
  }
  Partition out{lets.name(a, "A"), GiNaC::matrix(nd, 1)};
  if (with_bias) out.bias = lets.name(b, "b");
  return out;
}

// N = [I; A] in coordinate order.
GiNaC::matrix velocity_basis(const Model& model, const GiNaC::matrix& a) {
  const auto ind = model.independent();
  const auto dep = model.dependent();
  GiNaC::matrix n(model.coordinates.size(), ind.size());
  for (size_t j = 0; j < ind.size(); ++j) n(ind[j], j) = 1;
  for (size_t r = 0; r < dep.size(); ++r)
    for (size_t j = 0; j < ind.size(); ++j) n(dep[r], j) = a(r, j);
  return n;
}

KernelProgram kernel(std::string name, std::string doc, int rows, int cols, const char* uses) {
  KernelProgram k;
  k.name = std::move(name);
  k.doc = std::move(doc);
  k.rows = rows;
  k.cols = cols;
  const std::string u = uses;
  k.uses_q = u.find("q") != std::string::npos;
  k.uses_qd = u.find("v") != std::string::npos;
  k.uses_qdd = u.find("a") != std::string::npos;
  k.uses_u = u.find("u") != std::string::npos;
  return k;
}

}  // namespace

std::vector<KernelProgram> build_kernels(const Model& model, const Dynamics& d) {
  const int nq = static_cast<int>(model.coordinates.size());
  const int ni = static_cast<int>(model.independent().size());
  const int nd = nq - ni;
  const int nu = static_cast<int>(model.inputs.size());
  const int ns = static_cast<int>(model.segments.size());
  std::vector<KernelProgram> out;

  auto direct = [&](std::string name, std::string doc, const GiNaC::matrix& m, const char* uses) {
    KernelProgram k = kernel(std::move(name), std::move(doc), m.rows(), m.cols(), uses);
    k.program.outputs = column_major(m);
    out.push_back(std::move(k));
  };
  direct("mass_matrix", "M, nq x nq, column-major", d.mass_matrix, "q");
  direct("forcing", "F, nq: gravity, velocity products and passive loads", d.forcing, "qv");
  direct("input_matrix", "B, nq x nu, column-major: generalised force per unit input", d.input_matrix, "q");
  direct("constraints", "phi, nd", d.constraints, "q");
  direct("constraint_jacobian", "J = dphi/dq, nd x nq, column-major", d.constraint_jacobian, "q");
  direct("constraint_bias", "gamma = -(dJ/dt) qd, nd, so that J qdd = gamma", d.constraint_bias, "qv");

  if (nd > 0 && sparsity_of(model, d).largest_dependent_block > kMaxSymbolicBlock) {
    // Large coupled loops: no symbolic reduction (the runtime reduces, or
    // solves the augmented system, numerically).
    for (const char* name :
         {"velocity_map", "acceleration_bias", "reduced_mass_matrix", "reduced_forcing", "reduced_input_matrix"}) {
      KernelProgram k = kernel(name, "computed by the runtime from the full kernels", 0, 0, "");
      k.absent = true;
      out.push_back(std::move(k));
    }
  } else if (nd == 0) {
    // No constraints: N = I, and the reduced kernels are the full ones.
    auto alias = [&](std::string name, std::string doc, int rows, int cols, const char* uses, const char* of) {
      KernelProgram k = kernel(std::move(name), std::move(doc), rows, cols, uses);
      k.alias_of = of;
      out.push_back(std::move(k));
    };
    alias("velocity_map", "A, nd x ni (empty: no constraints)", 0, ni, "q", "");
    alias("acceleration_bias", "b, nd (empty: no constraints)", 0, 1, "qv", "");
    alias("reduced_mass_matrix", "M_r = M, ni x ni, column-major (no constraints)", ni, ni, "q", "mass_matrix");
    alias("reduced_forcing", "F_r = F, ni (no constraints)", ni, 1, "qv", "forcing");
    alias("reduced_input_matrix", "B_r = B, ni x nu, column-major (no constraints)", ni, nu, "q", "input_matrix");
  } else {
  {
    KernelProgram k = kernel("velocity_map", "A, nd x ni, column-major: qd_dep = A qd_ind", nd, ni, "q");
    const Partition p = partition(model, d, k.program, false);
    k.program.outputs = column_major(p.velocity_map);
    out.push_back(std::move(k));
  }
  {
    KernelProgram k = kernel("acceleration_bias", "b, nd: qdd_dep = A qdd_ind + b", nd, 1, "qv");
    const Partition p = partition(model, d, k.program, true);
    k.program.outputs = column_major(p.bias);
    out.push_back(std::move(k));
  }
  {
    KernelProgram k = kernel("reduced_mass_matrix", "M_r = N^T M N, ni x ni, column-major", ni, ni, "q");
    const Partition p = partition(model, d, k.program, false);
    const GiNaC::matrix n = velocity_basis(model, p.velocity_map);
    const GiNaC::matrix m = Lets(k.program).name(d.mass_matrix, "M", true);
    k.program.outputs = column_major(n.transpose().mul(m).mul(n));
    out.push_back(std::move(k));
  }
  {
    KernelProgram k = kernel("reduced_forcing", "F_r = N^T (F - M b), ni", ni, 1, "qv");
    const Partition p = partition(model, d, k.program, true);
    const GiNaC::matrix n = velocity_basis(model, p.velocity_map);
    Lets lets(k.program);
    const GiNaC::matrix m = lets.name(d.mass_matrix, "M", true);
    const GiNaC::matrix f = lets.name(d.forcing, "F");
    GiNaC::matrix b_full(nq, 1);
    const auto dep = model.dependent();
    for (int r = 0; r < nd; ++r) b_full(dep[r], 0) = p.bias(r, 0);
    k.program.outputs = column_major(n.transpose().mul(f.sub(m.mul(b_full))));
    out.push_back(std::move(k));
  }
  {
    KernelProgram k = kernel("reduced_input_matrix", "B_r = N^T B, ni x nu, column-major", ni, nu, "q");
    const Partition p = partition(model, d, k.program, false);
    const GiNaC::matrix n = velocity_basis(model, p.velocity_map);
    const GiNaC::matrix b = Lets(k.program).name(d.input_matrix, "B");
    k.program.outputs = column_major(n.transpose().mul(b));
    out.push_back(std::move(k));
  }
  }
  {
    KernelProgram k = kernel("energy",
                             "[kinetic per segment (ns), potential per segment (ns), kinetic, potential, total], J",
                             2 * ns + 3, 1, "qv");
    Lets lets(k.program);
    ex kinetic = 0, potential = 0;
    std::vector<ex> t, v;
    for (int s = 0; s < ns; ++s) {
      t.push_back(lets.name(d.kinetic[s], "T_" + std::to_string(s)));
      kinetic += t.back();
    }
    for (int s = 0; s < ns; ++s) {
      v.push_back(lets.name(d.potential[s], "V_" + std::to_string(s)));
      potential += v.back();
    }
    k.program.outputs = t;
    k.program.outputs.insert(k.program.outputs.end(), v.begin(), v.end());
    k.program.outputs.push_back(kinetic);
    k.program.outputs.push_back(potential);
    k.program.outputs.push_back(kinetic + potential);
    out.push_back(std::move(k));
  }
  {
    KernelProgram k = kernel("outputs", "named outputs, in model order", static_cast<int>(model.outputs.size()), 1,
                             "qvau");
    for (const auto& o : model.outputs) k.program.outputs.push_back(o.expr);
    out.push_back(std::move(k));
  }
  {
    KernelProgram k = kernel("branch", "branch conditions, each > 0 on the intended branch",
                             static_cast<int>(model.branch.size()), 1, "q");
    for (const auto& b : model.branch) k.program.outputs.push_back(b.expr);
    out.push_back(std::move(k));
  }
  {
    KernelProgram k = kernel("points", "named points [x0, y0, x1, y1, ...], m", 2 * static_cast<int>(model.points.size()),
                             1, "q");
    for (const auto& p : model.points) {
      k.program.outputs.push_back(p.x);
      k.program.outputs.push_back(p.y);
    }
    out.push_back(std::move(k));
  }
  {
    KernelProgram k = kernel("passive_forces", "Q_p, nq: generalised forces of the passive loads (part of F)", nq, 1,
                             "qv");
    k.program.outputs = column_major(d.passive_forces);
    out.push_back(std::move(k));
  }
  {
    KernelProgram k = kernel("parameter_checks", "parameter checks, each > 0 for valid parameters",
                             static_cast<int>(model.checks.size()), 1, "");
    for (const auto& c : model.checks) k.program.outputs.push_back(c.expr);
    out.push_back(std::move(k));
  }
  return out;
}

}  // namespace biodyn::gen
