// The validated in-memory description of a model: what the parse stage
// produces and every later stage (derive, eliminate, emit) reads.
#pragma once

#include <ginac/ginac.h>

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace biodyn::gen {

/// A user error in a model file. what() is one line:
/// "file:line:col: error: message".
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What biodyn-gen says (at FILE:1:1) when GiNaC meets a pole while deriving
/// (its pole_error, a std::domain_error): no finer location is known.
inline constexpr const char* kSymbolicPole =
    "the derivation meets a division by zero (an expression such as 0^x, x/0 or log(0) in the model, "
    "in its symbolic form); rewrite that expression";

/// A constant of the derived equations that does not fit a double (numbers
/// in the model file whose products overflow): thrown while emitting, the
/// last guard that no inf or nan reaches generated code.
class NonFiniteConstant : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string non_finite_message(double value);

/// Where a value came from in the model file (1-based line and column).
struct SourceLocation {
  int line = 0;
  int column = 0;
};

struct Parameter {
  std::string name, unit, doc;
  double value = 0.0;
  GiNaC::symbol symbol;
  SourceLocation where;
};

struct Coordinate {
  std::string name, unit, doc;
  bool independent = false;
  double guess = 0.0;
  GiNaC::symbol q, qd, qdd;  // the coordinate, its rate and acceleration
  SourceLocation where;
};

struct Named {
  std::string name, unit, doc;
  SourceLocation where;
};

struct Segment : Named {
  GiNaC::ex mass, inertia;  // inertia about the centre of mass, 0 for a point mass
  GiNaC::ex com_x, com_y;   // centre of mass, functions of q and p
  GiNaC::ex angle;          // orientation, function of q and p (0 when no inertia)
};

struct Input : Named {
  GiNaC::symbol symbol;
  GiNaC::ex conjugate;  // the angle or length the input does work on
};

/// A passive generalised load: a scalar force/torque conjugate to an
/// expression, or a planar force applied at a point.
struct Load : Named {
  GiNaC::ex magnitude, conjugate;  // scalar form
  GiNaC::ex force_x, force_y;      // point form
  GiNaC::ex point_x, point_y;
  bool at_point = false;
};

struct Output : Named {
  GiNaC::ex expr;
};

// A condition that must stay > 0: on the coordinates (which branch of the
// loops is meant) or on the parameters (which parameter values make sense).
struct Condition : Named {
  GiNaC::ex expr;
};

struct Point {
  std::string name;
  GiNaC::ex x, y;
};

/// A muscle-tendon unit (De Groote et al. 2016) along a path of points.
/// Each muscle is also an input of the mechanics (appended to `inputs`, at
/// index `input`): the kernels read it as the tendon force F_T (N), whose
/// conjugate is -L, so B holds -dL/dq; users give its excitation.
struct Muscle : Named {
  std::vector<std::pair<GiNaC::ex, GiNaC::ex>> path;  // world points, functions of q and p
  GiNaC::ex length;  // L(q): the sum of the distances along the path
  // Functions of the parameters, in the order of the muscle_parameters kernel.
  GiNaC::ex max_isometric_force, optimal_fiber_length, tendon_slack_length, pennation_angle,
      max_contraction_velocity, activation_time, deactivation_time, tendon_stiffness;
  bool compliant_tendon = false;
  int input = -1;  // index into Model::inputs
};

struct Preset {
  std::string name, doc;
  std::vector<std::pair<int, double>> values;  // parameter index, value
};

struct Model {
  std::string file;  // as given to the generator
  std::string name, description;
  std::string source_text;  // the model file's bytes, for the hash
  SourceLocation constraints_where;

  std::vector<Parameter> parameters;
  std::vector<Coordinate> coordinates;
  std::vector<Segment> segments;
  std::vector<GiNaC::ex> constraints;  // scalar, = 0
  std::vector<SourceLocation> constraint_where;
  std::vector<Input> inputs;
  std::vector<Load> loads;
  std::vector<Muscle> muscles;         // each also an input (Muscle::input)
  std::vector<Output> outputs;
  std::vector<Condition> branch;       // of q and p
  std::vector<Condition> checks;       // of p only
  std::vector<Point> points;           // named points, in file order
  std::vector<std::vector<int>> drawing;  // polylines through points, for pictures
  std::vector<Preset> presets;
  GiNaC::ex gravity_x = 0, gravity_y = 0;

  std::vector<int> independent() const;
  std::vector<int> dependent() const;
  /// Substitutions of every parameter by its default value.
  GiNaC::exmap parameter_defaults() const;
  /// What the parameters must satisfy, each > 0: the positive masses and
  /// inertias of the segments that depend on parameters (checked by the
  /// reader at the defaults), then the model's own checks. The runtime
  /// applies them to every parameter override.
  std::vector<Condition> parameter_checks() const;
};

}  // namespace biodyn::gen
