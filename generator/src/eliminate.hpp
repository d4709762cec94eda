// Stage 3: eliminate the constraint multipliers by coordinate partitioning.
// With q = (q_ind, q_dep), the velocity map A = -phi_dep^-1 phi_ind gives
// q_dep' = A q_ind', and b = phi_dep^-1 gamma gives q_dep'' = A q_ind'' + b.
// With N = [I; A] (rows in coordinate order):
//   M_r = N^T M N,  F_r = N^T (F - M b),  B_r = N^T B.
// The result is the list of kernels to emit, each a straight-line program
// whose intermediate quantities (entries of M, A, ...) are named, so that
// nothing is expanded symbolically.
#pragma once

#include <vector>

#include "derive.hpp"
#include "program.hpp"

namespace biodyn::gen {

/// Whether to add the optimal-control kernels (implicit residual, reduced
/// outputs, their Jacobians and Hessians). kAuto: for models of at most
/// kMaxOptimalControlCoordinates coordinates. The derivatives are formed
/// over the flattened programs (forward for Jacobians, forward over reverse
/// for Hessians), but the kernels of a dense mass matrix grow with N^3:
/// pendulum_chain_20 takes 1.3 s CPU to derive and emit with them, chain 40
/// 19 s and 15 MB of C++ (docs/performance.md).
enum class OptimalControlKernels { kAuto, kYes, kNo };
constexpr int kMaxOptimalControlCoordinates = 20;

std::vector<KernelProgram> build_kernels(const Model& model, const Dynamics& dynamics,
                                         OptimalControlKernels optimal_control = OptimalControlKernels::kAuto);

/// Largest block of the dependent-coordinate Jacobian that is inverted
/// symbolically; the blocks are the connected components of its structure.
/// A model with a larger block gets no reduced kernels (null in ModelInfo).
constexpr int kMaxSymbolicBlock = 4;

}  // namespace biodyn::gen
