// Helpers the cycling studies share: sweeping the crank through a revolution
// with the loops closed at every step, and unit conversions.
#pragma once

#include <functional>
#include <string>

#include "biodyn/dynamics.hpp"

namespace biodyn::studies {

inline double deg(double rad) { return rad * 180.0 / 3.14159265358979323846; }
inline double rad(double deg) { return deg * 3.14159265358979323846 / 180.0; }

/// Assembles `model` at the independent coordinates `q_independent` (the
/// crank angle among them) and turns the crank (independent coordinate
/// "theta4") through `turn` radians in `steps` equal steps, closing the loops
/// from the previous solution at each (branch continuity). `visit(step,
/// theta4)` is called at the start (step 0) and after every step, with
/// data.q consistent; it may fill data.qd and call the dynamics. A failure
/// is rethrown as an Error naming the crank angle and the changed parameters.
void sweep_crank(const Model& model, Data& data, const Eigen::VectorXd& q_independent, int steps, double turn,
                 const std::function<void(int step, double theta4)>& visit);

/// A root of f in [a, b], where f(a) = fa and f(b) = fb have opposite signs
/// (or one is zero), to `tolerance` in the argument (TOMS 748, Boost.Math).
double refine_root(const std::function<double(double)>& f, double a, double b, double fa, double fb, double tolerance);

/// The message of `e` with the crank angle and the changed parameters added.
std::string at_crank_angle(const Model& model, double theta4, const std::exception& e);

}  // namespace biodyn::studies
