// Kinematics and dynamics on a Model: closing the loops, reduced forward
// dynamics, the g-matrix, energies and outputs. None allocate on success
// (tests/allocation_test.cpp counts malloc, every model, dense and sparse)
// except the sparse path's first call (analysis, sparse.hpp), CHOLMOD's M_r
// factorisation (Solver::kSparse only), reduce_numerically where its comment
// says, assemble, continue_positions and constraint_rank (SPQR); failures
// throw biodyn::Error.
#pragma once

#include <span>
#include <string>

#include "biodyn/model.hpp"

namespace biodyn {

struct NewtonOptions {
  double tolerance = 1e-14;  ///< on max |phi| (m or rad); the rounding floor is accepted below 1e-11
  int max_iterations = 30;
};

/// Solves phi(q) = 0 for the dependent coordinates of data.q by Newton from
/// their current values (branch continuity: start from the previous
/// solution), the independent ones held. Throws Error naming the
/// configuration when the loop cannot close, the dependent Jacobian is
/// singular, or a branch condition fails.
void solve_positions(const Model& model, Data& data, const NewtonOptions& options = {});

/// How continue_positions walks: a straight path in the independent
/// coordinates, in equal steps that change no coordinate by more than
/// `max_step`; a step whose Newton solve fails is retried at half its length
/// (at most `max_failures` times in all), and with `grow` the step doubles
/// again (up to the equal step) after each success.
struct ContinuationOptions {
  double max_step = 0.1;  ///< rad or m; infinity: the whole way first
  int max_failures = 30;  ///< failed solves allowed; 0: the first failure ends the walk
  bool grow = true;
  NewtonOptions newton = {};
};

struct ContinuationResult {
  bool closed = false;  ///< the loops are closed at the target (else data.q is the last closed configuration)
  int steps = 0;        ///< solves that closed
  int failures = 0;     ///< solves that failed (each halved the step)
  std::string error;    ///< the last failure's message (when !closed)
};

/// Moves the independent coordinates of data.q, which must close the loops,
/// to `q_independent` (ni values) by continuation (ContinuationOptions),
/// closing the loops at each step: the branch is the one data.q is on.
ContinuationResult continue_positions(const Model& model, Data& data, const double* q_independent,
                                      const ContinuationOptions& options = {});

/// Sets the independent coordinates to `q_independent` (ni values) and closes
/// the loops by continuation from the model's reference configuration, so the
/// result lies on the branch the model file intends whatever data.q held.
void assemble(const Model& model, Data& data, const double* q_independent, const NewtonOptions& options = {});
/// The same with the size checked (ni values; Error otherwise).
void assemble(const Model& model, Data& data, std::span<const double> q_independent, const NewtonOptions& options = {});

/// Dependent rates from the independent ones: qd_dep = A qd_ind (data.q must
/// satisfy the constraints).
void solve_velocities(const Model& model, Data& data);

/// A state from its independent coordinates and rates: assemble (the loops
/// closed from the reference configuration; the error names the changed
/// parameters), then solve_velocities.
void assemble_state(const Model& model, Data& data, std::span<const double> q_independent,
                    std::span<const double> qd_independent);

/// Reduced forward dynamics at consistent q, the independent rates and the
/// inputs data.u: sets the dependent rates (as solve_velocities), fills A, b,
/// the reduced matrices, qdd_independent and the full qdd. The same as
/// evaluate_reduced_dynamics then solve_accelerations. A model
/// without reduced kernels (ModelInfo::sparsity->reduced_kernels false) solves the
/// augmented system instead: qdd, qdd_independent and data.lambda; its
/// reduced matrices are filled by compute_g_matrix. data.solver picks dense
/// or sparse factorisations (kAuto: by the measured crossovers in sparse.hpp).
void forward_dynamics(const Model& model, Data& data);

/// The first half of forward_dynamics, everything that does not depend on
/// the inputs, in one kernel call: dependent rates, A, b, M_r, F_r, B_r and
/// the power of the passive loads (data.passive_power). A caller whose inputs
/// depend on the full state (feedback) evaluates them in between.
void evaluate_reduced_dynamics(const Model& model, Data& data);

/// The second half: qdd_independent and the full qdd from data.u. Throws
/// Error when M_r is not positive definite (a singular configuration).
void solve_accelerations(const Model& model, Data& data);

/// G = M_r^-1 B_r and f = M_r^-1 F_r (after forward_dynamics).
void compute_g_matrix(const Model& model, Data& data);

/// The reduced quantities A, b, M_r, F_r, B_r computed numerically from the
/// full kernels (M, F, B, J, gamma, which it evaluates): what the reduced
/// kernels give, for models that have none. Needs a consistent (q, qd).
/// Uses the augmented system's workspaces of Data (overwriting
/// data.augmented) and does not allocate when they are large enough (nq <=
/// 4.2 nd, every model without reduced kernels shipped or made by
/// biodyn-gen); otherwise, and for models with reduced kernels, it allocates.
void reduce_numerically(const Model& model, Data& data);

/// Numerical rank of the constraint Jacobian J at data.q by SPQR (less than
/// nd: redundant or singular constraints).
int constraint_rank(const Model& model, Data& data);

/// The full-coordinate quantities M, F, B, phi, J, gamma.
void compute_full_dynamics(const Model& model, Data& data);

void compute_energy(const Model& model, Data& data);
void compute_outputs(const Model& model, Data& data);  ///< needs q, qd, qdd, u

/// max |phi(q)| at data.q.
double constraint_residual(const Model& model, Data& data);

/// "q1 = 1.2, q2 = 0.4" for messages.
std::string describe_configuration(const Model& model, const Eigen::VectorXd& q);

}  // namespace biodyn
