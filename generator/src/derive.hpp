// Stage 2: the equations of motion in full coordinates,
//   M(q) q'' = F(q, q') + B(q) u + J(q)^T lambda,   phi(q) = 0,
// with J = dphi/dq and the acceleration-level bias gamma = -(dJ/dt) q', so
// that J q'' = gamma.
#pragma once

#include <vector>

#include "model.hpp"

namespace biodyn::gen {

enum class Derivation {
  kLagrange,  // literal Lagrange: M = d2T/dqd2, velocity products from d/dt dT/dqd - dT/dq
  kJacobian,  // M = sum m Jc^T Jc + I Jw^T Jw, velocity products from (dJ/dt) q'
};

struct Dynamics {
  GiNaC::matrix mass_matrix;          // nq x nq
  GiNaC::matrix forcing;              // nq x 1
  GiNaC::matrix input_matrix;         // nq x nu
  GiNaC::matrix constraints;          // nd x 1
  GiNaC::matrix constraint_jacobian;  // nd x nq
  GiNaC::matrix constraint_bias;      // nd x 1
  GiNaC::matrix passive_forces;       // nq x 1, the loads' part of forcing
  std::vector<GiNaC::ex> kinetic;     // per segment
  std::vector<GiNaC::ex> potential;   // per segment (gravity)
  /// Intermediate quantities M and F refer to by symbol, in dependency
  /// order (the running sums of the Jacobian form, models without
  /// constraints only): every kernel program that reads M or F starts with
  /// them (unused ones are not emitted).
  std::vector<std::pair<GiNaC::symbol, GiNaC::ex>> lets;
};

Dynamics derive(const Model& model, Derivation derivation);

/// `e` with the lets of `d` substituted: M and F in the model's symbols only
/// (for numerical checks).
GiNaC::ex inline_lets(const Dynamics& d, const GiNaC::ex& e);

}  // namespace biodyn::gen
