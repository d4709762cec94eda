// The planar pendulum chain as a Simbody system, behind an interface free of
// Simbody's headers: Debian's Simbody 3.7 headers do not compile as C++20
// (ambiguous reversed operator==), so simbody_chain.cpp is built as C++17
// and the benchmark (C++20, biodyn's headers) sees only this.
#pragma once

#include <memory>
#include <vector>

class SimbodyChain {
 public:
  // Link i: mass m[i], length L[i], centre of mass halfway, inertia
  // m L^2 / 12 about it; pinned about z at the end of link i - 1 (the first
  // at the origin), hanging along -y at zero angle; gravity (0, -g, 0).
  SimbodyChain(const std::vector<double>& m, const std::vector<double>& L, double g);
  ~SimbodyChain();
  SimbodyChain(const SimbodyChain&) = delete;
  SimbodyChain& operator=(const SimbodyChain&) = delete;

  /// Joint torques (mobility forces), one per pin.
  void set_torques(const double* tau);
  /// Sets the relative joint angles q and rates u, realizes the state to
  /// Stage::Acceleration (kinematics, forces, articulated-body solve: a
  /// Simbody integrator's right-hand side) and copies udot.
  void accelerations(const double* q, const double* u, double* udot);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};
