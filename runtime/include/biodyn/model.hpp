// An immutable Model (kernels + parameter values) and a mutable Data
// workspace sized once for it. Algorithms are free functions
// f(const Model&, Data&, ...) that leave their results in Data and never
// allocate.
#pragma once

#include <Eigen/Dense>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "biodyn/model_info.hpp"
#include "biodyn/sparse.hpp"

namespace biodyn {

class Model {
 public:
  /// The model with its default parameters.
  explicit Model(const ModelInfo& info);

  const ModelInfo& info() const { return *info_; }
  const char* name() const { return info_->name; }
  int num_coordinates() const { return info_->num_coordinates; }
  int num_independent() const { return info_->num_independent; }
  int num_dependent() const { return info_->num_dependent; }
  int num_inputs() const { return info_->num_inputs; }
  int num_outputs() const { return info_->num_outputs; }
  int num_segments() const { return info_->num_segments; }

  /// Parameter values (SI), in model order.
  const Eigen::VectorXd& parameters() const { return parameters_; }

  /// A copy with parameters changed, all at once; throws Error for an
  /// unknown name, a non-finite value, or values that fail the model's
  /// parameter checks (naming the check and the changed parameters).
  Model with_parameters(const std::vector<std::pair<std::string, double>>& values) const;
  Model with_parameter(std::string_view name, double value) const;
  /// A copy with a named parameter set applied (such as "recumbent").
  Model with_preset(std::string_view preset) const;
  /// A copy with named parameter sets applied in order (a later one's values
  /// win), checked once at the end; throws Error for an unknown name.
  Model with_presets(const std::vector<std::string>& presets) const;
  /// The same from a comma-separated list: "recumbent,seed_compatible".
  Model with_presets(std::string_view list) const;

  /// A copy with all parameter values replaced and not checked: for
  /// continuation between valid parameter sets. Prefer with_parameters.
  Model with_parameter_values(const Eigen::VectorXd& values) const {
    Model copy = *this;
    copy.parameters_ = values;
    return copy;
  }

  /// Throws Error when a parameter check of the model fails.
  void check_parameters() const;
  /// "d = 0.8 m, xi = 20 deg": the parameters that differ from the defaults.
  std::string changed_parameters() const;

  /// Index lookups by name; each throws Error listing the valid names.
  int coordinate_index(std::string_view name) const;
  int independent_position(std::string_view name) const;  ///< position among the independent coordinates
  int parameter_index(std::string_view name) const;
  int input_index(std::string_view name) const;
  int output_index(std::string_view name) const;

  /// Kernel arguments pointing at `q`, `qd`, `qdd`, `u` and the parameters
  /// (nq, nq, nq and nu values; unchecked, for the hot paths).
  KernelArgs args(const double* q, const double* qd = nullptr, const double* qdd = nullptr,
                  const double* u = nullptr) const {
    return {q, qd, qdd, u, parameters_.data()};
  }
  /// The same with the sizes checked: q, qd, qdd of nq values and u of nu,
  /// each either given or empty (a null pointer); throws Error naming the
  /// argument, its size and the expected one.
  KernelArgs args(std::span<const double> q, std::span<const double> qd = {}, std::span<const double> qdd = {},
                  std::span<const double> u = {}) const;

 private:
  const ModelInfo* info_;
  Eigen::VectorXd parameters_;
};

struct Data;
[[noreturn]] void throw_data_mismatch(const Model& model, const Data& data);

/// Workspace and results for one Model. Sizes: nq coordinates, ni
/// independent, nd dependent (= constraints), nu inputs.
struct Data {
  explicit Data(const Model& model);

  /// The model this Data was made for (any parameter values): the
  /// algorithms throw Error when given another (check_data).
  const ModelInfo* model_info = nullptr;

  // State, in full coordinates (rad or m, and their rates).
  Eigen::VectorXd q, qd, qdd;  // nq
  Eigen::VectorXd u;           // nu

  // Full-coordinate equations M qdd = F + B u + J^T lambda, J qdd = gamma.
  Eigen::MatrixXd mass_matrix;          // nq x nq
  Eigen::VectorXd forcing;              // nq
  Eigen::MatrixXd input_matrix;         // nq x nu
  Eigen::VectorXd constraints;          // nd
  Eigen::MatrixXd constraint_jacobian;  // nd x nq
  Eigen::VectorXd constraint_bias;      // nd

  // Reduced equations M_r qdd_ind = F_r + B_r u, qd_dep = A qd_ind,
  // qdd_dep = A qdd_ind + b, and qdd_ind = f + G u.
  Eigen::MatrixXd velocity_map;          // A, nd x ni
  Eigen::VectorXd acceleration_bias;     // b, nd
  Eigen::MatrixXd reduced_mass_matrix;   // ni x ni
  Eigen::VectorXd reduced_forcing;       // ni
  Eigen::MatrixXd reduced_input_matrix;  // ni x nu
  Eigen::MatrixXd g_matrix;              // G = M_r^-1 B_r, ni x nu
  Eigen::VectorXd drift;                 // f = M_r^-1 F_r, ni
  Eigen::VectorXd qdd_independent;       // ni

  Eigen::VectorXd energy;   // [T per segment, V per segment, T, V, T + V], J
  Eigen::VectorXd outputs;  // model outputs
  Eigen::VectorXd branch;   // branch conditions, > 0 on the intended branch
  Eigen::VectorXd passive_forces;  // Q_p, nq (workspace of the power computations)
  double passive_power = 0;        // qd . Q_p, W (set by evaluate_reduced_dynamics)

  int newton_iterations = 0;  // of the last position solve

  // Muscles (nm entries each, empty without; set by muscle::evaluate_muscles,
  // biodyn/muscle.hpp). A muscle's entry of u is its excitation (1); the
  // mechanics' kernels read it as the tendon force (N), which the simulator
  // puts there for the dynamics only.
  Eigen::VectorXd excitation, activation;         // 1
  Eigen::VectorXd muscle_length, muscle_velocity;  // L (m), dL/dt (m/s)
  Eigen::VectorXd fiber_length, fiber_velocity;    // m, m/s
  Eigen::VectorXd tendon_force;                    // F_T, N
  Eigen::VectorXd muscle_power;                    // -F_T dL/dt: power into the skeleton, W
  Eigen::VectorXd muscle_parameters;               // kNumMuscleParameters x nm

  // Workspaces.
  Eigen::MatrixXd dependent_jacobian;  // nd x nd
  Eigen::VectorXd newton_step;         // nd
  Eigen::VectorXd rhs;                 // ni
  Eigen::VectorXd q_saved;             // nq
  Eigen::VectorXd reduced_dynamics;    // output of the fused reduced_dynamics kernel
  Eigen::PartialPivLU<Eigen::MatrixXd> dependent_lu;
  Eigen::LLT<Eigen::MatrixXd> reduced_llt;

  // The sparse path (issue 6). `solver` chooses the linear algebra of
  // forward_dynamics, solve_positions and solve_velocities.
  Solver solver = Solver::kAuto;
  // Models without reduced kernels (large coupled loops) solve the
  // augmented system [M J^T; J 0] [qdd; -lambda] = [F + B u; gamma].
  Eigen::MatrixXd augmented;      // (nq + nd)^2, dense path only
  Eigen::VectorXd augmented_rhs;  // nq + nd
  Eigen::VectorXd augmented_solution;  // [qdd; -lambda]
  Eigen::VectorXd dependent_rhs;  // nd
  Eigen::PartialPivLU<Eigen::MatrixXd> augmented_lu;
  Eigen::VectorXd lambda;         // nd, constraint multipliers (augmented path)
  SparseWorkspace sparse;
};

/// Throws Error naming both models unless `data` was made for `model` (a
/// pointer compare; every algorithm f(const Model&, Data&) calls it).
inline void check_data(const Model& model, const Data& data) {
  if (data.model_info != &model.info()) [[unlikely]]
    throw_data_mismatch(model, data);
}

}  // namespace biodyn
