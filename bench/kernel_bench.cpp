// Runtime benchmark, per registered model (biodyn::registered_models()), at a
// consistent random state (independent coordinates near the reference
// configuration, loops closed by assemble, dependent rates from
// solve_velocities, random independent rates and inputs; fixed seed):
//
//   forward_dynamics/<model>      reduced forward dynamics (M_r, F_r, B_r
//                                 kernels, Cholesky, A and b kernels)
//   mass_matrix/<model>           the full-coordinate mass_matrix kernel alone
//   reduced_mass_matrix/<model>   the reduced_mass_matrix kernel alone
//   solve_positions/<model>/step  Newton from the previous solution after the
//                                 independent coordinates moved by `step`
//                                 (1e-3 or 1e-2 rad or m): the branch
//                                 continuity case of a time step. Only for
//                                 models with constraints.
//   forward_dynamics_{dense,sparse}/<model>   forward_dynamics with
//                                 Data::solver forced (the crossover of
//                                 issue 6; models without reduced kernels
//                                 solve the augmented system)
//   solve_positions_{dense,sparse}/<model>    solve_positions, step 1e-3
//   implicit_residual, residual_jacobian, lagrangian_hessian/<model>
//                                 the optimal-control kernels at one
//                                 collocation point (random accelerations and
//                                 multipliers), for models that have them
//
// Built twice: kernel_bench (the shipped models) and, with
// -DBIODYN_BENCH_SCALE_MODELS=ON, scale_bench (large chains and ladders).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/model.hpp"
#include "biodyn/registry.hpp"

namespace {

struct Fixture {
  explicit Fixture(const biodyn::ModelInfo& info) : model(info), data(model) {}
  biodyn::Model model;
  biodyn::Data data;  // consistent state (q, qd, u)
};

// A consistent random state. The independent coordinates are drawn within
// +-amplitude of their guesses; if the loops cannot close there (or close on
// the wrong branch) the amplitude is halved.
std::unique_ptr<Fixture> make_fixture(const biodyn::ModelInfo& info, unsigned seed) {
  auto f = std::make_unique<Fixture>(info);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int ni = info.num_independent;
  std::vector<double> q_ind(ni);
  for (double amplitude = 0.3;; amplitude *= 0.5) {
    for (int k = 0; k < ni; ++k) q_ind[k] = info.coordinates[info.independent_index[k]].guess + amplitude * unit(rng);
    try {
      biodyn::assemble(f->model, f->data, q_ind.data());
      break;
    } catch (const biodyn::Error&) {
      if (amplitude < 1e-3) throw;
    }
  }
  f->data.qd.setZero();
  for (int k = 0; k < ni; ++k) f->data.qd[info.independent_index[k]] = unit(rng);
  biodyn::solve_velocities(f->model, f->data);
  for (int k = 0; k < info.num_inputs; ++k) f->data.u[k] = unit(rng);
  return f;
}

void add_sizes(benchmark::State& state, const biodyn::ModelInfo& info) {
  state.counters["nq"] = info.num_coordinates;
  state.counters["ni"] = info.num_independent;
  state.counters["nd"] = info.num_dependent;
}

void bm_forward_dynamics(benchmark::State& state, const Fixture* f, biodyn::Solver solver) {
  biodyn::Data data = f->data;
  data.solver = solver;
  for (auto _ : state) {
    biodyn::forward_dynamics(f->model, data);
    benchmark::DoNotOptimize(data.qdd.data());
    benchmark::ClobberMemory();
  }
  add_sizes(state, f->model.info());
}

void bm_kernel(benchmark::State& state, const Fixture* f, biodyn::Kernel biodyn::ModelInfo::*kernel, int size) {
  const biodyn::KernelArgs args = f->model.args(f->data.q.data(), f->data.qd.data(), nullptr, f->data.u.data());
  std::vector<double> out(static_cast<size_t>(size) + 1);
  const biodyn::Kernel k = f->model.info().*kernel;
  for (auto _ : state) {
    k(args, out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  add_sizes(state, f->model.info());
}

// An optimal-control kernel at z = [q, qd_ind, a, u] with multipliers.
void bm_point_kernel(benchmark::State& state, const Fixture* f, biodyn::Kernel biodyn::ModelInfo::*kernel, int size) {
  const biodyn::ModelInfo& info = f->model.info();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<double> qdd(info.num_coordinates), lambda(info.num_coordinates);
  for (double& v : qdd) v = unit(rng);
  for (double& v : lambda) v = unit(rng);
  biodyn::KernelArgs args = f->model.args(f->data.q.data(), f->data.qd.data(), qdd.data(), f->data.u.data());
  args.lambda = lambda.data();
  std::vector<double> out(static_cast<size_t>(size) + 1);
  const biodyn::Kernel k = info.*kernel;
  for (auto _ : state) {
    k(args, out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  add_sizes(state, info);
  state.counters["outputs"] = size;
}

void bm_solve_positions(benchmark::State& state, const Fixture* f, double step, biodyn::Solver solver) {
  const biodyn::ModelInfo& info = f->model.info();
  biodyn::Data data = f->data;
  data.solver = solver;
  // The previous solution with the independent coordinates moved by +-step.
  Eigen::VectorXd start = f->data.q;
  for (int k = 0; k < info.num_independent; ++k) start[info.independent_index[k]] += (k % 2 ? -step : step);
  for (auto _ : state) {
    data.q = start;  // same size: no allocation
    biodyn::solve_positions(f->model, data);
    benchmark::DoNotOptimize(data.q.data());
    benchmark::ClobberMemory();
  }
  add_sizes(state, info);
  state.counters["newton_iterations"] = data.newton_iterations;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;

  std::vector<std::unique_ptr<Fixture>> fixtures;
  unsigned seed = 20240601;
  for (const biodyn::ModelInfo* info : biodyn::registered_models()) {
    fixtures.push_back(make_fixture(*info, seed++));
    const Fixture* f = fixtures.back().get();
    const std::string name = info->name;
    const int nq = info->num_coordinates, ni = info->num_independent;
    using biodyn::Solver;
    benchmark::RegisterBenchmark(("forward_dynamics/" + name).c_str(), bm_forward_dynamics, f, Solver::kAuto);
    benchmark::RegisterBenchmark(("mass_matrix/" + name).c_str(), bm_kernel, f, &biodyn::ModelInfo::mass_matrix,
                                 nq * nq);
    if (info->reduced_mass_matrix)
      benchmark::RegisterBenchmark(("reduced_mass_matrix/" + name).c_str(), bm_kernel, f,
                                   &biodyn::ModelInfo::reduced_mass_matrix, ni * ni);
    if (info->num_dependent > 0) {
      for (const double step : {1e-3, 1e-2}) {
        char label[32];
        std::snprintf(label, sizeof label, "/step:%g", step);
        benchmark::RegisterBenchmark(("solve_positions/" + name + label).c_str(), bm_solve_positions, f, step,
                                     Solver::kAuto);
      }
    }
    if (info->lagrangian_hessian) {
      benchmark::RegisterBenchmark(("implicit_residual/" + name).c_str(), bm_point_kernel, f,
                                   &biodyn::ModelInfo::implicit_residual, ni);
      benchmark::RegisterBenchmark(("residual_jacobian/" + name).c_str(), bm_point_kernel, f,
                                   &biodyn::ModelInfo::residual_jacobian, info->residual_jacobian_nnz);
      benchmark::RegisterBenchmark(("lagrangian_hessian/" + name).c_str(), bm_point_kernel, f,
                                   &biodyn::ModelInfo::lagrangian_hessian, info->lagrangian_hessian_nnz);
    }
    for (const auto& [label, solver] : {std::pair{"dense", Solver::kDense}, std::pair{"sparse", Solver::kSparse}}) {
      benchmark::RegisterBenchmark(("forward_dynamics_" + std::string(label) + "/" + name).c_str(),
                                   bm_forward_dynamics, f, solver);
      if (info->num_dependent > 0)
        benchmark::RegisterBenchmark(("solve_positions_" + std::string(label) + "/" + name).c_str(),
                                     bm_solve_positions, f, 1e-3, solver);
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
