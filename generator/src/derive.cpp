#include "derive.hpp"

namespace biodyn::gen {
namespace {

using GiNaC::ex;

// d e / dt for an expression of q and q' (no accelerations needed here).
ex time_derivative_q(const Model& model, const ex& e) {
  ex out = 0;
  for (const auto& c : model.coordinates) {
    const ex d = GiNaC::diff(e, c.q);
    if (!d.is_zero()) out += d * c.qd;
  }
  return out;
}

ex rate_of(const Model& model, const ex& e) { return time_derivative_q(model, e); }

// Generalised forces of the passive loads: Q = magnitude * d(conjugate)/dq,
// or J_point^T f for a force at a point.
void add_passive_loads(const Model& model, GiNaC::matrix& forcing) {
  for (const auto& load : model.loads) {
    for (size_t i = 0; i < model.coordinates.size(); ++i) {
      const GiNaC::symbol& q = model.coordinates[i].q;
      if (load.at_point) {
        forcing(i, 0) += load.force_x * GiNaC::diff(load.point_x, q) + load.force_y * GiNaC::diff(load.point_y, q);
      } else {
        forcing(i, 0) += load.magnitude * GiNaC::diff(load.conjugate, q);
      }
    }
  }
}

}  // namespace

Dynamics derive(const Model& model, Derivation derivation) {
  const size_t n = model.coordinates.size();
  const size_t nu = model.inputs.size();
  const size_t nc = model.constraints.size();
  Dynamics d{GiNaC::matrix(n, n),  GiNaC::matrix(n, 1), GiNaC::matrix(n, nu), GiNaC::matrix(nc, 1),
             GiNaC::matrix(nc, n), GiNaC::matrix(nc, 1), GiNaC::matrix(n, 1), {}, {}};

  for (const auto& s : model.segments) {
    const ex vx = rate_of(model, s.com_x);
    const ex vy = rate_of(model, s.com_y);
    const ex w = rate_of(model, s.angle);
    d.kinetic.push_back(s.mass * (vx * vx + vy * vy) / 2 + s.inertia * w * w / 2);
    d.potential.push_back(-s.mass * (model.gravity_x * s.com_x + model.gravity_y * s.com_y));
  }

  if (derivation == Derivation::kLagrange) {
    for (size_t k = 0; k < model.segments.size(); ++k) {
      const ex& t = d.kinetic[k];
      for (size_t i = 0; i < n; ++i) {
        const ex dt_dqd = GiNaC::diff(t, model.coordinates[i].qd);
        if (dt_dqd.is_zero()) continue;
        for (size_t j = 0; j < n; ++j) {
          d.mass_matrix(i, j) += GiNaC::diff(dt_dqd, model.coordinates[j].qd);
          // d/dt dT/dqd_i = M_ij qdd_j + (d2T / dqd_i dq_j) qd_j
          d.forcing(i, 0) -= GiNaC::diff(dt_dqd, model.coordinates[j].q) * model.coordinates[j].qd;
        }
      }
      for (size_t i = 0; i < n; ++i) d.forcing(i, 0) += GiNaC::diff(t, model.coordinates[i].q);
    }
  } else {
    for (const auto& s : model.segments) {
      std::vector<ex> jx(n), jy(n), jw(n);
      for (size_t i = 0; i < n; ++i) {
        jx[i] = GiNaC::diff(s.com_x, model.coordinates[i].q);
        jy[i] = GiNaC::diff(s.com_y, model.coordinates[i].q);
        jw[i] = GiNaC::diff(s.angle, model.coordinates[i].q);
      }
      // (dJ/dt) q' for the centre of mass and the angle.
      ex ax = 0, ay = 0, aw = 0;
      for (size_t i = 0; i < n; ++i) {
        const auto& qd = model.coordinates[i].qd;
        if (!jx[i].is_zero()) ax += time_derivative_q(model, jx[i]) * qd;
        if (!jy[i].is_zero()) ay += time_derivative_q(model, jy[i]) * qd;
        if (!jw[i].is_zero()) aw += time_derivative_q(model, jw[i]) * qd;
      }
      for (size_t i = 0; i < n; ++i) {
        if (jx[i].is_zero() && jy[i].is_zero() && jw[i].is_zero()) continue;
        for (size_t j = 0; j < n; ++j) {
          const ex mij = s.mass * (jx[i] * jx[j] + jy[i] * jy[j]) + s.inertia * jw[i] * jw[j];
          if (!mij.is_zero()) d.mass_matrix(i, j) += mij;
        }
        d.forcing(i, 0) -= s.mass * (jx[i] * ax + jy[i] * ay) + s.inertia * jw[i] * aw;
      }
    }
  }

  for (size_t k = 0; k < model.segments.size(); ++k)
    for (size_t i = 0; i < n; ++i) d.forcing(i, 0) -= GiNaC::diff(d.potential[k], model.coordinates[i].q);
  add_passive_loads(model, d.passive_forces);
  for (size_t i = 0; i < n; ++i) d.forcing(i, 0) += d.passive_forces(i, 0);

  for (size_t j = 0; j < nu; ++j)
    for (size_t i = 0; i < n; ++i) d.input_matrix(i, j) = GiNaC::diff(model.inputs[j].conjugate, model.coordinates[i].q);

  for (size_t r = 0; r < nc; ++r) {
    d.constraints(r, 0) = model.constraints[r];
    ex velocity = 0;  // J_r q'
    for (size_t i = 0; i < n; ++i) {
      d.constraint_jacobian(r, i) = GiNaC::diff(model.constraints[r], model.coordinates[i].q);
      velocity += d.constraint_jacobian(r, i) * model.coordinates[i].qd;
    }
    d.constraint_bias(r, 0) = -time_derivative_q(model, velocity);
  }
  return d;
}

}  // namespace biodyn::gen
