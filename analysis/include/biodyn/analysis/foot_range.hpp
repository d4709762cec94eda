// The physical range of a foot of bicycle_3dof (defined in foot_range.cpp,
// used by the g-function contours too).
#pragma once

#include <array>
#include <vector>

#include "biodyn/model.hpp"

namespace biodyn::studies {

/// The physical range of one foot at one crank angle theta4 (rad): the arcs
/// [min, max] of theta3 (rad, min in [-pi, pi), max - min <= 2 pi) where the
/// loop closes and phi lies in [gamma1, gamma2]; the loop-closure set is
/// scanned every `scan_step` rad and the ends bisected.
std::vector<std::array<double, 2>> physical_foot_range(const Model& model, bool right_leg, double theta4,
                                                       double scan_step);

}  // namespace biodyn::studies
