// The sparse path (issue 6) against the dense one, and the models it exists
// for: a 40-link chain (split kernels) and the ladders of coupled four-bar
// loops (no reduced kernels: augmented multiplier system). Independent
// checks: the ladder in link angles against the same ladder in body
// coordinates (a different derivation of the same mechanism), the energy
// rate against the input power, the augmented accelerations against the
// numerically reduced equations, SPQR's rank against Eigen's.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "biodyn/dynamics.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/sparse.hpp"
#include "energy_rate.hpp"

namespace {

using biodyn::Data;
using biodyn::Model;
using biodyn::Solver;

double relative_error(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

// Left-rail angles within +-0.3 rad of hanging (the rungs stay clear of
// their singular, rail-aligned configurations), random rates and inputs.
void random_state(const Model& model, Data& data, std::mt19937& rng, double span) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto& info = model.info();
  Eigen::VectorXd qi(model.num_independent());
  for (int k = 0; k < qi.size(); ++k) qi[k] = info.coordinates[info.independent_index[k]].guess + span * unit(rng);
  biodyn::assemble(model, data, qi.data());
  for (int k = 0; k < qi.size(); ++k) data.qd[info.independent_index[k]] = 2.0 * unit(rng);
  biodyn::solve_velocities(model, data);
  for (int j = 0; j < model.num_inputs(); ++j) data.u[j] = 10.0 * unit(rng);
}

double span_of(const Model& model) { return model.num_dependent() ? 0.3 : 1.0; }

class ScaleModel : public ::testing::TestWithParam<const char*> {
 protected:
  Model model{biodyn::find_model(GetParam())};
};

TEST_P(ScaleModel, SparseAndDenseAccelerationsAgree) {
  Data dense(model), sparse(model);
  dense.solver = Solver::kDense;
  sparse.solver = Solver::kSparse;
  std::mt19937 rng(17);
  for (int trial = 0; trial < 20; ++trial) {
    random_state(model, dense, rng, span_of(model));
    sparse.q = dense.q;
    sparse.qd = dense.qd;
    sparse.u = dense.u;
    biodyn::forward_dynamics(model, dense);
    biodyn::forward_dynamics(model, sparse);
    EXPECT_LT(relative_error(sparse.qdd, dense.qdd), 1e-10) << "trial " << trial;
    if (model.num_dependent() > 0) {
      EXPECT_LT(relative_error(sparse.lambda, dense.lambda), 1e-10) << "trial " << trial;
    }
  }
}

TEST_P(ScaleModel, SparseAndDensePositionAndVelocitySolvesAgree) {
  if (model.num_dependent() == 0) GTEST_SKIP() << "no loops";
  Data dense(model), sparse(model);
  dense.solver = Solver::kDense;
  sparse.solver = Solver::kSparse;
  std::mt19937 rng(23);
  for (int trial = 0; trial < 10; ++trial) {
    random_state(model, dense, rng, span_of(model));
    // Move the independent coordinates a little and close the loops again.
    for (int k = 0; k < model.num_independent(); ++k) dense.q[model.info().independent_index[k]] += 0.01;
    sparse.q = dense.q;
    biodyn::solve_positions(model, dense);
    biodyn::solve_positions(model, sparse);
    EXPECT_LT(relative_error(sparse.q, dense.q), 1e-12);
    EXPECT_LT(biodyn::constraint_residual(model, sparse), 1e-12);
    sparse.qd = dense.qd;
    biodyn::solve_velocities(model, dense);
    biodyn::solve_velocities(model, sparse);
    EXPECT_LT(relative_error(sparse.qd, dense.qd), 1e-12);
    biodyn::compute_full_dynamics(model, sparse);
    EXPECT_LT((sparse.constraint_jacobian * sparse.qd).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// The accelerations satisfy the constraints at acceleration level, and equal
// those of the reduced equations M_r qdd_ind = F_r + B_r u (formed
// numerically, or by the generated reduced kernels).
TEST_P(ScaleModel, AccelerationsSatisfyConstraintsAndReducedEquations) {
  Data data(model);
  std::mt19937 rng(29);
  for (int trial = 0; trial < 10; ++trial) {
    random_state(model, data, rng, span_of(model));
    biodyn::forward_dynamics(model, data);
    const Eigen::VectorXd qdd = data.qdd;
    biodyn::reduce_numerically(model, data);
    if (model.num_dependent() > 0) {
      EXPECT_LT((data.constraint_jacobian * qdd - data.constraint_bias).cwiseAbs().maxCoeff(),
                1e-10 * std::max(1.0, qdd.cwiseAbs().maxCoeff()));
    }
    const Eigen::VectorXd reduced =
        data.reduced_mass_matrix.llt().solve(data.reduced_forcing + data.reduced_input_matrix * data.u);
    EXPECT_LT(relative_error(data.qdd_independent, reduced), 1e-10) << "trial " << trial;
    biodyn::compute_g_matrix(model, data);
    EXPECT_LT(relative_error(data.drift + data.g_matrix * data.u, reduced), 1e-10);
  }
}

// dE/dt = qd . B u (no passive loads; constraint forces do no work), from
// the energy kernel along the motion: checks the (split) mass matrix and
// forcing against the energy kernel.
TEST_P(ScaleModel, EnergyRateEqualsInputPower) {
  Data data(model), probe(model);
  data.solver = Solver::kSparse;
  std::mt19937 rng(31);
  for (int trial = 0; trial < 10; ++trial) {
    random_state(model, data, rng, span_of(model));
    biodyn::forward_dynamics(model, data);
    biodyn::compute_full_dynamics(model, data);
    double h = 0;
    const double rate = biodyn::test::energy_rate(model, data, probe, &h);
    const double power = data.qd.dot(data.input_matrix * data.u);
    // Truncation O(h^6) plus rounding of the differences, about 1e-13 E / h.
    biodyn::compute_energy(model, data);
    const double rounding = 1e-12 * std::max(1.0, std::abs(data.energy[2 * model.num_segments() + 2])) / h;
    EXPECT_LT(std::abs(rate - power), 1e-9 * std::max(1.0, std::abs(power)) + rounding) << "trial " << trial;
  }
}

TEST_P(ScaleModel, ConstraintJacobianHasFullRank) {
  Data data(model);
  std::mt19937 rng(37);
  random_state(model, data, rng, span_of(model));
  EXPECT_EQ(biodyn::constraint_rank(model, data), model.num_dependent());
}

INSTANTIATE_TEST_SUITE_P(Models, ScaleModel,
                         ::testing::Values("pendulum_chain_40", "loop_ladder_6", "loop_ladder_bodies_6"),
                         [](const auto& info) { return std::string(info.param); });

// The large ladders have no reduced kernels; the generator said so.
TEST(Ladder, LargeCoupledLoopsHaveNoReducedKernels) {
  for (const char* name : {"loop_ladder_6", "loop_ladder_bodies_6"}) {
    const auto& info = biodyn::find_model(name);
    ASSERT_NE(info.sparsity, nullptr);
    EXPECT_FALSE(info.sparsity->reduced_kernels) << name;
    EXPECT_EQ(info.reduced_mass_matrix, nullptr) << name;
    EXPECT_EQ(info.sparsity->largest_dependent_block, info.num_dependent) << name;
  }
  EXPECT_TRUE(biodyn::find_model("pendulum_chain_40").sparsity->reduced_kernels);
}

// The 40-link chain's mass matrix (emitted in several parts) against its
// closed form for uniform links in absolute angles:
//   M_ii = (m_i / 3 + sum_{k>i} m_k) L_i^2,
//   M_ij = (m_j / 2 + sum_{k>j} m_k) L_i L_j cos(q_i - q_j), i < j.
TEST(Chain, SplitMassMatrixMatchesClosedForm) {
  Model model(biodyn::find_model("pendulum_chain_40"));
  const int n = model.num_coordinates();
  std::vector<std::pair<std::string, double>> values;
  std::mt19937 rng(53);
  std::uniform_real_distribution<double> unit(0.5, 1.5);
  // "m3": appended (prefix + std::string&& makes GCC 12 warn falsely, -Wrestrict).
  const auto indexed = [](const char* prefix, int i) { return std::string(prefix).append(std::to_string(i)); };
  for (int i = 1; i <= n; ++i) {
    values.emplace_back(indexed("m", i), unit(rng));
    values.emplace_back(indexed("L", i), 0.5 * unit(rng));
  }
  model = model.with_parameters(values);
  Data data(model);
  auto p = [&](const std::string& name) { return model.parameters()[model.parameter_index(name)]; };
  for (int trial = 0; trial < 5; ++trial) {
    for (int i = 0; i < n; ++i) data.q[i] = 2 * unit(rng) - 2;
    biodyn::compute_full_dynamics(model, data);
    double worst = 0;
    for (int i = 0; i < n; ++i)
      for (int j = i; j < n; ++j) {
        double below = 0;
        for (int k = j + 1; k < n; ++k) below += p(indexed("m", k + 1));
        const double li = p(indexed("L", i + 1)), lj = p(indexed("L", j + 1));
        const double mj = p(indexed("m", j + 1));
        const double expected = i == j ? (mj / 3 + below) * li * li : (mj / 2 + below) * li * lj * std::cos(data.q[i] - data.q[j]);
        worst = std::max({worst, std::abs(data.mass_matrix(i, j) - expected), std::abs(data.mass_matrix(j, i) - expected)});
      }
    EXPECT_LT(worst, 1e-12 * data.mass_matrix.cwiseAbs().maxCoeff()) << "trial " << trial;
  }
}

// The same mechanism in link angles and in body coordinates: the left rail's
// accelerations and the inputs' generalised forces agree.
TEST(Ladder, LinkAnglesAndBodyCoordinatesGiveTheSameMotion) {
  const Model angles(biodyn::find_model("loop_ladder_6")), bodies(biodyn::find_model("loop_ladder_bodies_6"));
  Data a(angles), b(bodies);
  std::mt19937 rng(41);
  const int n = angles.num_independent();
  ASSERT_EQ(n, bodies.num_independent());
  for (int trial = 0; trial < 10; ++trial) {
    random_state(angles, a, rng, 0.3);
    Eigen::VectorXd qi(n), qdi(n);
    for (int k = 0; k < n; ++k) {
      qi[k] = a.q[angles.info().independent_index[k]];
      qdi[k] = a.qd[angles.info().independent_index[k]];
    }
    biodyn::assemble(bodies, b, qi.data());
    for (int k = 0; k < n; ++k) b.qd[bodies.info().independent_index[k]] = qdi[k];
    biodyn::solve_velocities(bodies, b);
    b.u = a.u;
    biodyn::forward_dynamics(angles, a);
    biodyn::forward_dynamics(bodies, b);
    // Same names for the shared angles: a_k, b_k, c_k.
    for (const char* prefix : {"a", "b", "c"})
      for (int k = 1; k <= n; ++k) {
        const std::string name = prefix + std::to_string(k);
        EXPECT_NEAR(b.q[bodies.coordinate_index(name)], a.q[angles.coordinate_index(name)], 1e-11) << name;
        EXPECT_NEAR(b.qdd[bodies.coordinate_index(name)], a.qdd[angles.coordinate_index(name)],
                    1e-9 * std::max(1.0, a.qdd.cwiseAbs().maxCoeff()))
            << name << ", trial " << trial;
      }
  }
}

// ----- the factorisations on their own -------------------------------------

biodyn::Pattern pattern_of(const Eigen::MatrixXd& a) {
  biodyn::Pattern p;
  p.rows = static_cast<int>(a.rows());
  p.cols = static_cast<int>(a.cols());
  p.column_start.push_back(0);
  for (int j = 0; j < p.cols; ++j) {
    for (int i = 0; i < p.rows; ++i)
      if (a(i, j) != 0) p.row_index.push_back(i);
    p.column_start.push_back(p.nnz());
  }
  return p;
}

std::vector<double> values_of(const Eigen::MatrixXd& a, const biodyn::Pattern& p) {
  std::vector<double> v;
  for (int j = 0; j < p.cols; ++j)
    for (int k = p.column_start[j]; k < p.column_start[j + 1]; ++k) v.push_back(a(p.row_index[k], j));
  return v;
}

// A banded random matrix; `spd` makes it symmetric positive definite.
Eigen::MatrixXd banded(int n, std::mt19937& rng, bool spd) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - 2); j < std::min(n, i + 3); ++j) a(i, j) = unit(rng);
  if (spd) a = a * a.transpose() + Eigen::MatrixXd::Identity(n, n);
  return a;
}

TEST(Factorisations, KluAndCholmodSolveAndRefactorise) {
  std::mt19937 rng(43);
  const int n = 30;
  biodyn::SparseLu lu;
  biodyn::SparseLlt llt;
  const biodyn::Pattern pattern = pattern_of(banded(n, rng, true));  // SPD band: the wider pattern
  lu.analyze(pattern);
  llt.analyze(pattern);
  for (int trial = 0; trial < 5; ++trial) {  // new values, same pattern: refactorisation
    Eigen::MatrixXd a = banded(n, rng, true);
    const Eigen::VectorXd b = Eigen::VectorXd::Random(n);
    const Eigen::VectorXd expected = a.fullPivLu().solve(b);
    ASSERT_TRUE(lu.factorize(values_of(a, pattern).data()));
    Eigen::VectorXd x = b;
    lu.solve(x.data());
    EXPECT_LT(relative_error(x, expected), 1e-12);
    ASSERT_TRUE(llt.factorize(values_of(a, pattern).data()));
    llt.solve(b.data(), x.data());
    EXPECT_LT(relative_error(x, expected), 1e-12);
    a(0, 0) = -10.0;  // no longer positive definite
    EXPECT_FALSE(llt.factorize(values_of(a, pattern).data()));
  }
}

TEST(Factorisations, SpqrRankMatchesEigen) {
  std::mt19937 rng(47);
  for (int rank : {0, 1, 5, 12}) {
    const Eigen::MatrixXd a = Eigen::MatrixXd::Random(12, rank) * Eigen::MatrixXd::Random(rank, 20);
    Eigen::FullPivLU<Eigen::MatrixXd> reference(a);
    reference.setThreshold(1e-10);
    EXPECT_EQ(biodyn::sparse_rank(a), reference.rank()) << "rank " << rank;
    EXPECT_EQ(biodyn::sparse_rank(a), rank);
  }
}

}  // namespace
