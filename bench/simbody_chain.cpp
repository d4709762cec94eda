#include "simbody_chain.hpp"

#include <Simbody.h>

struct SimbodyChain::Impl {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  std::unique_ptr<SimTK::Force::DiscreteForces> torques;
  SimTK::State state;
  int n = 0;
};

SimbodyChain::SimbodyChain(const std::vector<double>& m, const std::vector<double>& L, double g)
    : impl_(std::make_unique<Impl>()) {
  Impl& c = *impl_;
  c.n = static_cast<int>(m.size());
  SimTK::Force::UniformGravity gravity(c.forces, c.matter, SimTK::Vec3(0, -g, 0));
  c.torques = std::make_unique<SimTK::Force::DiscreteForces>(c.forces, c.matter);
  SimTK::MobilizedBody parent = c.matter.Ground();
  double parent_length = 0;
  for (int i = 0; i < c.n; ++i) {
    const SimTK::Vec3 com(0, -L[i] / 2, 0);
    const double I = m[i] * L[i] * L[i] / 12;
    const SimTK::Inertia about_com(I, 0, I);  // thin rod along y: Ixx = Izz, Iyy = 0
    const SimTK::Body::Rigid body(SimTK::MassProperties(m[i], com, about_com.shiftFromMassCenter(com, m[i])));
    parent = SimTK::MobilizedBody::Pin(parent, SimTK::Transform(SimTK::Vec3(0, -parent_length, 0)), body,
                                       SimTK::Transform());
    parent_length = L[i];
  }
  c.state = c.system.realizeTopology();
}

SimbodyChain::~SimbodyChain() = default;

void SimbodyChain::set_torques(const double* tau) {
  SimTK::Vector f(impl_->n);
  for (int i = 0; i < impl_->n; ++i) f[i] = tau[i];
  impl_->torques->setAllMobilityForces(impl_->state, f);
}

void SimbodyChain::accelerations(const double* q, const double* u, double* udot) {
  Impl& c = *impl_;
  SimTK::Vector& Q = c.state.updQ();  // invalidates the position stage: everything is recomputed
  for (int i = 0; i < c.n; ++i) Q[i] = q[i];
  SimTK::Vector& U = c.state.updU();
  for (int i = 0; i < c.n; ++i) U[i] = u[i];
  c.system.realize(c.state, SimTK::Stage::Acceleration);
  const SimTK::Vector& a = c.state.getUDot();
  for (int i = 0; i < c.n; ++i) udot[i] = a[i];
}
