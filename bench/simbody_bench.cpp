// Right-hand side of the forward dynamics, biodyn against Simbody, on the
// planar chain pendulum_chain_N (N = the chain models linked into this
// program; see BIODYN_BENCH_CHAINS in bench/CMakeLists.txt):
//
//   rhs/biodyn/N    biodyn::forward_dynamics: qdd from q, qd, u (generated
//                   kernels, Cholesky of M)
//   rhs/simbody/N   the same system as a Simbody MultibodySystem of N pin
//                   joints (uniform gravity, joint torques u as mobility
//                   forces): set Q and U, realize(Stage::Acceleration), which
//                   is what a Simbody integrator does per evaluation
//                   (kinematics, forces, articulated-body O(N) solve)
//
// Before timing, both give qdd at the same random state, compared to a
// relative 1e-10 (the program exits with status 1 otherwise). Simbody's
// coordinates are relative joint angles, biodyn's absolute link angles:
// q_abs_i = sum_{j <= i} q_rel_j, the same for rates and accelerations, and
// the torque u_i acts on the relative angle in both.
#include <Simbody.h>
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "biodyn/dynamics.hpp"
#include "biodyn/model.hpp"
#include "biodyn/registry.hpp"

namespace {

struct SimbodyChain {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  std::unique_ptr<SimTK::Force::DiscreteForces> torques;
  SimTK::State state;
};

// Link i: mass m_i, length L_i, centre of mass halfway, inertia m L^2 / 12
// about the centre (a thin rod along the body's y axis), pinned about z at
// the end of link i - 1, hanging along -y at q = 0; gravity -g y.
std::unique_ptr<SimbodyChain> make_simbody(const biodyn::Model& model, int n) {
  auto c = std::make_unique<SimbodyChain>();
  const double g = model.parameters()[model.parameter_index("g")];
  SimTK::Force::UniformGravity gravity(c->forces, c->matter, SimTK::Vec3(0, -g, 0));
  c->torques = std::make_unique<SimTK::Force::DiscreteForces>(c->forces, c->matter);
  SimTK::MobilizedBody parent = c->matter.Ground();
  double parent_length = 0;
  for (int i = 1; i <= n; ++i) {
    const double m = model.parameters()[model.parameter_index("m" + std::to_string(i))];
    const double L = model.parameters()[model.parameter_index("L" + std::to_string(i))];
    const SimTK::Vec3 com(0, -L / 2, 0);
    const double I = m * L * L / 12;
    const SimTK::Inertia about_com(I, 0, I);  // rod along y: Ixx = Izz, Iyy = 0
    const SimTK::Body::Rigid body(SimTK::MassProperties(m, com, about_com.shiftFromMassCenter(com, m)));
    parent = SimTK::MobilizedBody::Pin(parent, SimTK::Transform(SimTK::Vec3(0, -parent_length, 0)), body,
                                       SimTK::Transform());
    parent_length = L;
  }
  c->state = c->system.realizeTopology();
  return c;
}

struct Case {
  int n;
  biodyn::Model model;
  biodyn::Data data;
  std::unique_ptr<SimbodyChain> simbody;
  SimTK::Vector q_rel, u_rel;
  explicit Case(const biodyn::ModelInfo& info, int links) : n(links), model(info), data(model) {}
};

void set_simbody(Case& c) {
  c.simbody->state.updQ() = c.q_rel;
  c.simbody->state.updU() = c.u_rel;
}

std::unique_ptr<Case> make_case(int n, unsigned seed) {
  auto c = std::make_unique<Case>(biodyn::find_model("pendulum_chain_" + std::to_string(n)), n);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  c->simbody = make_simbody(c->model, n);
  c->q_rel.resize(n);
  c->u_rel.resize(n);
  SimTK::Vector torque(n);
  double q_abs = 0, qd_abs = 0;
  for (int i = 0; i < n; ++i) {
    c->q_rel[i] = unit(rng);
    c->u_rel[i] = unit(rng);
    q_abs += c->q_rel[i];
    qd_abs += c->u_rel[i];
    c->data.q[i] = q_abs;
    c->data.qd[i] = qd_abs;
    c->data.u[i] = torque[i] = unit(rng);
  }
  c->torques->setAllMobilityForces(c->simbody->state, torque);
  set_simbody(*c);
  return c;
}

// max |qdd_biodyn - qdd_simbody| / max |qdd|.
double compare(Case& c) {
  biodyn::forward_dynamics(c.model, c.data);
  set_simbody(c);
  c.simbody->system.realize(c.simbody->state, SimTK::Stage::Acceleration);
  const SimTK::Vector& udot = c.simbody->state.getUDot();
  double qdd_abs = 0, worst = 0, scale = 0;
  for (int i = 0; i < c.n; ++i) {
    qdd_abs += udot[i];
    worst = std::max(worst, std::abs(qdd_abs - c.data.qdd[i]));
    scale = std::max(scale, std::abs(c.data.qdd[i]));
  }
  return worst / scale;
}

void bm_biodyn(benchmark::State& state, Case* c) {
  for (auto _ : state) {
    biodyn::forward_dynamics(c->model, c->data);
    benchmark::DoNotOptimize(c->data.qdd.data());
    benchmark::ClobberMemory();
  }
  state.counters["N"] = c->n;
}

void bm_simbody(benchmark::State& state, Case* c) {
  SimTK::State& s = c->simbody->state;
  for (auto _ : state) {
    set_simbody(*c);  // invalidates the position stage: everything is recomputed
    c->simbody->system.realize(s, SimTK::Stage::Acceleration);
    benchmark::DoNotOptimize(s.getUDot()[0]);
    benchmark::ClobberMemory();
  }
  state.counters["N"] = c->n;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::vector<std::unique_ptr<Case>> cases;
  for (const biodyn::ModelInfo* info : biodyn::registered_models()) {
    const std::string name = info->name;
    if (name.rfind("pendulum_chain_", 0) != 0) continue;
    const int n = std::stoi(name.substr(15));
    cases.push_back(make_case(n, 20261213u + n));
    const double error = compare(*cases.back());
    std::printf("pendulum_chain_%d: max |qdd_biodyn - qdd_simbody| / max |qdd| = %.3g\n", n, error);
    if (!(error <= 1e-10)) {
      std::fprintf(stderr, "simbody_bench: pendulum_chain_%d: biodyn and Simbody disagree (%.3g > 1e-10)\n", n,
                   error);
      return 1;
    }
  }
  std::sort(cases.begin(), cases.end(), [](const auto& a, const auto& b) { return a->n < b->n; });
  for (auto& c : cases) {
    benchmark::RegisterBenchmark(("rhs/biodyn/" + std::to_string(c->n)).c_str(), bm_biodyn, c.get());
    benchmark::RegisterBenchmark(("rhs/simbody/" + std::to_string(c->n)).c_str(), bm_simbody, c.get());
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
