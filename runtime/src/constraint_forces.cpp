// Constraint forces from a reduced solution (biodyn/constraint_forces.hpp).
#include "biodyn/constraint_forces.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cstdio>
#include <string>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"

namespace biodyn {

const ConstraintInfo& constraint_of_row(const ModelInfo& info, int row) {
  if (info.constraint_info)
    for (int c = 0; c < info.num_constraints; ++c) {
      const ConstraintInfo& k = info.constraint_info[c];
      if (row >= k.first_row && row < k.first_row + k.rows) return k;
    }
  throw Error(std::string(info.name) + ": no constraint has row " + std::to_string(row) +
              " (the model's kernels carry no constraint table; regenerate them)");
}

double compute_constraint_forces(const Model& model, Data& data) {
  check_data(model, data);
  const ModelInfo& info = model.info();
  const int nq = info.num_coordinates, nd = info.num_dependent;
  data.lambda.resize(nd);
  compute_full_dynamics(model, data);
  // r = M qdd - F - B u = J^T lambda.
  Eigen::VectorXd applied = data.forcing;
  applied.noalias() += data.input_matrix * data.u;
  const Eigen::VectorXd inertial = data.mass_matrix * data.qdd;
  const Eigen::VectorXd r = inertial - applied;
  if (nd > 0) {
    Eigen::MatrixXd dependent_transpose(nd, nd);
    Eigen::VectorXd rhs(nd);
    for (int j = 0; j < nd; ++j) {
      dependent_transpose.row(j) = data.constraint_jacobian.col(info.dependent_index[j]).transpose();
      rhs[j] = r[info.dependent_index[j]];
    }
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(dependent_transpose);
    const double rcond = lu.rcond();
    if (!(rcond > 1e-14)) {
      char detail[96];
      std::snprintf(detail, sizeof detail, " (reciprocal condition %.3g)", rcond);
      throw Error(std::string(info.name) + ": the dependent constraint Jacobian is singular at " +
                  describe_configuration(model, data.q) + detail + ", so the constraint forces are not unique");
    }
    data.lambda = lu.solve(rhs);
  }
  const Eigen::VectorXd residual = r - data.constraint_jacobian.transpose() * data.lambda;
  const double scale = std::max({1.0, nq ? inertial.cwiseAbs().maxCoeff() : 0.0, nq ? applied.cwiseAbs().maxCoeff() : 0.0});
  return nq ? residual.cwiseAbs().maxCoeff() / scale : 0.0;
}

}  // namespace biodyn
