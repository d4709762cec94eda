// The sparse path (issue 6): SuiteSparse factorisations behind small
// classes that analyse a pattern once and refactorise without allocating,
// and the crossover sizes above which the runtime uses them.
//
//   KLU     the Newton steps of the position solve (J_dep) and the augmented
//           multiplier system [M J^T; J 0] of models without reduced kernels
//   CHOLMOD the (reduced) mass matrix
//   SPQR    rank-revealing analysis of constraint Jacobians and g-matrices
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <vector>

namespace biodyn {

/// Which linear algebra the dynamics use (Data::solver).
enum class Solver {
  kAuto,    ///< dense below the measured crossover, sparse above
  kDense,   ///< Eigen
  kSparse,  ///< SuiteSparse
};

// Crossovers measured by bench/run_scaling.sh (scale_bench: forward_dynamics
// and solve_positions with Solver::kDense and kSparse, CPU time, median of
// 5; table in docs/performance.md, "Dense or sparse"): the smallest size
// from which the sparse factorisation was faster at every larger size
// measured. kAuto compares these with the model's sizes.
/// nq + nd of the augmented system [M J^T; J 0] (KLU vs PartialPivLU):
/// loop_ladder_2 (size 10) dense 0.42 us vs sparse 1.17 us, loop_ladder_4
/// (size 20) 4.0 vs 3.0 us, and sparse faster at every larger ladder (body
/// coordinates from size 34: 6.1 vs 1.6 us; 540 + 480: 46 ms vs 0.20 ms).
inline constexpr int kSparseAugmentedFrom = 20;
/// nd of the Newton step on J_dep (KLU vs PartialPivLU): nd = 4 a tie
/// (1.40 vs 1.41 us per position solve), nd = 8 3.0 vs 2.7 us, sparse faster
/// at every larger size.
inline constexpr int kSparseNewtonFrom = 8;
/// ni of the reduced mass matrix (CHOLMOD vs LLT): never. The reduced mass
/// matrices measured (pendulum chains, ni = 5 to 40) are dense, and CHOLMOD
/// was 1.9 to 2.6 times slower at every size; a model with a sparse M_r
/// (branched trees) would need its own measurement.
inline constexpr int kSparseMassFrom = 1 << 30;

/// A compressed-column pattern owned by the runtime.
struct Pattern {
  int rows = 0, cols = 0;
  std::vector<int> column_start, row_index;
  int nnz() const { return static_cast<int>(row_index.size()); }
};

/// Sparse LU (KLU) of a square matrix with a fixed pattern. Copies start
/// empty (each copy analyses again): the factors are a workspace.
class SparseLu {
 public:
  SparseLu();
  ~SparseLu();
  SparseLu(const SparseLu&);
  SparseLu& operator=(const SparseLu&);

  /// Orders and analyses `pattern` (n x n); allocates.
  void analyze(const Pattern& pattern);
  bool analyzed() const;
  /// Factorises the matrix with these values (pattern order): the first time
  /// with pivoting, later reusing the pivot order (no allocation) unless the
  /// estimated reciprocal condition number falls below 1e-12. Returns false
  /// for a singular matrix.
  bool factorize(const double* values);
  /// Solves A x = b in place (b has n entries).
  void solve(double* b) const;
  /// Reciprocal condition number estimate of the last factorisation.
  double rcond() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Sparse Cholesky (CHOLMOD) of a symmetric positive definite matrix with a
/// fixed pattern (the upper triangle of the pattern is used).
class SparseLlt {
 public:
  SparseLlt();
  ~SparseLlt();
  SparseLlt(const SparseLlt&);
  SparseLlt& operator=(const SparseLlt&);

  void analyze(const Pattern& pattern);
  bool analyzed() const;
  /// Values of the whole pattern (pattern order). False if not positive definite.
  bool factorize(const double* values);
  /// Solves A x = b: `b` and `x` have n entries (may be the same).
  void solve(const double* b, double* x);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The sparse factorisations of one Data and the patterns they were
/// analysed for (built on first use from ModelInfo::sparsity).
struct SparseWorkspace {
  struct System {
    Pattern pattern;
    std::vector<int> source;  // per entry: offset into the dense array(s) it is gathered from
    std::vector<double> values;
  };
  System augmented;  // [M J^T; J 0]: offsets < nq^2 into M, the rest into J
  System newton;     // J_dep: offsets into J
  System mass;       // M_r: offsets into M_r
  SparseLu augmented_lu, newton_lu;
  SparseLlt mass_llt;
};

/// Numerical rank of `a` by SuiteSparseQR (rank-revealing sparse QR with
/// column pivoting); entries with |a_ij| <= 0 are dropped. `tolerance` < 0
/// uses SPQR's default (20 (m + n) eps max column norm).
int sparse_rank(const Eigen::MatrixXd& a, double tolerance = -1);

}  // namespace biodyn
