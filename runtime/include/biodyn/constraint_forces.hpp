// Constraint forces (issue 15): the multipliers lambda of the full system
//   M(q) q'' = F(q, q') + B(q) u + J(q)^T lambda,   phi(q) = 0,
// recovered from a reduced solution (q, qd, qdd, u). Only the dependent rows
// are needed: J_dep^T lambda = (M qdd - F - B u)_dep, solved with an LU
// factorisation of J_dep (Eigen; the same square block the position solve
// factorises); the independent rows then hold exactly when qdd solves the
// reduced dynamics, which the returned residual measures.
//
// Row k of lambda belongs to the model file's constraint whose rows include
// k (ModelInfo::constraint_info, constraint_of_row). For `coincide: [A, B]`
// (rows A - B) the two multipliers are the force, in the world frame, that
// B's body exerts on A's body at the point (and minus it on B's): the hip
// force on the cyclist's thigh of `coincide: [H_l, H]`. A scalar constraint
// closes a loop of points in m, so its multiplier is a force in N. Their
// names and units: Quantity::kConstraintForce (biodyn/units.hpp), NAME_x and
// NAME_y of a coincide constraint, NAME of a scalar one.
//
// Model outputs may read them (NAME.x, NAME.y, NAME in the model file), and
// then the generator emits lambda's expression in the output kernels, with
// exact derivatives for optimize (docs/outputs.md).
#pragma once

#include "biodyn/model.hpp"

namespace biodyn {

/// The constraint whose rows include `row` (0 <= row < num_dependent).
/// Throws Error for a model without a constraint table or a row out of range.
const ConstraintInfo& constraint_of_row(const ModelInfo& info, int row);

/// Fills data.lambda (num_dependent entries, N) from data.q, qd, qdd and u,
/// which must be consistent (the loops closed, the dependent rates and
/// accelerations from the velocity map, as forward_dynamics leaves them).
/// Evaluates M, F, B and J (compute_full_dynamics). Returns the relative
/// residual of the full system, max_i |M qdd - F - B u - J^T lambda|_i over
/// max(1, max_i |M qdd|_i, max_i |F + B u|_i): rounding for a solution of
/// the reduced dynamics. Throws Error when J_dep is singular (no unique
/// multipliers). Allocates (a small LU factorisation).
double compute_constraint_forces(const Model& model, Data& data);

}  // namespace biodyn
