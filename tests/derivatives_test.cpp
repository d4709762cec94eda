// The generator's derivatives of straight-line programs (derivatives.cpp):
// the forward-over-reverse Hessian (weighted_hessian) against the forward
// over forward one (differentiate applied twice, the method it replaced) on
// every shipped model's optimal-control programs, and against a Hessian
// worked out by hand on a small program.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <unordered_map>

#include <Eigen/Dense>

#include "derivatives.hpp"
#include "derive.hpp"
#include "eliminate.hpp"
#include "parse.hpp"

namespace {

using namespace biodyn::gen;
using GiNaC::ex;
using GiNaC::symbol;

// The value of `e`: sums, products and powers in double precision, a function
// of numeric arguments by GiNaC's evalf; shared subexpressions once.
class Evaluator {
 public:
  explicit Evaluator(const GiNaC::exmap& values) {
    for (const auto& [k, v] : values) value_[k] = GiNaC::ex_to<GiNaC::numeric>(v.evalf()).to_double();
  }
  void set(const ex& symbol, double v) { value_[symbol] = v; }
  double operator()(const ex& e) {
    if (auto it = value_.find(e); it != value_.end()) return it->second;
    double v = 0;
    if (GiNaC::is_a<GiNaC::numeric>(e)) {
      v = GiNaC::ex_to<GiNaC::numeric>(e).to_double();
    } else if (GiNaC::is_a<GiNaC::symbol>(e)) {
      ADD_FAILURE() << "no value for " << e;
      v = NAN;
    } else if (GiNaC::is_a<GiNaC::add>(e)) {
      for (size_t i = 0; i < e.nops(); ++i) v += (*this)(e.op(i));
    } else if (GiNaC::is_a<GiNaC::mul>(e)) {
      v = 1;
      for (size_t i = 0; i < e.nops(); ++i) v *= (*this)(e.op(i));
    } else if (GiNaC::is_a<GiNaC::power>(e)) {
      v = std::pow((*this)(e.op(0)), (*this)(e.op(1)));
    } else {  // a function: GiNaC evaluates it at numeric arguments
      struct Arguments : GiNaC::map_function {
        Evaluator& value;
        explicit Arguments(Evaluator& v) : value(v) {}
        ex operator()(const ex& x) override { return GiNaC::numeric(value(x)); }
      } arguments(*this);
      v = GiNaC::ex_to<GiNaC::numeric>(e.map(arguments).evalf()).to_double();
    }
    value_.emplace(e, v);
    return v;
  }

 private:
  struct Hash {
    size_t operator()(const ex& e) const { return e.gethash(); }
  };
  std::unordered_map<ex, double, Hash, GiNaC::ex_is_equal> value_;
};

// The values of the outputs of `program` at `values` (lets evaluated in order).
std::vector<double> evaluate(const Program& program, const GiNaC::exmap& values) {
  Evaluator value(values);
  for (const auto& [s, e] : program.lets) value.set(s, value(e));
  std::vector<double> out;
  for (const ex& o : program.outputs) out.push_back(value(o));
  return out;
}

// The dense symmetric Hessian from weighted_hessian's lower triangle.
Eigen::MatrixXd hessian_matrix(const ProgramHessian& h, size_t n, const GiNaC::exmap& values) {
  Program p = h.program;
  p.outputs = h.values;
  const std::vector<double> v = evaluate(p, values);
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  for (size_t k = 0; k < v.size(); ++k) {
    const auto [i, j] = h.pattern[k];
    EXPECT_GE(i, j);
    m(i, j) = m(j, i) = v[k];
  }
  return m;
}

// Forward over forward: the gradient of the weighted sum by forward mode,
// then its Jacobian by forward mode again (the generator's method before).
Eigen::MatrixXd forward_over_forward(const Program& program, const std::vector<ex>& weights,
                                     const std::vector<symbol>& z, const GiNaC::exmap& values) {
  Program sum = program;
  ex l = 0;
  for (size_t k = 0; k < weights.size(); ++k) l += weights[k] * program.outputs[k];
  sum.outputs = {l};
  const ProgramJacobian first = differentiate(sum, z, "g");
  Program gradient = first.program;
  gradient.outputs = first.jacobian[0];
  const ProgramJacobian second = differentiate(gradient, z, "h");
  Program flat = second.program;
  flat.outputs.clear();
  for (const auto& row : second.jacobian) flat.outputs.insert(flat.outputs.end(), row.begin(), row.end());
  const std::vector<double> v = evaluate(flat, values);
  const size_t n = z.size();
  Eigen::MatrixXd m(n, n);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j) m(i, j) = v[i * n + j];  // row i: d(gradient_i)/dz_j
  return m;
}

TEST(Derivatives, HessianOfASmallProgramByHand) {
  // a = x y, b = sin(a) + x^2 (a let read twice), outputs b and a y.
  const symbol x("x"), y("y"), w0("w0"), w1("w1"), a("a"), b("b");
  Program p;
  p.lets = {{a, x * y}, {b, sin(a) + pow(x, 2)}};
  p.outputs = {b, a * y};
  const ProgramHessian h = weighted_hessian(p, {w0, w1}, {x, y}, "t");
  const double xv = 0.7, yv = -1.3, w0v = 0.4, w1v = 2.5;
  const GiNaC::exmap values = {{x, xv}, {y, yv}, {w0, w0v}, {w1, w1v}};
  const Eigen::MatrixXd got = hessian_matrix(h, 2, values);
  // L = w0 (sin(x y) + x^2) + w1 x y^2.
  const double s = std::sin(xv * yv), c = std::cos(xv * yv);
  Eigen::Matrix2d want;
  want(0, 0) = w0v * (-s * yv * yv + 2);
  want(1, 1) = w0v * (-s * xv * xv) + w1v * 2 * xv;
  want(0, 1) = want(1, 0) = w0v * (c - s * xv * yv) + w1v * 2 * yv;
  EXPECT_LE((got - want).cwiseAbs().maxCoeff(), 1e-14) << got << "\n" << want;

  // The gradient program of the same sum.
  const Program g = gradient_program(p, {w0, w1}, {x, y}, "t");
  const std::vector<double> gv = evaluate(g, values);
  EXPECT_NEAR(gv[0], w0v * (c * yv + 2 * xv) + w1v * yv * yv, 1e-14);
  EXPECT_NEAR(gv[1], w0v * c * xv + w1v * 2 * xv * yv, 1e-14);
}

class EveryModel : public ::testing::TestWithParam<const char*> {};

// The Lagrangian of the implicit residual and the loop constraints, and the
// multiplier-weighted reduced outputs, of every shipped model: the kernels'
// programs as build_kernels makes them, both Hessians at random points.
TEST_P(EveryModel, ForwardOverReverseEqualsForwardOverForward) {
  const Model model = parse_model_file(std::string(BIODYN_SOURCE_DIR) + "/models/" + GetParam() + ".yaml");
  const Dynamics d = derive(model, Derivation::kJacobian);
  const std::vector<KernelProgram> kernels = build_kernels(model, d, OptimalControlKernels::kYes);
  auto find = [&](const std::string& name) -> const Program& {
    for (const auto& k : kernels)
      if (k.name == name) return k.program;
    ADD_FAILURE() << "no kernel " << name;
    return kernels.front().program;
  };
  std::vector<symbol> z;
  for (const auto& c : model.coordinates) z.push_back(c.q);
  for (int i : model.independent()) z.push_back(model.coordinates[i].qd);
  for (int i : model.independent()) z.push_back(model.coordinates[i].qdd);
  for (const auto& u : model.inputs) z.push_back(u.symbol);

  Program lagrangian = find("implicit_residual");
  for (const ex& phi : find("constraints").outputs) lagrangian.outputs.push_back(phi);
  const Program& outputs = find("reduced_outputs");

  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const Program* program : {static_cast<const Program*>(&lagrangian), &outputs}) {
    if (program->outputs.empty()) continue;
    std::vector<ex> weights;
    for (size_t k = 0; k < program->outputs.size(); ++k) weights.push_back(symbol("w" + std::to_string(k)));
    const ProgramHessian h = weighted_hessian(*program, weights, z, "t");
    for (int trial = 0; trial < 2; ++trial) {
      GiNaC::exmap values = model.parameter_defaults();
      for (size_t j = 0; j < z.size(); ++j) values[z[j]] = unit(rng);
      for (size_t i = 0; i < model.coordinates.size(); ++i) values[z[i]] = model.coordinates[i].guess + 0.2 * unit(rng);
      for (const ex& w : weights) values[w] = unit(rng);
      const Eigen::MatrixXd reference = forward_over_forward(*program, weights, z, values);
      const Eigen::MatrixXd got = hessian_matrix(h, z.size(), values);
      const double scale = std::max(1.0, reference.cwiseAbs().maxCoeff());
      EXPECT_LE((got - reference).cwiseAbs().maxCoeff(), 1e-12 * scale)
          << GetParam() << " trial " << trial << "\nforward over reverse:\n" << got << "\nforward over forward:\n"
          << reference;
      EXPECT_GT(reference.cwiseAbs().maxCoeff(), 0.0) << "a Hessian that is zero checks nothing";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, EveryModel,
                         ::testing::Values("rowing_legs", "four_bar", "pendulum_chain_1", "pendulum_chain_2",
                                           "pendulum_chain_10", "bicycle_1dof", "bicycle_3dof"));

}  // namespace
