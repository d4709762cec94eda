// The generic pendulum_chain_N model (shared/spec/models.md section 4),
// written as an ordinary model file so that it goes through the same parse,
// derive and emit path as every other model.
#pragma once

#include <string>

namespace biodyn::gen {

/// A planar chain of n uniform links hanging from a fixed pin at the origin.
/// q_i is the absolute angle of link i from the downward vertical
/// (counter-clockwise); joint i+1 = joint i + L_i (sin q_i, -cos q_i);
/// input u_i is the torque at joint i, conjugate to q_i - q_{i-1}.
std::string pendulum_chain_yaml(int n);

}  // namespace biodyn::gen
