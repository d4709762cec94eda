// The optimal-control kernels of every shipped model against independent
// computations: the implicit residual against the reduced kernels, the
// outputs against the full-coordinate output kernel, and every Jacobian and
// Hessian kernel against central finite differences of the kernel below it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "biodyn/dynamics.hpp"
#include "biodyn/registry.hpp"

namespace {

using biodyn::Data;
using biodyn::Model;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// One collocation point z = [q, qd_ind, a, u] as the kernels read it.
struct Point {
  const Model& model;
  VectorXd q, qd, qdd, u;
  explicit Point(const Model& m)
      : model(m), q(m.num_coordinates()), qd(m.num_coordinates()), qdd(m.num_coordinates()), u(m.num_inputs()) {}
  int nz() const { return model.num_coordinates() + 2 * model.num_independent() + model.num_inputs(); }
  double& operator[](int k) {
    const auto& info = model.info();
    const int nq = info.num_coordinates, ni = info.num_independent;
    if (k < nq) return q[k];
    if (k < nq + ni) return qd[info.independent_index[k - nq]];
    if (k < nq + 2 * ni) return qdd[info.independent_index[k - nq - ni]];
    return u[k - nq - 2 * ni];
  }
  VectorXd call(biodyn::Kernel kernel, int size, const double* lambda = nullptr) const {
    VectorXd out(size);
    biodyn::KernelArgs args = model.args(q.data(), qd.data(), qdd.data(), u.data());
    args.lambda = lambda;
    kernel(args, out.data());
    return out;
  }
};

MatrixXd scatter(const VectorXd& values, int rows, int cols, const int* r, const int* c, bool symmetric) {
  MatrixXd m = MatrixXd::Zero(rows, cols);
  for (int k = 0; k < values.size(); ++k) {
    EXPECT_TRUE(!symmetric || r[k] >= c[k]) << "Hessian entry above the diagonal";
    m(r[k], c[k]) += values[k];
    if (symmetric && r[k] != c[k]) m(c[k], r[k]) += values[k];
  }
  return m;
}

// Central differences of f(point) in every z.
template <class F>
MatrixXd finite_jacobian(Point p, int rows, F f) {
  MatrixXd out(rows, p.nz());
  for (int j = 0; j < p.nz(); ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(p[j]));
    const double saved = p[j];
    p[j] = saved + h;
    const VectorXd plus = f(p);
    p[j] = saved - h;
    const VectorXd minus = f(p);
    p[j] = saved;
    out.col(j) = (plus - minus) / (2 * h);
  }
  return out;
}

void expect_close(const MatrixXd& a, const MatrixXd& b, double tol, const std::string& what) {
  const double scale = std::max(1.0, b.cwiseAbs().maxCoeff());
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), tol * scale) << what << "\nkernel:\n" << a << "\nreference:\n" << b;
}

class DerivativeKernels : public testing::TestWithParam<const biodyn::ModelInfo*> {};

TEST_P(DerivativeKernels, MatchReducedKernelsAndFiniteDifferences) {
  const Model model(*GetParam());
  const auto& info = model.info();
  if (!info.implicit_residual) GTEST_SKIP() << info.name << " has no optimal-control kernels";
  const int nq = info.num_coordinates, ni = info.num_independent, nd = info.num_dependent;
  const int nu = info.num_inputs, ny = info.num_outputs;
  Data data(model);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    // A consistent configuration near the reference one, random rates,
    // accelerations, inputs and multipliers.
    VectorXd qi(ni);
    for (int k = 0; k < ni; ++k) qi[k] = info.coordinates[info.independent_index[k]].guess + 0.2 * unit(rng);
    biodyn::assemble(model, data, qi.data());
    Point p(model);
    p.q = data.q;
    for (int k = nq; k < p.nz(); ++k) p[k] = unit(rng);
    VectorXd lambda(ni + nd), weights(std::max(ny, 1));
    for (auto& v : lambda) v = unit(rng);
    for (auto& v : weights) v = unit(rng);
    const std::string at = std::string(info.name) + " trial " + std::to_string(trial);

    // Residual against M_r a - F_r - B_r u with qd_dep = A qd_ind.
    data.qd = p.qd;
    biodyn::solve_velocities(model, data);
    const auto args = model.args(data.q.data(), data.qd.data());
    MatrixXd mr(ni, ni), br(ni, nu), a_map(nd, ni);
    VectorXd fr(ni), bias(nd);
    info.reduced_mass_matrix(args, mr.data());
    info.reduced_forcing(args, fr.data());
    info.reduced_input_matrix(args, br.data());
    VectorXd a(ni);
    for (int k = 0; k < ni; ++k) a[k] = p.qdd[info.independent_index[k]];
    expect_close(p.call(info.implicit_residual, ni), mr * a - fr - br * p.u, 1e-12, at + ": residual");

    // Outputs against the full-coordinate kernel with qdd_dep = A a + b.
    if (ny > 0) {
      VectorXd qdd_full = p.qdd;
      if (nd > 0) {
        info.velocity_map(args, a_map.data());
        info.acceleration_bias(args, bias.data());
        const VectorXd dep = a_map * a + bias;
        for (int r = 0; r < nd; ++r) qdd_full[info.dependent_index[r]] = dep[r];
      }
      VectorXd y(ny);
      info.output_values(model.args(data.q.data(), data.qd.data(), qdd_full.data(), p.u.data()), y.data());
      expect_close(p.call(info.reduced_outputs, ny), y, 1e-12, at + ": outputs");
    }

    // Jacobians against differences of the values.
    const int nz = p.nz();
    auto residual_jacobian = [&](const Point& x) {
      return scatter(x.call(info.residual_jacobian, info.residual_jacobian_nnz), ni, nz, info.residual_jacobian_rows,
                     info.residual_jacobian_cols, false);
    };
    expect_close(residual_jacobian(p), finite_jacobian(p, ni, [&](const Point& x) {
                   return x.call(info.implicit_residual, ni);
                 }), 1e-6, at + ": residual Jacobian");
    auto output_jacobian = [&](const Point& x) {
      return scatter(x.call(info.output_jacobian, info.output_jacobian_nnz), ny, nz, info.output_jacobian_rows,
                     info.output_jacobian_cols, false);
    };
    if (ny > 0)
      expect_close(output_jacobian(p), finite_jacobian(p, ny, [&](const Point& x) {
                     return x.call(info.reduced_outputs, ny);
                   }), 1e-6, at + ": output Jacobian");

    // Hessians against differences of the multiplier-weighted gradients.
    auto lagrangian_gradient = [&](const Point& x) {
      VectorXd g = residual_jacobian(x).transpose() * lambda.head(ni);
      if (nd > 0) {
        MatrixXd jphi(nd, nq);
        info.constraint_jacobian(model.args(x.q.data()), jphi.data());
        g.head(nq) += jphi.transpose() * lambda.tail(nd);
      }
      return g;
    };
    const MatrixXd hessian = scatter(p.call(info.lagrangian_hessian, info.lagrangian_hessian_nnz, lambda.data()), nz,
                                     nz, info.lagrangian_hessian_rows, info.lagrangian_hessian_cols, true);
    expect_close(hessian, finite_jacobian(p, nz, lagrangian_gradient), 1e-6, at + ": Lagrangian Hessian");
    if (ny > 0) {
      const MatrixXd output_hessian = scatter(p.call(info.output_hessian, info.output_hessian_nnz, weights.data()), nz,
                                              nz, info.output_hessian_rows, info.output_hessian_cols, true);
      expect_close(output_hessian, finite_jacobian(p, nz, [&](const Point& x) -> VectorXd {
                     return output_jacobian(x).transpose() * weights.head(ny);
                   }), 1e-6, at + ": output Hessian");
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllModels, DerivativeKernels, testing::ValuesIn(biodyn::registered_models().begin(),
                                                                         biodyn::registered_models().end()),
                         [](const auto& info) { return std::string(info.param->name); });

}  // namespace
