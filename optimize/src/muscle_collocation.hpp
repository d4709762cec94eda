// Muscles in the direct collocation (issue 15): per collocation point and
// muscle, five NLP variables after z = [q, qd_ind, a = qdd_ind, u]:
//
//   e   excitation (the control, bounded to [0, 1]),
//   act activation, act' its rate,
//   l   musculotendon length, l' its rate,
//
// tied by three point constraints per muscle
//
//   l - L(q) = 0                      (the generated muscle_lengths kernel),
//   act' - f(e, act) = 0              (De Groote 2016 eq. 1-2),
//   F_T - F(act, l, l') = 0           (rigid tendon: F_max (act f_L f_V + f_PE) cos alpha),
//
// with F_T the mechanics' input of the muscle (its u slot: the kernels read
// it as the tendon force, conjugate to -L), and by trapezoidal or
// Hermite-Simpson defects on (act, act') and (l, l') like those on the
// coordinates: l' is the collocated rate of L(q(t)), of the scheme's order.
// First derivatives are exact: dL/dq is the generated muscle_moment_arms
// kernel, f and F are differentiated by Eigen's forward-mode AutoDiff
// (nested for their Hessians). The one second derivative not in a kernel,
// d^2 L / dq^2, is the central difference of the exact moment arms.
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Dense>

#include "biodyn/model.hpp"
#include "biodyn/muscle.hpp"

namespace biodyn::detail {

class MuscleCollocation {
 public:
  enum Variable : int { kExcitation, kActivation, kActivationRate, kLength, kLengthRate, kVariables };
  static constexpr int kRows = 3;  ///< point constraints per muscle

  /// Throws Error for a compliant tendon (not transcribed yet).
  explicit MuscleCollocation(const Model& model);

  int num_muscles() const { return static_cast<int>(params_.size()); }
  int block_size() const { return kVariables * num_muscles(); }
  int rows() const { return kRows * num_muscles(); }
  /// Index of muscle m's variable v within the muscle block.
  static int index(int m, Variable v) { return kVariables * m + v; }
  /// The mechanics' input (u index) of muscle m.
  int input(int m) const { return inputs_[m]; }
  const muscle::Parameters& parameters(int m) const { return params_[m]; }

  /// The constraint values (rows()) at full coordinates q, the muscle block b
  /// and the mechanics' inputs u.
  void constraints(const double* q, const double* b, const double* u, double* g) const;

  /// Jacobian entries: add(row within rows(), column, value) with columns
  /// numbered as z: q at 0..nq-1, u at u0 + k, the muscle block at b0 + j.
  using Add = std::function<void(int row, int col, double value)>;
  void jacobian(const double* q, const double* b, int u0, int b0, const Add& add) const;

  /// Lower-triangle Hessian entries of sum_r lambda_r g_r (lambda: rows()),
  /// same column numbering; the pattern does not depend on the values.
  void hessian(const double* q, const double* b, const double* lambda, int b0, const Add& add) const;

  /// The tendon force F(act, l, l') of a rigid-tendon muscle (N) and the
  /// activation rate f(e, act) (1/s), as the constraints use them.
  double tendon_force(int m, double act, double length, double rate) const;
  double activation_rate(int m, double e, double act) const;

  /// L(q) and dL/dt at full q and qd (m, m/s; for guesses).
  void lengths(const double* q, double* l) const;
  void rates(const double* q, const double* qd, double* ld) const;

 private:
  void arms(const double* q, double* out) const;  // -dL/dq, nq x nm column-major

  const Model& model_;
  int nq_;
  std::vector<muscle::Parameters> params_;
  std::vector<int> inputs_;
  mutable Eigen::VectorXd work_, arms_plus_, arms_minus_, qh_;
  mutable Eigen::MatrixXd arms_;
};

}  // namespace biodyn::detail
