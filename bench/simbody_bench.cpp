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
// Masses and lengths are drawn at random (the same for both). Before timing,
// both give qdd at the same random state, compared to a
// relative 1e-10 (the program exits with status 1 otherwise). Simbody's
// coordinates are relative joint angles, biodyn's absolute link angles:
// q_abs_i = sum_{j <= i} q_rel_j, the same for rates and accelerations, and
// the torque u_i acts on the relative angle in both.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "biodyn/dynamics.hpp"
#include "biodyn/model.hpp"
#include "biodyn/registry.hpp"
#include "simbody_chain.hpp"

namespace {

struct Case {
  int n;
  biodyn::Model model;
  biodyn::Data data;
  std::unique_ptr<SimbodyChain> simbody;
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
  return c;
}

// max |qdd_biodyn - qdd_simbody| / max |qdd|.
double compare(Case& c) {
  biodyn::forward_dynamics(c.model, c.data);
  c.simbody->accelerations(c.q_rel.data(), c.u_rel.data(), c.udot.data());
  const std::vector<double>& udot = c.udot;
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
