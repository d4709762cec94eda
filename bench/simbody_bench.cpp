// Right-hand side of the forward dynamics, biodyn against Simbody and
// MuJoCo, on the planar chain pendulum_chain_N (N = the chain models linked
// into this program; see BIODYN_BENCH_CHAINS in bench/CMakeLists.txt):
//
//   rhs/biodyn/N    biodyn::forward_dynamics: qdd from q, qd, u (generated
//                   kernels, Cholesky of M)
//   rhs/simbody/N   the same system as a Simbody MultibodySystem of N pin
//                   joints (uniform gravity, joint torques u as mobility
//                   forces): set Q and U, realize(Stage::Acceleration), which
//                   is what a Simbody integrator does per evaluation
//                   (kinematics, forces, articulated-body O(N) solve)
//   rhs/mujoco/N    the same system as a MuJoCo model of N hinges about z
//                   (bench/mujoco_chain.cpp: no geoms, contacts and
//                   constraints disabled; torques as qfrc_applied): set qpos,
//                   qvel, mj_forward, which is what MuJoCo's integrators run
//                   per step (composite-rigid-body mass matrix, its sparse
//                   factorisation, recursive Newton-Euler bias)
//
// Masses and lengths are drawn at random (the same for all). Before timing,
// all three give qdd at the same random state, compared to a relative 1e-10
// (the program exits with status 1 otherwise). MuJoCo's own rounding grows
// faster with N than biodyn's and Simbody's (at N = 60 its accelerations
// leave a residual |M qdd - F - B u| / |F + B u| of about 3e-13 in the
// chain's equations, biodyn's and Simbody's under 1e-15, and differ from
// them by about 3e-10 at a condition number of M about 2e4), so for MuJoCo
// a larger difference passes when that backward error is under 1e-12: it
// then solves the same equations to its precision. Both figures are
// printed. Simbody's and MuJoCo's
// coordinates are relative joint angles, biodyn's absolute link angles:
// q_abs_i = sum_{j <= i} q_rel_j, the same for rates and accelerations, and
// the torque u_i acts on the relative angle in all three.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "biodyn/dynamics.hpp"
#include "biodyn/model.hpp"
#include "biodyn/registry.hpp"
#include "mujoco_chain.hpp"
#include "simbody_chain.hpp"

namespace {

struct Case {
  int n;
  biodyn::Model model;
  biodyn::Data data;
  std::unique_ptr<SimbodyChain> simbody;
  std::unique_ptr<MujocoChain> mujoco;
  std::vector<double> q_rel, u_rel, udot;
  explicit Case(const biodyn::ModelInfo& info, int links) : n(links), model(info), data(model) {}
};

std::unique_ptr<Case> make_case(int n, unsigned seed) {
  auto c = std::make_unique<Case>(biodyn::find_model("pendulum_chain_" + std::to_string(n)), n);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  // Unequal links, so that an index slip between the two systems shows.
  std::vector<std::pair<std::string, double>> values;
  for (int i = 1; i <= n; ++i) {
    values.emplace_back("m" + std::to_string(i), 1.25 + 0.75 * unit(rng));
    values.emplace_back("L" + std::to_string(i), 0.5 + 0.2 * unit(rng));
  }
  c->model = c->model.with_parameters(values);
  const biodyn::Model& model = c->model;
  const auto p = [&](const std::string& name) { return model.parameters()[model.parameter_index(name)]; };
  std::vector<double> m(n), L(n), torque(n);
  for (int i = 0; i < n; ++i) m[i] = p("m" + std::to_string(i + 1)), L[i] = p("L" + std::to_string(i + 1));
  c->simbody = std::make_unique<SimbodyChain>(m, L, p("g"));
  c->mujoco = std::make_unique<MujocoChain>(m, L, p("g"));
  c->q_rel.resize(n);
  c->u_rel.resize(n);
  c->udot.resize(n);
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
  c->simbody->set_torques(torque.data());
  c->mujoco->set_torques(torque.data());
  return c;
}

// max |qdd_biodyn - qdd_other| / max |qdd|, for the relative accelerations
// `udot` of another engine.
double difference(const Case& c, const std::vector<double>& udot) {
  double qdd_abs = 0, worst = 0, scale = 0;
  for (int i = 0; i < c.n; ++i) {
    qdd_abs += udot[i];
    worst = std::max(worst, std::abs(qdd_abs - c.data.qdd[i]));
    scale = std::max(scale, std::abs(c.data.qdd[i]));
  }
  return worst / scale;
}

// |M_r a - F_r - B_r u| / |F_r + B_r u| for the absolute accelerations made
// from the relative ones `udot`, with biodyn's M_r, F_r, B_r at the state
// (forward_dynamics has run): the backward error of another engine's solve.
double residual(const Case& c, const std::vector<double>& udot) {
  Eigen::VectorXd a(c.n), rhs = c.data.reduced_forcing + c.data.reduced_input_matrix * c.data.u;
  double sum = 0;
  for (int i = 0; i < c.n; ++i) a[i] = sum += udot[i];
  return (c.data.reduced_mass_matrix * a - rhs).norm() / rhs.norm();
}

void bm_biodyn(benchmark::State& state, Case* c) {
  for (auto _ : state) {
    biodyn::forward_dynamics(c->model, c->data);
    benchmark::DoNotOptimize(c->data.qdd.data());
    benchmark::ClobberMemory();
  }
  state.counters["N"] = c->n;
}

void bm_mujoco(benchmark::State& state, Case* c) {
  for (auto _ : state) {
    c->mujoco->accelerations(c->q_rel.data(), c->u_rel.data(), c->udot.data());
    benchmark::DoNotOptimize(c->udot.data());
    benchmark::ClobberMemory();
  }
  state.counters["N"] = c->n;
}

void bm_simbody(benchmark::State& state, Case* c) {
  for (auto _ : state) {
    c->simbody->accelerations(c->q_rel.data(), c->u_rel.data(), c->udot.data());
    benchmark::DoNotOptimize(c->udot.data());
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
    Case& c = *cases.back();
    biodyn::forward_dynamics(c.model, c.data);
    c.simbody->accelerations(c.q_rel.data(), c.u_rel.data(), c.udot.data());
    const double simbody = difference(c, c.udot);
    c.mujoco->accelerations(c.q_rel.data(), c.u_rel.data(), c.udot.data());
    const double mujoco = difference(c, c.udot);
    const double mujoco_residual = residual(c, c.udot);
    std::printf("pendulum_chain_%d: max |qdd_biodyn - qdd_other| / max |qdd|: Simbody %.3g, MuJoCo %.3g "
                "(MuJoCo's residual in biodyn's equations %.3g)\n",
                n, simbody, mujoco, mujoco_residual);
    const bool mujoco_agrees = mujoco <= 1e-10 || mujoco_residual <= 1e-12;
    for (const auto& [who, error, agrees] :
         {std::tuple{"Simbody", simbody, simbody <= 1e-10}, std::tuple{"MuJoCo", mujoco, mujoco_agrees}}) {
      if (!agrees) {
        std::fprintf(stderr, "simbody_bench: pendulum_chain_%d: biodyn and %s disagree (%.3g > 1e-10)\n", n, who,
                     error);
        return 1;
      }
    }
  }
  std::sort(cases.begin(), cases.end(), [](const auto& a, const auto& b) { return a->n < b->n; });
  for (auto& c : cases) {
    benchmark::RegisterBenchmark(("rhs/biodyn/" + std::to_string(c->n)).c_str(), bm_biodyn, c.get());
    benchmark::RegisterBenchmark(("rhs/simbody/" + std::to_string(c->n)).c_str(), bm_simbody, c.get());
    benchmark::RegisterBenchmark(("rhs/mujoco/" + std::to_string(c->n)).c_str(), bm_mujoco, c.get());
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
