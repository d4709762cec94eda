// The hot path never allocates (runtime/include/biodyn/dynamics.hpp): the
// position solve from the previous solution, velocities, forward dynamics,
// the g-matrix (for models without reduced kernels: reduce_numerically),
// energies, outputs, full dynamics and the constraint residual, for every
// model of the registry this binary links (built twice: the shipped models,
// and the made models of tests/CMakeLists.txt: a 40-link chain and the loop
// ladders without reduced kernels), with the dense and the sparse solvers.
//
// Two independent counters:
//   - malloc, calloc, realloc and the aligned allocators are interposed in
//     this binary (glibc has no malloc hooks any more), so every heap
//     allocation of the process is seen: Eigen's (it allocates with malloc),
//     operator new's (libstdc++ calls malloc), SuiteSparse's and SUNDIALS'.
//     Under AddressSanitizer, which owns malloc, operator new is counted instead.
//   - Eigen's own switch: EIGEN_RUNTIME_NO_MALLOC with
//     Eigen::internal::set_is_malloc_allowed(false), and eigen_assert routed
//     to a counter (Release builds compile eigen_assert out). It sees the
//     Eigen allocations of code compiled with the switch (this file's); the
//     runtime library is compiled without it, so the malloc counter is the
//     one that holds the library to its promise.
// PlantedEigenTemporaryIsSeen checks that both counters see an Eigen
// temporary planted between the calls (a test of the test).
#define EIGEN_RUNTIME_NO_MALLOC
namespace alloc_test {
void eigen_refused(const char* what);
}
#define eigen_assert(x) ((x) ? static_cast<void>(0) : ::alloc_test::eigen_refused(#x))

#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <new>
#include <ostream>
#include <random>
#include <string>
#include <string_view>

#include "biodyn/dynamics.hpp"
#include "biodyn/registry.hpp"

// ----- the counters -----------------------------------------------------------
namespace alloc_test {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
std::atomic<long> eigen_refusals{0};
const char* last_refusal = "";
void eigen_refused(const char* what) {
  if (!Eigen::internal::is_malloc_allowed()) ++eigen_refusals, last_refusal = what;
  else {
    std::fprintf(stderr, "eigen_assert failed: %s\n", what);
    std::abort();
  }
}
// Keeps the compiler from removing an allocation whose memory is not read.
void keep(const void* p) { asm volatile("" : : "r"(p) : "memory"); }
void seen() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace alloc_test

// GCC says __SANITIZE_ADDRESS__, clang __has_feature(address_sanitizer).
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BIODYN_UNDER_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(BIODYN_UNDER_ASAN)
#define BIODYN_COUNTS_MALLOC 0
// GCC warns on free() of memory from this operator new once both are inlined;
// they are a matched pair here.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  alloc_test::seen();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#else
#define BIODYN_COUNTS_MALLOC 1
// glibc's own entry points, which the interposed functions forward to.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t n) noexcept {
  alloc_test::seen();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  alloc_test::seen();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) noexcept {
  alloc_test::seen();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t alignment, std::size_t n) noexcept {
  alloc_test::seen();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) noexcept {
  alloc_test::seen();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** p, std::size_t alignment, std::size_t n) noexcept {
  alloc_test::seen();
  *p = __libc_memalign(alignment, n);
  return *p ? 0 : ENOMEM;
}
}
#endif

namespace {

using biodyn::Data;
using biodyn::Model;
using biodyn::Solver;

// Counts the allocations and Eigen refusals between construction and stop().
class Watch {
 public:
  Watch() {
    alloc_test::allocations = 0;
    alloc_test::eigen_refusals = 0;
    Eigen::internal::set_is_malloc_allowed(false);
    alloc_test::counting = true;
  }
  ~Watch() { stop(); }
  void stop() {
    alloc_test::counting = false;
    Eigen::internal::set_is_malloc_allowed(true);
  }
  long allocations() const { return alloc_test::allocations; }
  long eigen_refusals() const { return alloc_test::eigen_refusals; }
};

// A random consistent state: crank angles over the whole circle, other
// independent coordinates of closed-loop models within 0.3 rad of the
// reference (every loop closes there), chains within 1 rad.
void random_state(const Model& model, Data& data, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto& info = model.info();
  Eigen::VectorXd qi(model.num_independent());
  for (int k = 0; k < qi.size(); ++k) {
    const auto& c = info.coordinates[info.independent_index[k]];
    const bool crank = std::string_view(info.name) == "four_bar" || std::string_view(c.name) == "theta4";
    qi[k] = c.guess + (crank ? M_PI : (model.num_dependent() ? 0.3 : 1.0)) * unit(rng);
  }
  biodyn::assemble(model, data, qi.data());
  for (int k = 0; k < qi.size(); ++k) data.qd[info.independent_index[k]] = 3.0 * unit(rng);
  biodyn::solve_velocities(model, data);
  for (int j = 0; j < model.num_inputs(); ++j) data.u[j] = 20.0 * unit(rng);
}

// One step of the hot path: the independent coordinates moved by 1e-3.
// counts[k] (if given): the allocations seen during call k (kCalls[k]).
constexpr const char* kCalls[] = {"solve_positions", "solve_velocities", "forward_dynamics", "compute_g_matrix",
                                  "compute_energy",  "compute_outputs",  "compute_full_dynamics"};
void hot_path(const Model& model, Data& data, long* counts = nullptr) {
  const auto& info = model.info();
  for (int k = 0; k < model.num_independent(); ++k) data.q[info.independent_index[k]] += 1e-3;
  int call = 0;
  auto step = [&](auto&& f) {
    const long before = alloc_test::allocations;
    f();
    if (counts) counts[call] = alloc_test::allocations - before;
    ++call;
  };
  step([&] { biodyn::solve_positions(model, data); });
  step([&] { biodyn::solve_velocities(model, data); });
  step([&] { biodyn::forward_dynamics(model, data); });
  step([&] { biodyn::compute_g_matrix(model, data); });
  step([&] { biodyn::compute_energy(model, data); });
  step([&] { biodyn::compute_outputs(model, data); });
  step([&] { biodyn::compute_full_dynamics(model, data); });
}

struct Case {
  const biodyn::ModelInfo* info;
  Solver solver;
};
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.info->name << (c.solver == Solver::kDense ? ", dense" : ", sparse");
}

// The case's model and solver at a random consistent state (seed 13).
Data at_random_state(const Model& model, Solver solver) {
  Data data(model);
  data.solver = solver;
  std::mt19937 rng(13);
  random_state(model, data, rng);
  return data;
}

std::vector<Case> cases() {
  std::vector<Case> all;
  for (const biodyn::ModelInfo* info : biodyn::registered_models())
    for (Solver solver : {Solver::kDense, Solver::kSparse}) all.push_back({info, solver});
  return all;
}

class EveryModelAndSolver : public ::testing::TestWithParam<Case> {};

// The dense path never allocates, not even at the first call; the sparse
// path analyses its patterns at the first call (SparseLu::analyze etc.
// allocate, sparse.hpp) and never allocates after, except CHOLMOD's
// factorisation of the reduced mass matrix (below).
TEST_P(EveryModelAndSolver, HotPathDoesNotAllocate) {
  const Model model(*GetParam().info);
  Data data = at_random_state(model, GetParam().solver);
  if (data.solver == Solver::kSparse) hot_path(model, data);
  for (int step = 0; step < 3; ++step) {
    Watch watch;
    long counts[std::size(kCalls)] = {};
    hot_path(model, data, counts);
    const double residual = biodyn::constraint_residual(model, data);
    watch.stop();
    std::string culprits;
    for (size_t k = 0; k < std::size(kCalls); ++k)
      if (counts[k]) culprits += std::string(kCalls[k]) + " (" + std::to_string(counts[k]) + ") ";
    // The one documented exception (sparse.hpp, SparseLlt): with Solver::kSparse
    // the reduced mass matrix is factorised by CHOLMOD, whose
    // cholmod_factorize allocates (the permuted copy of the matrix) at every
    // call; Solver::kAuto never chooses it (kSparseMassFrom). Everything else
    // on that path must not allocate.
    const bool cholmod = data.solver == Solver::kSparse && model.info().reduced_mass_matrix;
    long excused = 0;
    if (cholmod) {
      // (CHOLMOD's malloc is seen only where malloc is counted, not under AddressSanitizer.)
      if (BIODYN_COUNTS_MALLOC) {
        EXPECT_GT(counts[2], 0) << "CHOLMOD no longer allocates: remove the exception";
      }
      excused = counts[2];
    }
    EXPECT_EQ(watch.allocations() - excused, 0) << "heap allocations on the hot path, step " << step << ": " << culprits;
    EXPECT_EQ(watch.eigen_refusals(), 0) << "Eigen allocations on the hot path: " << alloc_test::last_refusal;
    EXPECT_LT(residual, 1e-12);
  }
}

// A test of the test: an Eigen temporary planted between the hot path's calls
// (a heap-allocated VectorXd, as an expression without noalias or a copy
// makes) is seen by both counters, and so is an operator new.
TEST_P(EveryModelAndSolver, PlantedEigenTemporaryIsSeen) {
  const Model model(*GetParam().info);
  Data data = at_random_state(model, GetParam().solver);
  hot_path(model, data);
  Watch watch;
  biodyn::forward_dynamics(model, data);
  const Eigen::VectorXd planted = data.mass_matrix * data.qdd;  // the temporary
  alloc_test::keep(planted.data());
  biodyn::compute_energy(model, data);
  watch.stop();
#if BIODYN_COUNTS_MALLOC  // (under AddressSanitizer Eigen's malloc is not counted, only its switch)
  EXPECT_GE(watch.allocations(), 1);
#endif
  EXPECT_GE(watch.eigen_refusals(), 1);
  EXPECT_EQ(planted.size(), model.num_coordinates());
  Watch watch_new;
  auto* p = new std::string(100, 'x');
  alloc_test::keep(p);
  watch_new.stop();
  EXPECT_GE(watch_new.allocations(), 1);
  delete p;
}

INSTANTIATE_TEST_SUITE_P(Models, EveryModelAndSolver, ::testing::ValuesIn(cases()), [](const auto& info) {
  return std::string(info.param.info->name) + (info.param.solver == Solver::kDense ? "_dense" : "_sparse");
});

// The counter itself: nothing is counted while it is off, and malloc (not only
// operator new) is counted while it is on (where this build interposes it).
TEST(AllocationCounter, CountsMallocAndOnlyWhileOn) {
  void* before = std::malloc(64);
  alloc_test::keep(before);
  std::free(before);
  Watch watch;
#if BIODYN_COUNTS_MALLOC
  void* p = std::malloc(64);
  alloc_test::keep(p);
  void* q = std::calloc(8, 8);
  alloc_test::keep(q);
  p = std::realloc(p, 4096);
  alloc_test::keep(p);
  watch.stop();
  EXPECT_EQ(watch.allocations(), 3);
  std::free(p);
  std::free(q);
#else
  watch.stop();
  GTEST_SKIP() << "AddressSanitizer owns malloc: only operator new is counted in this build";
#endif
}

}  // namespace
