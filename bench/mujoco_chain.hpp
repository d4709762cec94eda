// The planar pendulum chain as a MuJoCo model (Debian libmujoco-dev, 2.2):
// N bodies in series, each with one hinge about z, no geoms (so no contacts),
// contacts and the constraint solver's extras disabled. The benchmark sees
// only this interface.
#pragma once

#include <memory>
#include <string>
#include <vector>

class MujocoChain {
 public:
  // Link i: mass m[i], length L[i], centre of mass halfway, inertia
  // m L^2 / 12 about z through it; hinged about z at the end of link i - 1
  // (the first at the origin), hanging along -y at zero angle; gravity
  // (0, -g, 0). Throws std::runtime_error with MuJoCo's message when the
  // model does not load.
  MujocoChain(const std::vector<double>& m, const std::vector<double>& L, double g);
  ~MujocoChain();
  MujocoChain(const MujocoChain&) = delete;
  MujocoChain& operator=(const MujocoChain&) = delete;

  /// The MJCF text of the model.
  const std::string& xml() const;
  /// Joint torques (applied generalised forces), one per hinge.
  void set_torques(const double* tau);
  /// Sets the relative joint angles q and rates u, runs mj_forward (what
  /// MuJoCo's integrators run per step: kinematics, composite-rigid-body mass
  /// matrix and its sparse factorisation, recursive Newton-Euler bias,
  /// accelerations) and copies qacc.
  void accelerations(const double* q, const double* u, double* qacc);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};
