// Direct-collocation optimal control of a Model with Ipopt.
//
// Transcription in the independent coordinates with the implicit reduced
// residual: every collocation point carries z = [q (all nq coordinates),
// qd_ind, a = qdd_ind, u] (and, for a model with muscles, each muscle's
// excitation, activation, length and their rates: optimize/src/
// muscle_collocation.hpp; a muscle's u is its tendon force), tied by r(z) = M_r a - F_r - B_r u = 0 and the loop
// constraints phi(q) = 0 (the dependent coordinates are NLP variables, their
// rates are computed inside the generated kernels). Consecutive points are
// linked by trapezoidal or Hermite-Simpson defects on (q_ind, qd_ind) and
// (qd_ind, a). The Jacobian and the Hessian of the Lagrangian are exact and
// sparse: the generated kernels residual_jacobian, lagrangian_hessian,
// output_jacobian and output_hessian, assembled into the NLP's pattern.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "biodyn/model.hpp"

namespace biodyn {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

struct Bounds {
  double lower = -kInfinity, upper = kInfinity;
};

/// What a condition, bound or guess column refers to at a collocation point.
struct PointVariable {
  enum class Kind { kCoordinate, kRate, kInput };
  Kind kind = Kind::kCoordinate;
  int index = 0;  ///< into q (kCoordinate, kRate: must be independent) or u
};

/// A function of time given as a table, linearly interpolated (held beyond
/// the ends). `phase`: the times are fractions 0..1 of the duration.
struct Table {
  std::vector<double> times, values;
  bool phase = false;
  double at(double t) const;
};

struct OptimalControlProblem {
  enum class Transcription { kTrapezoidal, kHermiteSimpson };

  int intervals = 50;
  Transcription transcription = Transcription::kTrapezoidal;

  /// Duration: fixed (`free_duration` false) or an NLP variable within
  /// `duration_bounds`, starting from `duration`.
  double duration = 1.0;
  bool free_duration = false;
  Bounds duration_bounds{1e-3, 1e3};

  /// Bounds at every point; empty vectors mean unbounded. Sizes nq, nq (only
  /// the independent entries are used), nu.
  std::vector<Bounds> coordinate_bounds, rate_bounds, input_bounds;

  struct Condition {
    PointVariable variable;
    double value;
  };
  std::vector<Condition> initial, final;

  /// variable(T) = variable(0) + offset.
  struct Periodic {
    PointVariable variable;
    double offset = 0;
  };
  std::vector<Periodic> periodic;

  /// Output within bounds at every point.
  struct PathConstraint {
    int output;
    Bounds bounds;
  };
  std::vector<PathConstraint> path;

  // Objective: a weighted sum of terms.
  double final_time_weight = 0;
  /// Integral of u^T diag(W) u; empty: no effort term.
  Eigen::VectorXd effort_weights;
  /// Integral of weight (y_output - reference)^2. A time table needs a fixed
  /// duration; a phase table works with either.
  struct Tracking {
    int output;
    double weight = 1;
    Table reference;
  };
  std::vector<Tracking> tracking;
  /// Effort on muscle activations: integral of activation_weight sum_m
  /// act_m^activation_exponent (2 or 3); 0: no term.
  double activation_weight = 0;
  int activation_exponent = 3;
  /// Integral over the duration of a user function of the phase s = t/T in
  /// [0, 1] and z = [q, qd_ind, a, u] (size nz). It returns the integrand
  /// and, when the pointers are not null, adds its gradient (nz) and its
  /// Hessian (nz x nz, column-major, both triangles) to them.
  struct UserTerm {
    std::string name;
    double weight = 1;
    std::function<double(double s, const double* z, double* gradient, double* hessian)> integrand;
  };
  std::vector<UserTerm> user_terms;

  // Initial guess: a table over time (s) or phase of point variables,
  // linearly interpolated at the points; coordinates missing from it come
  // from the linear interpolation between initial and final conditions (or
  // the reference configuration), then every point's loops are closed. With a
  // free duration, a guess over time also sets the starting duration.
  struct Guess {
    std::vector<PointVariable> columns;
    std::vector<double> times;
    std::vector<std::vector<double>> rows;  // rows[k][c]
    bool phase = false;
  };
  Guess guess;

  // Solver (validate_solver_options checks these).
  static constexpr int kMaxIterations = 1000000;
  static constexpr int kMaxPrintLevel = 12;  ///< Ipopt's largest print_level
  bool exact_hessian = true;  ///< false: Ipopt's limited-memory quasi-Newton
  bool scaling = true;        ///< scale variables and constraints by their typical size
  double tolerance = 1e-8;  ///< > 0
  int max_iterations = 500;  ///< 0 (the guess evaluated only, as for derivative_test) to kMaxIterations
  int print_level = 0;         ///< Ipopt's own output (0: none .. kMaxPrintLevel)
  /// Ipopt's barrier update: "monotone" (Fiacco-McCormick; fewer iterations
  /// on the flagship problems) or "adaptive".
  std::string mu_strategy = "monotone";
  std::string derivative_test;  ///< "", "first-order" or "second-order"
  /// The checker's relative forward-difference step (Ipopt's default 1e-8)
  /// and the relative error it flags (biodyn's 1e-5; Ipopt's default 1e-4).
  /// Muscle-driven problems carry tendon forces of 1e3 N in the residuals:
  /// the forward difference itself is off by up to 5e-5 there (rounding at
  /// smaller steps, the curves' curvature at larger ones), so their checks
  /// use Ipopt's default tolerance.
  double derivative_test_perturbation = 1e-8;
  double derivative_test_tolerance = 1e-5;
  /// Called after every Ipopt iteration; return false to stop.
  std::function<bool(int iteration, double objective, double infeasibility)> progress;
};

struct OptimalControlSolution {
  /// Solve_Succeeded only: a stop at Ipopt's acceptable level
  /// (Solved_To_Acceptable_Level), at an iteration or time limit, or by a
  /// failure is not convergence; `status` says which.
  bool converged = false;
  std::string status;  ///< Ipopt's status, e.g. "Solve_Succeeded", "Maximum_Iterations_Exceeded"
  double objective = 0;
  double duration = 0;
  int iterations = 0;
  double solve_seconds = 0;      ///< wall time of Ipopt's solve
  double solve_cpu_seconds = 0;  ///< CPU time of this process during the solve
  double max_constraint_violation = 0;
  /// Derivative checker (when requested): entries Ipopt flagged.
  int derivative_errors = 0;
  std::string derivative_report;  ///< Ipopt's checker lines

  std::vector<double> times;  ///< s, one per collocation point (nodes and midpoints)
  Eigen::MatrixXd q;          ///< points x nq
  Eigen::MatrixXd qd;         ///< points x nq (dependent rates computed)
  Eigen::MatrixXd qdd;        ///< points x nq
  Eigen::MatrixXd u;          ///< points x nu
  Eigen::MatrixXd outputs;    ///< points x num_outputs
  Eigen::MatrixXd constraint_forces;  ///< points x num_dependent: the multipliers lambda, N (biodyn/constraint_forces.hpp)
  /// Muscles (model order; a muscle's column of u is its excitation):
  Eigen::MatrixXd activations;    ///< points x num_muscles, 1
  Eigen::MatrixXd tendon_forces;  ///< points x num_muscles, N
};

/// Checks the problem against the model (sizes, indices, lower <= upper,
/// periodic conditions that contradict fixed values); throws Error.
void validate(const Model& model, const OptimalControlProblem& problem);

/// Checks the solver options alone (validate calls it): tolerance finite and
/// > 0, max_iterations 0..kMaxIterations, print_level 0..kMaxPrintLevel,
/// mu_strategy and derivative_test among their values; throws Error.
void validate_solver_options(const OptimalControlProblem& problem);

/// Solves the problem; throws Error for invalid problems. A failure of Ipopt
/// is not thrown: the last iterate is returned with converged = false.
OptimalControlSolution solve(const Model& model, const OptimalControlProblem& problem);

/// A guess that starts from an earlier solution (coordinates, rates and
/// inputs over phase, so a different mesh or duration can reuse it).
OptimalControlProblem::Guess guess_from(const Model& model, const OptimalControlSolution& solution);

/// "q1" / "q1'" / "u_hip": the name of a point variable.
std::string variable_name(const Model& model, const PointVariable& v);

}  // namespace biodyn
