// The loop_ladder_N model (issue 6): N planar four-bar loops in series, a
// closed-loop benchmark that grows like pendulum_chain_N. Written as an
// ordinary model file so that it goes through the same parse, derive and
// emit path as every other model.
#pragma once

#include <string>

namespace biodyn::gen {

/// How the ladder's bodies are described.
enum class LadderCoordinates {
  kAngles,  // absolute angle of every link: 3N coordinates, 2N constraints
  kBodies,  // x, y, angle of every body's centre of mass: 9N coordinates, 8N constraints
};

/// Two rails of n uniform links hanging from pins at (0, 0) and (w, 0),
/// joined at every joint by a rung of length w: cell k (rail links k, rungs
/// k-1 and k, the ground for k = 1) is a four-bar loop. The left rails'
/// angles are independent (N degrees of freedom); the dependent Jacobian is
/// one coupled block of 2N (angles) or 8N (bodies) coordinates.
/// Named loop_ladder_N or loop_ladder_bodies_N.
std::string loop_ladder_yaml(int n, LadderCoordinates coordinates);

}  // namespace biodyn::gen
