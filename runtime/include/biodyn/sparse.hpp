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

// Crossovers measured by bench/sparse_bench (docs/performance.md, "Dense or
// sparse"): the smallest size from which the sparse factorisation was faster
// on every larger size measured. kAuto compares these with the model's sizes.
/// nq + nd of the augmented system [M J^T; J 0] (KLU vs Eigen's PartialPivLU).
inline constexpr int kSparseAugmentedFrom = 1 << 30;
/// nd of the Newton step on J_dep (KLU vs PartialPivLU).
inline constexpr int kSparseNewtonFrom = 1 << 30;
/// ni of the reduced mass matrix (CHOLMOD vs LLT).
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
