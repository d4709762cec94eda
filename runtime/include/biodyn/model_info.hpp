// The registry entry that every generated model provides: sizes, names,
// units, defaults and a table of kernel function pointers. This header is the
// only contract between generated code and the runtime, so it depends on
// nothing but the standard library.
//
// The contract is versioned: biodyn-gen fills ModelInfo by field name
// (designated initialisers) and writes kKernelAbiVersion into abi_version;
// the runtime refuses a model whose abi_version differs from its own (when it
// looks a model up in the registry and when it loads a model file). Any
// change to these structs or to a kernel's arguments or layout bumps
// kKernelAbiVersion. abi_version and name stay the first two fields, so any
// version can read them.
#pragma once

namespace biodyn {

inline constexpr int kKernelAbiVersion = 2;

/// Arguments of every generated kernel. Pointers a kernel does not use may be
/// null. Sizes: q, qd, qdd have model.num_coordinates entries (rad or m, per
/// coordinate unit, and their first and second time derivatives), u has
/// num_inputs entries and p has num_parameters entries (SI units).
struct KernelArgs {
  const double* q = nullptr;
  const double* qd = nullptr;
  const double* qdd = nullptr;
  const double* u = nullptr;
  const double* p = nullptr;
  const double* lambda = nullptr;  ///< multipliers of the Hessian kernels
};

/// A generated kernel writes its result into `out` (column-major for
/// matrices), overwriting every entry. It never allocates and never throws.
using Kernel = void (*)(const KernelArgs& args, double* out);

struct CoordinateInfo {
  const char* name;
  const char* unit;
  const char* doc;
  bool independent;
  double guess;  ///< reference configuration (rad or m), used for assembly
};

struct ParameterInfo {
  const char* name;
  const char* unit;
  const char* doc;
  double default_value;
};

struct NamedInfo {
  const char* name;
  const char* unit;
  const char* doc;
};

/// A named parameter set (for example "recumbent"): overrides of defaults.
struct PresetValue {
  int parameter;  ///< index into parameters
  double value;
};
struct PresetInfo {
  const char* name;
  const char* doc;
  int num_values;
  const PresetValue* values;
};

/// Operation counts of one kernel before and after common-subexpression
/// elimination (additions, multiplications, divisions and calls).
struct KernelStats {
  const char* name;
  double ops_before_cse;
  double ops_after_cse;
};

/// A sparsity pattern in compressed-column form: the rows of the entries of
/// column j are row_index[column_start[j] .. column_start[j + 1]), ascending.
struct SparsityPattern {
  int rows;
  int cols;
  int nnz;
  const int* column_start;  ///< cols + 1 entries
  const int* row_index;     ///< nnz entries
};

/// Structural patterns (an entry is absent only if identically zero), for
/// the sparse factorisations of the runtime (issue 6).
struct SparsityInfo {
  SparsityPattern mass_matrix;          ///< nq x nq
  SparsityPattern constraint_jacobian;  ///< nd x nq
  SparsityPattern velocity_map;         ///< nd x ni
  SparsityPattern reduced_mass_matrix;  ///< ni x ni
  int largest_dependent_block;          ///< coupled dependent coordinates inverted together
  /// False when a coupled block was too large to invert symbolically: the
  /// reduced kernels (velocity_map ... reduced_input_matrix) are then null
  /// and the runtime reduces numerically from the full kernels.
  bool reduced_kernels;
};

/// A muscle-tendon unit (De Groote et al. 2016; biodyn/muscle.hpp). It is
/// also input `input` of the mechanics: the kernels read u[input] as its
/// tendon force F_T (N), conjugate to -L (B's column is the moment arms
/// -dL/dq), while users give its excitation (unit 1) under the same name and
/// the runtime turns it into F_T. Values at the default parameters; the
/// muscle_parameters kernel gives them for any parameters.
struct MuscleInfo {
  const char* name;
  const char* doc;
  int input;                        ///< index into inputs (and u)
  bool compliant_tendon;            ///< normalised tendon force is a state
  double max_isometric_force;       ///< F_max, N
  double optimal_fiber_length;      ///< l_opt, m
  double tendon_slack_length;       ///< l_slack, m
  double pennation_angle;           ///< at optimal fibre length, rad
  double max_contraction_velocity;  ///< v_max, optimal fibre lengths per second
  double activation_time;           ///< tau_act, s
  double deactivation_time;         ///< tau_deact, s
  double tendon_stiffness;          ///< De Groote's k_T, 1
};

/// Rows of the muscle_parameters kernel's output, per muscle.
enum MuscleParameter : int {
  kMaxIsometricForce, kOptimalFiberLength, kTendonSlackLength, kPennationAngle, kMaxContractionVelocity,
  kActivationTime, kDeactivationTime, kTendonStiffness, kNumMuscleParameters
};

struct ModelInfo {
  int abi_version;  ///< kKernelAbiVersion of the generator that made it
  const char* name;
  const char* description;
  const char* generator_version;
  const char* source_hash;  ///< fnv1a64 of the model file

  int num_coordinates;  ///< nq, full coordinates
  int num_independent;  ///< ni
  int num_dependent;    ///< nd = nq - ni = number of scalar constraints
  int num_inputs;
  int num_parameters;
  int num_segments;
  int num_outputs;
  int num_branch_conditions;
  int num_presets;
  int num_kernels;
  int num_points;
  int num_parameter_checks;
  int num_drawing_indices;  ///< length of `drawing`

  const CoordinateInfo* coordinates;  ///< num_coordinates, in model order
  const int* independent_index;       ///< num_independent indices into q
  const int* dependent_index;         ///< num_dependent indices into q
  const ParameterInfo* parameters;
  const NamedInfo* inputs;
  const NamedInfo* segments;
  const NamedInfo* outputs;
  const NamedInfo* branch_conditions;
  const PresetInfo* presets;
  const KernelStats* kernel_stats;
  const NamedInfo* points;            ///< num_points named points
  const NamedInfo* parameter_checks;  ///< doc: what must hold
  /// Polylines through points for pictures: point indices, each line ended by -1.
  const int* drawing;

  // Full coordinates: M q'' = F + B u + J^T lambda, phi(q) = 0,
  // J q'' = gamma.
  Kernel mass_matrix;          ///< (q, p) -> M, nq x nq
  Kernel forcing;              ///< (q, qd, p) -> F, nq: gravity, velocity products, passive loads
  Kernel input_matrix;         ///< (q, p) -> B, nq x nu
  Kernel constraints;          ///< (q, p) -> phi, nd
  Kernel constraint_jacobian;  ///< (q, p) -> J = dphi/dq, nd x nq
  Kernel constraint_bias;      ///< (q, qd, p) -> gamma = -(dJ/dt) qd, nd

  // Reduced (independent) coordinates: q_dep' = A q_ind',
  // q_dep'' = A q_ind'' + b, M_r q_ind'' = F_r + B_r u.
  // Null when sparsity->reduced_kernels is false (large coupled loops).
  Kernel velocity_map;          ///< (q, p) -> A, nd x ni
  Kernel acceleration_bias;     ///< (q, qd, p) -> b, nd
  Kernel reduced_mass_matrix;   ///< (q, p) -> M_r, ni x ni
  Kernel reduced_forcing;       ///< (q, qd, p) -> F_r, ni
  Kernel reduced_input_matrix;  ///< (q, p) -> B_r, ni x nu

  /// (q, qd, p) -> [kinetic per segment (num_segments), potential per
  /// segment (num_segments), kinetic, potential, total], J.
  Kernel energy;
  Kernel output_values;  ///< (q, qd, qdd, u, p) -> outputs, num_outputs
  Kernel branch_values;  ///< (q, p) -> branch conditions, each > 0 on the intended branch
  Kernel point_positions;  ///< (q, p) -> [x0, y0, x1, y1, ...] of the named points, m
  Kernel passive_forces;   ///< (q, qd, p) -> Q_p, nq: the passive loads' generalised forces (included in F)
  Kernel parameter_check_values;  ///< (p) -> parameter checks, each > 0 for valid parameters

  /// (q, qd_ind, p) -> [A (nd x ni), qd_dep = A qd_ind (nd), b (nd), M_r (ni x ni),
  /// F_r (ni), B_r (ni x nu), qd . Q_p (1)], each column-major: one evaluation of
  /// the reduced dynamics with the trigonometry shared (the dependent entries
  /// of qd are not read).
  Kernel reduced_dynamics;

  // Optimal control: kernels at one collocation point z = [q (nq), qd_ind
  // (ni), a = qdd_ind (ni), u (nu)], nz = nq + 2 ni + nu. They read q, and the
  // independent entries of qd and qdd (full-length arrays; the dependent
  // entries are ignored: qd_dep = A qd_ind and qdd_dep = A a + b are computed
  // inside). Sparse kernels write their nonzeros in the order of their
  // pattern (row and column index arrays below); Hessians give the lower
  // triangle (row >= column) in z.
  Kernel implicit_residual;   ///< r = M_r a - F_r - B_r u, ni
  Kernel residual_jacobian;   ///< dr/dz at residual_jacobian_rows/cols (rows: 0..ni-1)
  /// sum_k lambda_k d2 r_k/dz2 + sum_j lambda_(ni+j) d2 phi_j/dz2; lambda has ni + nd entries.
  Kernel lagrangian_hessian;
  Kernel reduced_outputs;     ///< the outputs at z, num_outputs
  Kernel output_jacobian;     ///< dy/dz at output_jacobian_rows/cols
  Kernel output_hessian;      ///< sum_k lambda_k d2 y_k/dz2; lambda has num_outputs entries

  int residual_jacobian_nnz;
  const int* residual_jacobian_rows;
  const int* residual_jacobian_cols;
  int lagrangian_hessian_nnz;
  const int* lagrangian_hessian_rows;
  const int* lagrangian_hessian_cols;
  int output_jacobian_nnz;
  const int* output_jacobian_rows;
  const int* output_jacobian_cols;
  int output_hessian_nnz;
  const int* output_hessian_rows;
  const int* output_hessian_cols;

  const SparsityInfo* sparsity = nullptr;

  // Muscles (a `muscles:` section; none: 0 and null).
  int num_muscles = 0;
  const MuscleInfo* muscles = nullptr;
  Kernel muscle_lengths = nullptr;      ///< (q, p) -> L, nm, m
  Kernel muscle_velocities = nullptr;   ///< (q, qd, p) -> dL/dt = (dL/dq) qd, nm, m/s (all of qd read)
  Kernel muscle_moment_arms = nullptr;  ///< (q, p) -> -dL/dq, nq x nm, column-major
  Kernel muscle_parameters = nullptr;   ///< (p) -> kNumMuscleParameters x nm, column-major (MuscleParameter rows)
};

}  // namespace biodyn
