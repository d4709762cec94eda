// One revolution of a cyclist (bicycle_1dof, bicycle_3dof) from rest under
// bang-bang hip and knee torques switched by crank angle, and the searches
// over the switch angles: shared by the studies `learning` (seed 001,
// Tables 2.2-2.4) and `ankle_feedback_learning` (Table 3.1).
//
// Schedules: each joint of the left leg either applies +U on a window
// [on, off) of the crank angle (mod 2 pi) and -U elsewhere, or switches once,
// at theta_s, from one polarity to the other. The right leg does the same
// half a turn later (its own turning points, "shifted"), or applies the
// opposite torque at the same crank angle ("opposite", the seed's convention
// for one switch). +U extends: it drives theta1 or the knee angle up.
//
// Each revolution is integrated by the Simulator with the inputs from
// ScheduledInputs (piecewise constant in theta4) and a terminal event at
// theta4_0 + 2 pi. CVODE is restarted at every switch (terminal events at
// the nearest switch angles either way), so each stretch it integrates is
// smooth and the revolution time is a smooth function of the switch angles,
// which the derivative-free optimiser (NLopt BOBYQA) needs.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "biodyn/model.hpp"
#include "biodyn/simulate.hpp"
#include "biodyn/analysis/study.hpp"

namespace biodyn::studies {

// Crank angles (rad, in [0, 2 pi)) where theta1_l and the knee angle of the
// left leg are extremal; the right leg's are these plus pi.
struct TurningPoints {
  double hip_min, hip_max;
  double knee_min, knee_max;
};

/// As the extremal_angles study: a sweep of the crank samples the rates
/// d(angle)/d(theta4) from the velocity map, and each sign change is refined
/// by TOMS 748 with the loops closed from the sample before it.
TurningPoints turning_points(const Model& model);

/// Into [0, 2 pi).
double wrap_turn(double angle);
/// angle + 2 pi k, the smallest such value >= from.
double first_at_or_after(double angle, double from);

// One joint's torque against the crank angle, in units of the bound U:
// periodic, +1 on the window [on, off) (mod 2 pi) and -1 elsewhere; or one
// switch at theta_s from `before` to -`before`, not periodic, as the seed
// writes it ("U1 for theta4 <= theta_s, U2 for theta4 > theta_s"), so a crank
// that rolls back below its start keeps U1 and meets no second switch there.
struct Joint {
  bool periodic = true;
  double on = 0, off = 0;  // rad, periodic: on <= off <= on + 2 pi
  double theta_s = 0;      // rad, one switch
  int before = +1;
};

inline Joint window(double on, double off) { return {true, on, off, 0.0, +1}; }
inline Joint single_switch(double theta_s, int before) { return {false, 0.0, 0.0, theta_s, before}; }

// The right leg does what the left does half a turn later (its own turning
// points), or the opposite of the left at the same crank angle (the seed's
// convention for a single switch, and identical to "shifted" for a window
// of exactly half a turn).
enum class RightLeg { kShifted, kOpposite };

struct Schedule {
  Joint hip, knee;  // the left leg's
  RightLeg right = RightLeg::kShifted;
};

struct Sample {
  double t, theta4, rate;  // s, rad, rad/s
  std::vector<double> u;   // every input, in the model's order (N m)
  Eigen::VectorXd q;       // every coordinate (rad)
};

struct Revolution {
  bool completed = false;
  double time = 0;             // s: to theta4_0 + 2 pi, or where the run stopped
  double reached = 0;          // rad: the largest crank angle reached
  double work = 0;             // J: of the torques
  double energy_residual = 0;  // J: E(end) - E(0) - work
  int segments = 0;            // integrations between switches
  bool stalled = false;        // held at a switch
  bool failed = false;         // the integration gave up (searches only)
  bool turned_back = false;    // the crank stopped going forward (searches only)
};

struct RunOptions {
  double torque = 20;     // N m
  double rtol = 1e-8;
  double time_limit = 2;  // s
  bool tolerate_failures = false;
  // Stop a run where the crank stops going forward: at the first step after
  // the start with a crank rate <= 0 (searches only, see search_options).
  bool stop_when_turned_back = false;
};

/// The time for one revolution from rest at the independent coordinates
/// `q0` (rad; the crank angle theta4 among them), with the hip and knee
/// torques from `schedule` and the inputs in `feedback` (the ankles of
/// bicycle_3dof) from PD feedback. `trajectory`, if given, receives every
/// internal step.
Revolution revolve_from(const Model& model, const Schedule& schedule, const Eigen::VectorXd& q0,
                        const std::vector<ScheduledInputs::Feedback>& feedback, const RunOptions& options,
                        std::vector<Sample>* trajectory = nullptr);
/// bicycle_1dof: from rest at the crank angle `start` (rad).
Revolution revolve(const Model& model, const Schedule& schedule, double start, const RunOptions& options,
                   std::vector<Sample>* trajectory = nullptr);

/// The workspace of many revolutions of one model (a search's), for one
/// thread: one Simulator per tolerance, made once and re-initialised for
/// each run with that run's schedule swapped in, and the last start's closed
/// loops kept for the next run from the same coordinates. A run gives the
/// same figures as revolve_from above (which makes a Revolver for one run).
class Revolver {
 public:
  explicit Revolver(const Model& model);
  ~Revolver();
  Revolver(const Revolver&) = delete;
  Revolver& operator=(const Revolver&) = delete;
  const Model& model() const;
  Revolution revolve_from(const Schedule& schedule, const Eigen::VectorXd& q0,
                          const std::vector<ScheduledInputs::Feedback>& feedback, const RunOptions& options,
                          std::vector<Sample>* trajectory = nullptr);
  /// bicycle_1dof: from rest at the crank angle `start` (rad).
  Revolution revolve(const Schedule& schedule, double start, const RunOptions& options,
                     std::vector<Sample>* trajectory = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A table's status cell: "completed", or why not and how far the crank got
/// from `start` (rad); the time cell beside it is then empty.
std::string status_text(const Revolution& r, double start);

/// The objective: the revolution time, or, for a run that does not finish in
/// the time limit, the limit plus 1 s per radian still to go, so a search
/// is led toward schedules that get further.
double cost(const Revolution& r, double start, const RunOptions& options);

struct Minimum {
  std::vector<double> x;
  double value = INFINITY;
  int evaluations = 0;
  std::string status;  // NLopt's (run_nlopt)
};

using Objective = std::function<double(const std::vector<double>&)>;

/// BOBYQA from x0 in the box [lower, upper]: derivative-free, with a
/// quadratic model that suits the smooth, flat valley of the revolution time
/// around its minimum. The switch angles are wanted to 1e-4 deg.
Minimum minimize(const Objective& f, const std::vector<double>& x0, const std::vector<double>& lower,
                 const std::vector<double>& upper, double step, int max_evaluations);

/// The spacing of the searches' scans and their first steps (rad).
inline constexpr double kScanSpacing = 10 * 3.14159265358979323846 / 180;

/// A joint in a summary: `extension_from`, `extension_to` (rad, in [0, 2 pi))
/// or `switch` (rad) and `before` ("+" or "-").
nlohmann::ordered_json joint_json(const Joint& j);
/// A revolution in a summary: completed, time, reached, work,
/// energy_residual, segments.
nlohmann::ordered_json revolution_json(const Revolution& r);

/// The units of the summary keys both studies write (joint_json's, a
/// revolution's, the run options), for units_of; a study adds its own.
std::map<std::string, std::string> revolution_units();

/// A joint from the options `<joint>_on`, `<joint>_off` (deg: a window of
/// extension torque) or `<joint>_switch`, `<joint>_before` (deg, +-1: one
/// switch); errors name the options.
Joint joint_option(const StudyArgs& args, const std::string& joint, double start_deg);

/// The options of the searches from those of the final runs: rtol 1e-8 or
/// coarser, failures tolerated (a search can propose anything), and a run
/// stopped where the crank turns back (stop_when_turned_back). For one
/// degree of freedom (bicycle_1dof) under torques that depend on the crank
/// angle only, that changes no objective: the energy T(theta4) + V(theta4) -
/// W(theta4) (W the torques' work, a function of the angle) stays constant,
/// or falls with passive losses, so where the crank comes to rest it can
/// never pass, and the farthest angle, the cost of a run that does not
/// complete, is reached before it turns; the run to the time limit only
/// swings back and forth below it. With more degrees of freedom
/// (bicycle_3dof's feet) energy can pass between the crank and the feet, so
/// the crank could go further later, or even complete late: there this is a
/// scoring rule, a run that turns back scored from where it turned. None of
/// the searches' completed runs turned back on the way (measured, see
/// docs/performance.md), and a revolution that rolls back first is far from
/// the fastest the searches look for.
RunOptions search_options(const RunOptions& final);

/// The options torque, time_limit and rtol of the final runs, checked.
RunOptions final_options(const StudyArgs& args, const std::string& study, double torque, double time_limit);

}  // namespace biodyn::studies
