// biodyn check: a model verified the way biodyn verifies its own kernels, by
// independent computations at random valid states (the independent
// coordinates random, the dependent ones from the position solve) and along
// a short random motion:
//   derivations         the Jacobian-form kernels against literal Lagrange's
//                       (M, F and, where both have them, M_r, F_r)
//   augmented_system    the reduced accelerations, and the constraint forces
//                       recovered from them (biodyn/constraint_forces.hpp),
//                       against the solve of
//                       [M J^T; J 0] [qdd; -lambda] = [F + B u; gamma]
//   velocity_map        A = dq_dep/dq_ind against central differences of
//                       the position solve
//   energy_rate         dE/dt (differences of the energy kernel in time)
//                       against the power of the inputs and passive loads
//   loops_along_motion  max |phi| along a simulated random-input motion
//   branch_along_motion the smallest branch condition there (must stay > 0)
// Used by `biodyn check` (cli/check.cpp) and by tests.
#pragma once

#include <string>
#include <vector>

#include "biodyn/model.hpp"

namespace biodyn {

struct CheckOptions {
  unsigned seed = 1;        ///< of the random states, rates, inputs and motions
  int samples = 20;         ///< valid random states per check
  int motions = 3;          ///< random-input motions for the loop and branch checks
  double motion_time = 0.5; ///< s, the length of each motion
  /// The same model derived by literal Lagrange (load_model_info with
  /// Derivation::kLagrange), or null: then the derivations check fails
  /// with `second_derivation_missing` as its reason.
  const ModelInfo* second_derivation = nullptr;
  std::string second_derivation_missing = "no second derivation given";
};

/// One check: its measured figure against its tolerance.
struct CheckFigure {
  std::string name;         ///< derivations, augmented_system, ...
  std::string description;  ///< what was compared with what
  double value = 0;         ///< the worst figure measured
  double tolerance = 0;
  std::string unit;         ///< of value and tolerance ("1" for relative errors)
  bool upper_bound = true;  ///< passes when value <= tolerance; false: when value > tolerance
  bool passed = false;
  std::string status;       ///< "ok", "failed", "not_applicable", "unavailable"
  std::string detail;       ///< where the worst figure was met, or why the check failed
  int samples = 0;          ///< states or motions the figure is taken over
};

struct CheckReport {
  std::string model;
  unsigned seed = 0;
  int states_drawn = 0;      ///< random states tried
  int states_valid = 0;      ///< of which the loops closed on the intended branch
  std::string last_invalid;  ///< why the last skipped state was skipped
  std::vector<CheckFigure> checks;
  bool passed() const;
  /// "derivations, energy_rate": the checks that failed, in order.
  std::string failed() const;
};

/// Runs every check on `model` (its parameter values as given). Throws
/// Error only for bad options; a model that fails a check gives a report
/// whose check says so.
CheckReport check_model(const Model& model, const CheckOptions& options = {});

/// The augmented multiplier system [M J^T; J 0] [qdd; -lambda] =
/// [F + B u; gamma] at data.q, qd, u, solved as one dense system (full-pivot
/// LU, independent of the reduction): [qdd (nq); -lambda (nd)]. Evaluates
/// the full kernels (compute_full_dynamics).
Eigen::VectorXd solve_augmented_system(const Model& model, Data& data);

/// dE/dt along the motion at a state of `data` with its accelerations:
/// differentiates the total energy along q(s) = q + s qd + s^2/2 qdd,
/// qd(s) = qd + s qdd by central differences with two levels of Richardson
/// extrapolation (error O(h^6), rounding about 1e-13 E / h), with a step
/// from the state's own time scale. `probe` is a workspace; `step`
/// receives the step h used.
double energy_rate(const Model& model, const Data& data, Data& probe, double* step = nullptr);

}  // namespace biodyn
