// The NLP of a direct-collocation problem, independent of Ipopt: variable
// layout, bounds, constraint values, and exact sparse first and second
// derivatives assembled from the generated kernels.
#pragma once

#include <vector>

#include "biodyn/optimal_control.hpp"
#include "muscle_collocation.hpp"

namespace biodyn::detail {

/// Sparse matrix entries produced in a fixed order by an assembly routine;
/// the first run (structure) fixes the pattern, duplicates are summed into
/// unique slots.
class SparseAssembly {
 public:
  void begin(bool structure) {
    structure_ = structure;
    next_ = 0;
    if (structure) rows_.clear(), cols_.clear();
    else std::fill(values_.begin(), values_.end(), 0.0);
  }
  void add(int row, int col, double value) {
    if (structure_) {
      rows_.push_back(row);
      cols_.push_back(col);
    } else {
      values_[slot_[next_++]] += value;
    }
  }
  /// After the structure run: the unique pattern.
  void finish_structure();
  int nonzeros() const { return static_cast<int>(unique_rows_.size()); }
  const std::vector<int>& rows() const { return unique_rows_; }
  const std::vector<int>& cols() const { return unique_cols_; }
  const std::vector<double>& values() const { return values_; }

 private:
  bool structure_ = true;
  size_t next_ = 0;
  std::vector<int> rows_, cols_, slot_, unique_rows_, unique_cols_;
  std::vector<double> values_;
};

class Transcription {
 public:
  Transcription(const Model& model, const OptimalControlProblem& problem);

  int num_variables() const { return num_variables_; }
  int num_constraints() const { return num_constraints_; }
  int num_points() const { return points_; }
  int point_size() const { return nz_; }
  bool free_duration() const { return problem_.free_duration; }

  void bounds(double* x_lower, double* x_upper, double* g_lower, double* g_upper) const;
  /// The initial guess (loops closed at every point).
  std::vector<double> initial_guess() const;

  double duration(const double* x) const { return problem_.free_duration ? x[num_variables_ - 1] : problem_.duration; }
  double objective(const double* x);
  void objective_gradient(const double* x, double* gradient);
  void constraints(const double* x, double* g);
  /// Jacobian of the constraints; the first call (structure) fixes the pattern.
  SparseAssembly& jacobian(const double* x, bool structure);
  /// Lower triangle of sigma * Hessian(f) + sum lambda_i Hessian(g_i).
  SparseAssembly& hessian(const double* x, double sigma, const double* lambda, bool structure);

  /// Scaling factors: of the variables (by their typical size) and of the
  /// constraints (by the largest entry of their scaled gradient at x).
  void scaling(const double* x, double* x_scaling, double* g_scaling);

  OptimalControlSolution unpack(const double* x) const;

 private:
  struct Linear {  // value = sum c x + constant + (T / N) sum d x
    std::vector<std::pair<int, double>> fixed, scaled;
    double constant = 0;
  };

  int z_index(int point, int k) const { return point * nz_ + k; }
  /// The point column of an input: its u slot, or for a muscle (whose u slot
  /// is the tendon force) its excitation.
  int input_column(int k) const {
    return muscle_of_input_[k] < 0 ? nq_ + 2 * ni_ + k
                                   : b0_ + MuscleCollocation::index(muscle_of_input_[k], MuscleCollocation::kExcitation);
  }
  double phase(int point) const { return static_cast<double>(point) / (points_ - 1); }
  double quadrature(int point) const;  // weights summing to 1
  void load(const double* x, int point);  // into q_, qd_, qdd_, u_
  KernelArgs args(const double* lambda = nullptr) const;
  // Integrand of the objective at a point; with `gradient` (nz) also its
  // gradient, with `hessian` (nz x nz, lower filled) its Hessian.
  double integrand(int point, double duration, Eigen::VectorXd* gradient, Eigen::MatrixXd* hessian);
  void build_defects();
  std::vector<double> interpolate_guess(int point, double duration) const;

  const Model& model_;
  OptimalControlProblem problem_;
  const ModelInfo& info_;
  MuscleCollocation muscles_;  // the muscle block of each point (none: empty)
  int nq_, ni_, nd_, nu_, ny_, nz_, points_, num_variables_, num_constraints_;
  int residual_row0_, defect_row0_, periodic_row0_, path_row0_;
  int b0_ = 0, nb_ = 0, muscle_row0_ = 0;  // muscle block: first point column, size; first row
  std::vector<int> muscle_of_input_;       // per input: its muscle, or -1
  std::vector<Linear> defects_;  // defects, then periodic conditions
  Eigen::VectorXd q_, qd_, qdd_, u_;  // full-length arrays for the kernels
  Eigen::VectorXd b_;                 // the point's muscle block
  Eigen::VectorXd work_, outputs_, jacobian_values_, hessian_values_, output_weights_, multipliers_;
  Eigen::MatrixXd phi_jacobian_;
  Eigen::VectorXd typical_;  // typical size of each point variable
  SparseAssembly jacobian_, hessian_;
  std::vector<int> user_dense_;  // 1 when the Hessian has the full point block
};

}  // namespace biodyn::detail
