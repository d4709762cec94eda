#include "eliminate.hpp"

#include <set>

#include "derivatives.hpp"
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
        std::string element = prefix + "_" + std::to_string(i);
        if (m.cols() > 1) element.append("_").append(std::to_string(j));
        out(i, j) = name(m(i, j), element);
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
// the constraint Jacobian (and bias), block by block. `bias_of` gives gamma
// once A is named (the fused kernel's gamma uses the dependent rates A qd_ind);
// by default it is the model's constraint bias.
Partition partition(const Model& model, const Dynamics& d, Program& program, bool with_bias,
                    const std::function<GiNaC::matrix(const GiNaC::matrix&)>& bias_of = nullptr) {
  const auto ind = model.independent();
  const auto dep = model.dependent();
  const size_t nd = dep.size(), ni = ind.size();
  Lets lets(program);
  const GiNaC::matrix jacobian = lets.name(d.constraint_jacobian, "J");

  GiNaC::matrix jac_dep(nd, nd), jac_ind(nd, ni);
  for (size_t r = 0; r < nd; ++r) {
    for (size_t j = 0; j < nd; ++j) jac_dep(r, j) = jacobian(r, dep[j]);
    for (size_t j = 0; j < ni; ++j) jac_ind(r, j) = jacobian(r, ind[j]);
  }
  struct Inverted {
    Block block;
    GiNaC::matrix inverse;
  };
  std::vector<Inverted> inverted;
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
      for (size_t j = 0; j < ni; ++j) {
        ex sum = 0;
        for (size_t r = 0; r < k; ++r) sum -= inverse(c, r) * jac_ind(block.rows[r], j);
        a(block.columns[c], j) = sum;
      }
    }
    inverted.push_back({block, inverse});
  }
  Partition out{lets.name(a, "A"), GiNaC::matrix(nd, 1)};
  if (!with_bias) return out;
  const GiNaC::matrix gamma = lets.name(bias_of ? bias_of(out.velocity_map) : d.constraint_bias, "gamma");
  for (const Inverted& inv : inverted) {
    const size_t k = inv.block.rows.size();
    for (size_t c = 0; c < k; ++c) {
      ex sum = 0;
      for (size_t r = 0; r < k; ++r) sum += inv.inverse(c, r) * gamma(inv.block.rows[r], 0);
      b(inv.block.columns[c], 0) = sum;
    }
  }
  out.bias = lets.name(b, "b");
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

// Everything one evaluation of the reduced dynamics needs, from q and the
// independent rates, in one program so the trigonometry and the dependent
// Jacobian are computed once (the simulator's right-hand side):
// [A (nd x ni), qd_dep = A qd_ind (nd), b (nd), M_r (ni x ni), F_r (ni),
//  B_r (ni x nu), qd . Q_p (1)], each column-major. The dependent rates in
// qd are not read: they are computed here.
KernelProgram fused_reduced_dynamics(const Model& model, const Dynamics& d) {
  const auto ind = model.independent();
  const auto dep = model.dependent();
  const int nq = static_cast<int>(model.coordinates.size());
  const int ni = static_cast<int>(ind.size()), nd = static_cast<int>(dep.size());
  const int nu = static_cast<int>(model.inputs.size());
  KernelProgram k = kernel("reduced_dynamics", "[A, qd_dep, b, M_r, F_r, B_r, qd . Q_p], each column-major",
                           nd * ni + 2 * nd + ni * ni + ni + ni * nu + 1, 1, "qv");
  Lets lets(k.program);
  // The dependent rates qd_dep = A qd_ind as lets; every later expression
  // uses them instead of the dependent entries of qd.
  GiNaC::exmap rates;
  GiNaC::matrix qd_dep(nd, 1), qd_full(nq, 1);
  for (int j = 0; j < ni; ++j) qd_full(ind[j], 0) = model.coordinates[ind[j]].qd;
  auto name_rates = [&](const GiNaC::matrix& a) {
    for (int r = 0; r < nd; ++r) {
      ex v = 0;
      for (int j = 0; j < ni; ++j) v += a(r, j) * model.coordinates[ind[j]].qd;
      qd_dep(r, 0) = lets.name(v, "qd_dep_" + std::to_string(r));
      qd_full(dep[r], 0) = qd_dep(r, 0);
      rates[model.coordinates[dep[r]].qd] = qd_dep(r, 0);
    }
  };
  auto with_rates = [&](const GiNaC::matrix& m) { return GiNaC::ex_to<GiNaC::matrix>(m.subs(rates)); };
  GiNaC::matrix a(nd, ni), b(nd, 1);
  if (nd > 0) {
    const Partition p = partition(model, d, k.program, true, [&](const GiNaC::matrix& named_a) {
      name_rates(named_a);
      return with_rates(d.constraint_bias);
    });
    a = p.velocity_map;
    b = p.bias;
  }
  const GiNaC::matrix n = velocity_basis(model, a);
  const GiNaC::matrix m = lets.name(d.mass_matrix, "M", true);
  const GiNaC::matrix f = lets.name(with_rates(d.forcing), "F");
  const GiNaC::matrix input = lets.name(d.input_matrix, "B");
  GiNaC::matrix b_full(nq, 1);
  for (int r = 0; r < nd; ++r) b_full(dep[r], 0) = b(r, 0);
  const GiNaC::matrix passive = with_rates(d.passive_forces);
  ex passive_power = 0;
  for (int i = 0; i < nq; ++i) passive_power += qd_full(i, 0) * passive(i, 0);
  for (const GiNaC::matrix& part : {a, qd_dep, b, GiNaC::matrix(n.transpose().mul(m).mul(n)),
                                    GiNaC::matrix(n.transpose().mul(f.sub(m.mul(b_full)))),
                                    GiNaC::matrix(n.transpose().mul(input))}) {
    const auto entries = column_major(part);
    k.program.outputs.insert(k.program.outputs.end(), entries.begin(), entries.end());
  }
  k.program.outputs.push_back(passive_power);
  return k;
}

// ----- Optimal-control kernels ----------------------------------------------
// Variables of one collocation point: z = [q (nq), qd_ind (ni), a = qdd_ind
// (ni), u (nu)]. The dependent rates are not variables: qd_dep = A qd_ind and
// qdd_dep = A a + b are computed inside the kernels, so every derivative is a
// plain partial derivative of a straight-line program.

std::vector<symbol> point_variables(const Model& model) {
  std::vector<symbol> z;
  for (const auto& c : model.coordinates) z.push_back(c.q);
  for (int i : model.independent()) z.push_back(model.coordinates[i].qd);
  for (int i : model.independent()) z.push_back(model.coordinates[i].qdd);
  for (const auto& u : model.inputs) z.push_back(u.symbol);
  return z;
}

// Rewrites `program` so that it reads the rates of the independent
// coordinates only: lets free of rates first, then qd_dep = A qd_ind, then the
// rate-dependent lets with qd_dep substituted (and the outputs too).
void reduce_rates(const Model& model, Program& program, const GiNaC::matrix& a) {
  const auto ind = model.independent();
  const auto dep = model.dependent();
  std::set<ex, GiNaC::ex_is_less> rate_symbols;
  for (const auto& c : model.coordinates) rate_symbols.insert(c.qd);
  std::vector<std::pair<symbol, ex>> free, rated;
  for (const auto& let : program.lets) {
    bool reads_rates = false;
    for (const ex& s : symbols_of(let.second)) reads_rates = reads_rates || rate_symbols.count(s);
    (reads_rates ? rated : free).push_back(let);
    if (reads_rates) rate_symbols.insert(let.first);
  }
  GiNaC::exmap subs;
  for (size_t r = 0; r < dep.size(); ++r) {
    ex v = 0;
    for (size_t j = 0; j < ind.size(); ++j) v += a(r, j) * model.coordinates[ind[j]].qd;
    symbol s("qd_dep_" + std::to_string(r));
    free.emplace_back(s, v);
    subs[model.coordinates[dep[r]].qd] = s;
  }
  for (auto& let : rated) free.emplace_back(let.first, let.second.subs(subs));
  program.lets = std::move(free);
  for (ex& o : program.outputs) o = o.subs(subs);
}

// The implicit reduced residual r = N^T (M qdd - F - B u), qdd = N a + b,
// which equals M_r a - F_r - B_r u.
Program residual_program(const Model& model, const Dynamics& d) {
  const auto ind = model.independent();
  const auto dep = model.dependent();
  const size_t nq = model.coordinates.size();
  Program program;
  // (GiNaC has no empty matrices; rows beyond nd are never read.)
  GiNaC::matrix velocity_map(std::max<size_t>(dep.size(), 1), ind.size()), bias(std::max<size_t>(dep.size(), 1), 1);
  if (!dep.empty()) {
    const Partition p = partition(model, d, program, true);
    velocity_map = p.velocity_map;
    bias = p.bias;
  }
  const GiNaC::matrix n = velocity_basis(model, velocity_map);
  Lets lets(program);
  const GiNaC::matrix m = lets.name(d.mass_matrix, "M", true);
  const GiNaC::matrix f = lets.name(d.forcing, "F");
  const GiNaC::matrix b = lets.name(d.input_matrix, "B");
  GiNaC::matrix acc(nq, 1);
  for (size_t i = 0; i < ind.size(); ++i) acc(ind[i], 0) = model.coordinates[ind[i]].qdd;
  for (size_t r = 0; r < dep.size(); ++r) {
    ex v = bias(r, 0);
    for (size_t j = 0; j < ind.size(); ++j) v += velocity_map(r, j) * model.coordinates[ind[j]].qdd;
    acc(dep[r], 0) = v;
  }
  acc = lets.name(acc, "acc");
  GiNaC::matrix u(model.inputs.size(), 1);
  for (size_t k = 0; k < model.inputs.size(); ++k) u(k, 0) = model.inputs[k].symbol;
  const GiNaC::matrix generalised = lets.name(m.mul(acc).sub(f).sub(b.mul(u)), "Q");
  program.outputs = column_major(n.transpose().mul(generalised));
  reduce_rates(model, program, velocity_map);
  return program;
}

// The model's outputs with qd_dep = A qd_ind and qdd_dep = A a + b.
Program reduced_output_program(const Model& model, const Dynamics& d) {
  const auto ind = model.independent();
  const auto dep = model.dependent();
  Program program;
  for (const auto& o : model.outputs) program.outputs.push_back(o.expr);
  if (dep.empty()) return program;
  const Partition p = partition(model, d, program, true);
  GiNaC::exmap subs;
  for (size_t r = 0; r < dep.size(); ++r) {
    ex v = p.bias(r, 0);
    for (size_t j = 0; j < ind.size(); ++j) v += p.velocity_map(r, j) * model.coordinates[ind[j]].qdd;
    symbol s("qdd_dep_" + std::to_string(r));
    program.lets.emplace_back(s, v);
    subs[model.coordinates[dep[r]].qdd] = s;
  }
  for (ex& o : program.outputs) o = o.subs(subs);
  reduce_rates(model, program, p.velocity_map);
  return program;
}

// Appends `name` (the program), `name`_jacobian (its nonzero partial
// derivatives in z, row by row) and `name`_hessian: the lower triangle of the
// second derivatives of sum_k lambda_k out_k + sum_j lambda_(n+j) extra_j.
void add_with_derivatives(std::vector<KernelProgram>& out, const Model& model, const Program& program,
                          const std::string& name, const std::string& doc, const std::string& jacobian_name,
                          const std::string& hessian_name, const std::vector<ex>& extra, const std::string& hessian_doc) {
  const std::vector<symbol> z = point_variables(model);
  const int rows = static_cast<int>(program.outputs.size());
  {
    KernelProgram k = kernel(name, doc, rows, 1, "qvau");
    k.program = program;
    out.push_back(std::move(k));
  }
  {
    const ProgramJacobian d = differentiate(program, z, "dz");
    KernelProgram k = kernel(jacobian_name, "nonzeros of d(" + name + ")/dz at (" + jacobian_name + "_rows, _cols)", 0,
                             1, "qvau");
    k.program.lets = d.program.lets;
    for (int i = 0; i < rows; ++i)
      for (size_t j = 0; j < z.size(); ++j)
        if (!d.jacobian[i][j].is_zero()) {
          k.program.outputs.push_back(d.jacobian[i][j]);
          k.pattern.emplace_back(i, static_cast<int>(j));
        }
    k.rows = static_cast<int>(k.pattern.size());
    k.pattern_name = jacobian_name;
    out.push_back(std::move(k));
  }
  {
    KernelProgram k = kernel(hessian_name, hessian_doc, 0, 1, "qvau");
    Program lagrangian = program;
    ex sum = 0;
    for (int i = 0; i < rows + static_cast<int>(extra.size()); ++i) {
      k.multipliers.emplace_back("lambda_" + std::to_string(i));
      sum += k.multipliers.back() * (i < rows ? program.outputs[i] : extra[i - rows]);
    }
    lagrangian.outputs = {sum};
    const ProgramJacobian first = differentiate(lagrangian, z, "gz");
    Program gradient = first.program;
    gradient.outputs = first.jacobian[0];
    const ProgramJacobian second = differentiate(gradient, z, "hz");
    k.program.lets = second.program.lets;
    for (size_t i = 0; i < z.size(); ++i)
      for (size_t j = 0; j <= i; ++j)
        if (!second.jacobian[j][i].is_zero()) {
          k.program.outputs.push_back(second.jacobian[j][i]);
          k.pattern.emplace_back(static_cast<int>(i), static_cast<int>(j));
        }
    k.rows = static_cast<int>(k.pattern.size());
    k.pattern_name = hessian_name;
    out.push_back(std::move(k));
  }
}

// The muscle kernels (models with a `muscles:` section): musculotendon
// lengths L(q), their rates dL/dt = (dL/dq) qd, the moment arms -dL/dq and
// the muscle parameters (functions of p), in the order of ModelInfo's
// muscle fields. The runtime turns them into tendon forces; the mechanics
// sees each through the B column of its input (conjugate -L).
void add_muscle_kernels(std::vector<KernelProgram>& out, const Model& model) {
  const int nq = static_cast<int>(model.coordinates.size());
  const int nm = static_cast<int>(model.muscles.size());
  KernelProgram lengths = kernel("muscle_lengths", "L, nm: musculotendon lengths, m", nm, 1, "q");
  KernelProgram velocities =
      kernel("muscle_velocities", "dL/dt = (dL/dq) qd, nm: lengthening velocities, m/s", nm, 1, "qv");
  KernelProgram arms = kernel("muscle_moment_arms",
                              "-dL/dq, nq x nm, column-major: moment arms (m per rad, 1 per m of the coordinate)",
                              nq, nm, "q");
  KernelProgram values = kernel("muscle_parameters",
                                "[F_max, l_opt, l_slack, alpha_opt, v_max, tau_act, tau_deact, k_T] per muscle, "
                                "8 x nm, column-major (N, m, m, rad, l_opt/s, s, s, 1)",
                                8, nm, "");
  for (const auto& m : model.muscles) {
    lengths.program.outputs.push_back(m.length);
    ex rate = 0;
    for (const auto& c : model.coordinates) {
      const ex d = GiNaC::diff(m.length, c.q);
      arms.program.outputs.push_back(-d);
      if (!d.is_zero()) rate += d * c.qd;
    }
    velocities.program.outputs.push_back(rate);
    for (const ex& v : {m.max_isometric_force, m.optimal_fiber_length, m.tendon_slack_length, m.pennation_angle,
                        m.max_contraction_velocity, m.activation_time, m.deactivation_time, m.tendon_stiffness})
      values.program.outputs.push_back(v);
  }
  for (KernelProgram* k : {&lengths, &velocities, &arms, &values}) out.push_back(std::move(*k));
}

}  // namespace

std::vector<KernelProgram> build_kernels(const Model& model, const Dynamics& d, OptimalControlKernels optimal_control) {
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
    const std::vector<Condition> checks = model.parameter_checks();
    KernelProgram k = kernel("parameter_checks", "parameter checks, each > 0 for valid parameters",
                             static_cast<int>(checks.size()), 1, "");
    for (const auto& c : checks) k.program.outputs.push_back(c.expr);
    out.push_back(std::move(k));
  }
  if (!model.muscles.empty()) add_muscle_kernels(out, model);
  // Large coupled loops have no symbolic reduction, so neither the fused
  // kernel nor the optimal-control kernels (which build on it).
  const bool symbolic = nd == 0 || sparsity_of(model, d).largest_dependent_block <= kMaxSymbolicBlock;
  if (symbolic) {
    out.push_back(fused_reduced_dynamics(model, d));
  } else {
    KernelProgram k = kernel("reduced_dynamics", "computed by the runtime from the full kernels", 0, 0, "");
    k.absent = true;
    out.push_back(std::move(k));
  }
  // Optimal control (appended, so the order of the kernels above is kept).
  if (!symbolic || optimal_control == OptimalControlKernels::kNo ||
      (optimal_control == OptimalControlKernels::kAuto && nq > kMaxOptimalControlCoordinates))
    return out;
  std::vector<ex> phi;
  for (int j = 0; j < nd; ++j) phi.push_back(d.constraints(j, 0));
  add_with_derivatives(out, model, residual_program(model, d), "implicit_residual",
                       "r = M_r a - F_r - B_r u, ni, at z = [q, qd_ind, a = qdd_ind, u] (qd_dep = A qd_ind inside)",
                       "residual_jacobian", "lagrangian_hessian", phi,
                       "lower triangle of sum_k lambda_k d2r_k/dz2 + sum_j lambda_(ni+j) d2phi_j/dz2 at "
                       "(lagrangian_hessian_rows, _cols)");
  add_with_derivatives(out, model, reduced_output_program(model, d), "reduced_outputs",
                       "outputs at z = [q, qd_ind, a, u] (dependent rates and accelerations computed)",
                       "output_jacobian", "output_hessian", {},
                       "lower triangle of sum_k lambda_k d2y_k/dz2 at (output_hessian_rows, _cols)");
  return out;
}

}  // namespace biodyn::gen
