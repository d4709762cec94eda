// Hill-type muscle-tendon units after De Groote, Kinney, Rao and Fregly 2016
// (Ann Biomed Eng 44:2922, supplement S1-S3; the formulation OpenSim Moco
// uses): normalised curves, first-order activation dynamics, and one
// muscle-tendon unit with a rigid or a compliant tendon, pennation by
// constant fibre thickness.
//
// The published constants are used as published, without renormalising:
// the curves' own values where a textbook Hill model has 1 or 0 are
//   active_force_length(1) = 0.99933, force_velocity(0) = 1.00232,
//   tendon_force_length(1) = -0.01175 (k_T = 35; -0.013 for k_T = 33.94, the
//   stiffness with 4.9 % strain at F_max),
// so the isometric force at optimal length and full activation is
// F_max * 0.99933 * 1.00232 * cos(alpha_opt) (+ the passive force, 0 at
// optimal length), and a tendon at its slack length pulls -0.0118 F_max.
// biodyn computes with these curves exactly; a compliant tendon's state is
// its normalised force, from which its length follows by the inverse curve
// (the tendon reaches zero force at 1.00138 slack lengths).
#pragma once

#include <span>

#include "biodyn/model.hpp"

namespace biodyn::muscle {

/// De Groote 2016's smoothing of the activation/deactivation switch (eq. 2,
/// b = 0.1 as published; Moco recommends 10 for sharper switching).
inline constexpr double kActivationSmoothing = 0.1;

/// f_L^act(l~M): De Groote's three Gaussians (the denominators squared).
double active_force_length(double l_norm);
/// f_PE(l~M) = (exp(k_PE (l~M - 1) / e0) - 1) / (exp(k_PE) - 1), k_PE = 4, e0 = 0.6.
double passive_force_length(double l_norm);
/// f_V(v~M) = d1 log(d2 v~M + d3 + sqrt((d2 v~M + d3)^2 + 1)) + d4; v~M = v / v_max
/// (optimal fibre lengths per second over v_max), shortening < 0.
double force_velocity(double v_norm);
/// v~M with f_V(v~M) = f (defined for every f).
double force_velocity_inverse(double f);
/// f_T(l~T) = c1 exp(k_T (l~T - c2)) - c3, c1 = 0.2, c2 = 0.995, c3 = 0.25.
double tendon_force_length(double lt_norm, double k_t = 35);
/// l~T with f_T(l~T) = f (f > -0.25).
double tendon_force_length_inverse(double f, double k_t = 35);
/// df_T/dl~T = k_T (f_T + c3).
double tendon_force_length_slope(double lt_norm, double k_t = 35);
/// da/dt = (e - a) [ (0.5 + 0.5 tanh(b (e - a))) / (tau_act (0.5 + 1.5 a))
///                 + (0.5 - 0.5 tanh(b (e - a))) (0.5 + 1.5 a) / tau_deact ]
/// (De Groote 2016 eq. 1-2), b = smoothing.
double activation_rate(double e, double a, double tau_act, double tau_deact, double smoothing = kActivationSmoothing);

/// One muscle's parameters (a column of the muscle_parameters kernel).
struct Parameters {
  double max_isometric_force = 0;       ///< N
  double optimal_fiber_length = 0;      ///< m
  double tendon_slack_length = 0;       ///< m
  double pennation_angle = 0;           ///< at optimal fibre length, rad
  double max_contraction_velocity = 10; ///< optimal fibre lengths per second
  double activation_time = 0.015;       ///< s
  double deactivation_time = 0.060;     ///< s
  double tendon_stiffness = 35;         ///< k_T
  bool compliant_tendon = false;
  /// From kNumMuscleParameters values in MuscleParameter order.
  static Parameters from_column(const double* column, bool compliant_tendon);
};

/// The state of one muscle-tendon unit at a musculotendon length and
/// lengthening velocity.
struct Values {
  double fiber_length = 0;      ///< l_M, m
  double fiber_velocity = 0;    ///< dl_M/dt, m/s (lengthening > 0)
  double pennation = 0;         ///< alpha, rad
  double tendon_length = 0;     ///< l_T, m
  double tendon_force = 0;      ///< F_T, N
  /// d(F_T / F_max)/dt of a compliant tendon (1/s); 0 for a rigid one.
  double tendon_force_rate = 0;
};

/// Evaluates a muscle at musculotendon length `length` (m), lengthening
/// velocity `velocity` (m/s) and activation a. Rigid tendon: l_T = l_slack,
/// the fibre follows the geometry (l_M cos alpha = L - l_slack, constant
/// thickness l_M sin alpha = l_opt sin alpha_opt), F_T = F_max (a f_L f_V +
/// f_PE) cos alpha. Compliant tendon: F_T = F_max * tendon_force (the
/// state), l_T = l_slack f_T^-1, and the fibre velocity solves the fibre's
/// equilibrium through the force-velocity inverse, its argument kept within
/// f_V([-1, 1]) (|fibre velocity| <= v_max: the bound where a f_L -> 0
/// would make it infinite). Throws Error (naming `name`) when the fibre
/// would be shorter than its thickness (no pennation angle fits).
Values evaluate(const Parameters& p, double length, double velocity, double activation, double tendon_force,
                const char* name);

/// The normalised tendon force of a compliant muscle in static equilibrium
/// (fibre velocity 0) at musculotendon length `length` and activation a:
/// f_T(l~T) = (a f_L f_V(0) + f_PE) cos alpha (bisection to 1e-15).
double equilibrium_tendon_force(const Parameters& p, double length, double activation, const char* name);

/// The muscle states of a model: one activation per muscle, then one
/// normalised tendon force per compliant muscle (in muscle order).
int num_states(const ModelInfo& info);

/// At data.q and data.qd (consistent) and the excitations in data.u:
/// fills data's muscle vectors (excitation, activation, lengths, velocities,
/// fibre lengths and velocities, tendon forces, musculotendon powers) from
/// the states x (num_states), writes their rates into xdot (if not null),
/// and returns the muscles' total power into the skeleton (W). Throws Error
/// for an excitation outside [0, 1] or an impossible fibre length.
double evaluate_muscles(const Model& model, Data& data, const double* x, double* xdot);

/// Replaces the excitations in data.u by the tendon forces (the mechanics'
/// view of a muscle input) or puts the excitations back.
void use_tendon_forces(const Model& model, Data& data);
void use_excitations(const Model& model, Data& data);

/// Initial states in x (num_states) at data.q: activations equal to the
/// excitations in data.u, compliant tendons in static equilibrium.
void initial_states(const Model& model, Data& data, double* x);

}  // namespace biodyn::muscle
