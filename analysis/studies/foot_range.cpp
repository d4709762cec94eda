// foot_range: the physical range of the foot angle theta3 of bicycle_3dof
// against the crank angle (seed 001, sections 3.2 and 4.2, Figures 3.2, 3.9
// and 4.1). At a crank angle theta4, a foot angle theta3 of the left foot is
// physical when the left leg's loop closes and the knee-ankle-toe angle
// phi = pi - theta2 + theta3 lies in [gamma1, gamma2]. The range is reported
// as arcs [theta3_min, theta3_max] whose ends are found by bisection to
// 1e-12 rad: phi = gamma1, phi = gamma2, or the leg fully stretched or folded.
// The right foot has the same range shifted by 180 deg of crank (checked).
//
// Six cases in one run: three seats (upright, raised, recumbent) times two
// ankle ranges (physiological, seed_compatible), each applied to the model the
// user configured (--preset, then the case's presets, then --param, so an
// explicit parameter wins over the case presets; a --preset only matters for
// parameters the cases do not set).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/io.hpp"
#include "biodyn/analysis/cycling.hpp"
#include "biodyn/analysis/report.hpp"
#include "biodyn/analysis/study.hpp"
#include "biodyn/analysis/studies/foot_range.hpp"

namespace biodyn::studies {

const char* foot_bound_name(FootBound b) {
  switch (b) {
    case FootBound::kGamma1: return "phi = gamma1";
    case FootBound::kGamma2: return "phi = gamma2";
    case FootBound::kStretched: return "leg stretched";
    case FootBound::kFolded: return "leg folded";
    case FootBound::kNone: break;
  }
  return "none (whole circle)";
}

namespace {

constexpr double kTwoPi = 2 * kPi;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
// Continuation between nearby configurations: the whole way first, halving
// the step at most 30 times.
const ContinuationOptions kWalk{.max_step = std::numeric_limits<double>::infinity(), .max_failures = 30};
// Bisection stops when the bracket is this narrow (rad); the boundaries are
// then known far better than the 1e-6 deg the tests ask for.
constexpr double kBracket = 1e-12;
// The walk toward a fold stops this close to it (rad): Newton is near a
// singular Jacobian there, and phi is already within ~1e-5 rad of its limit.
constexpr double kFoldApproach = 1e-10;


/// Closes the loops of bicycle_3dof at chosen foot angles of one leg by
/// continuation, and finds the physical range of that foot at a crank angle.
/// The other foot is parked where its own leg closes with the largest margin:
/// the two legs' loops are independent, but the model solves both at once.
class FootProbe {
 public:
  FootProbe(const Model& model, bool right_leg) : model_(model), data_(model), right_leg_(right_leg) {
    const ModelInfo& info = model.info();
    const char* foot = right_leg ? "theta3_r" : "theta3_l";
    const char* other = right_leg ? "theta3_l" : "theta3_r";
    ind_foot_ = model.independent_position(foot);
    ind_other_ = model.independent_position(other);
    ind_crank_ = model.independent_position("theta4");
    q_foot_ = info.independent_index[ind_foot_];
    q_other_ = info.independent_index[ind_other_];
    q_crank_ = info.independent_index[ind_crank_];
    phi_output_ = model.output_index(right_leg ? "phi_r" : "phi_l");
    ankle_ = point_index(info, right_leg ? "A_r" : "A_l", "foot_range");
    other_ankle_ = point_index(info, right_leg ? "A_l" : "A_r", "foot_range");
    hip_ = point_index(info, "H", "foot_range");
    const Eigen::VectorXd& p = model.parameters();
    l1_ = p[model.parameter_index("l1")];
    l2_ = p[model.parameter_index("l2")];
    gamma1_ = p[model.parameter_index("gamma1")];
    gamma2_ = p[model.parameter_index("gamma2")];
    scratch_ = data_.q;
    points_.resize(2 * info.num_points);
  }

  /// The arcs of physical foot angles at crank angle `theta4` (rad), with
  /// the loop-closure set scanned every `scan_step` rad. Arcs narrower than
  /// the scan step between two scan points can be missed.
  std::vector<FootArc> range_at(double theta4, double scan_step);

  /// The largest distance (rad) between the last configuration the walk
  /// toward a fold reached and the fold, over all calls.
  double unresolved() const { return unresolved_; }

 private:
  struct Sample {
    double theta3, phi;
    Eigen::VectorXd q;
  };
  // Closed runs [first, last] of scan indices, unwrapped from an open index
  // so that none crosses the end of the scan.
  struct Run {
    int first, last;
  };
  std::vector<FootArc> arcs_of_run(const Run& run, bool whole_circle, int n, double h, double parked, double theta4);
  std::vector<FootArc> physical_arcs(const std::vector<Sample>& samples, double lo, FootBound lo_kind, double hi,
                                     FootBound hi_kind);

  // Margin (m) by which the leg with ankle point `ankle` closes when its foot
  // (q index `foot_q`) is at `theta3`: > 0 when the ankle-hip distance lies
  // strictly between |l1 - l2| and l1 + l2. The fold where the loop stops
  // closing is a singular point of the Newton solve, so it is located with
  // the model's point kernel instead. `kind` says which bound is nearer.
  double reach_margin(int foot_q, int ankle, double theta3, double theta4, FootBound* kind = nullptr) {
    scratch_[foot_q] = theta3;
    scratch_[q_crank_] = theta4;
    model_.info().point_positions(model_.args(scratch_.data()), points_.data());
    const double dist =
        std::hypot(points_[2 * ankle] - points_[2 * hip_], points_[2 * ankle + 1] - points_[2 * hip_ + 1]);
    const double outer = l1_ + l2_ - dist, inner = dist - std::abs(l1_ - l2_);
    if (kind) *kind = outer < inner ? FootBound::kStretched : FootBound::kFolded;
    return std::min(outer, inner);
  }

  // Moves the independent coordinates of the solved data_.q to (foot, other,
  // crank) in as few steps as Newton allows (the whole way first, the step
  // halved on failure). Returns false (data_.q at the last closed
  // configuration) when it cannot.
  bool move(double foot, double other, double crank) {
    double target[3];
    target[ind_foot_] = foot, target[ind_other_] = other, target[ind_crank_] = crank;
    return continue_positions(model_, data_, target, kWalk).closed;
  }
  bool move_foot(double theta3) { return move(theta3, data_.q[q_other_], data_.q[q_crank_]); }

  // Closes the loops at (foot, other, crank): by continuation from the last
  // solved configuration when there is one, else by assembly from the
  // model's reference configuration.
  void place(double foot, double other, double crank) {
    if (solved_ && move(foot, other, crank)) return;
    // assemble's continuation from the reference configuration follows
    // straight paths in the coordinates; for some reachable targets every
    // path it tries leaves the region where the loops close while the path
    // to the same configuration a turn away does not. The requested angles
    // are restored after (theta3 enters only through sine and cosine).
    std::string first_error;
    for (double turn_foot : {0.0, -kTwoPi, kTwoPi})
      for (double turn_other : {0.0, -kTwoPi, kTwoPi}) {
        double q_independent[3];
        q_independent[ind_foot_] = foot + turn_foot;
        q_independent[ind_other_] = other + turn_other;
        q_independent[ind_crank_] = crank;
        try {
          assemble(model_, data_, q_independent);
          data_.q[q_foot_] = foot, data_.q[q_other_] = other;
          solve_positions(model_, data_);
          solved_ = true;
          return;
        } catch (const Error& e) {
          if (first_error.empty()) first_error = e.what();
        }
      }
    throw Error(first_error);
  }

  double phi() {
    compute_outputs(model_, data_);
    return wrap_positive(data_.outputs[phi_output_]);
  }
  bool inside(double phi) const { return phi >= gamma1_ && phi <= gamma2_; }
  Sample sample() {
    const double p = phi();
    return {data_.q[q_foot_], p, data_.q};
  }

  // Walks from the solved configuration over the foot angles `targets`
  // (in order), then toward the fold at `fold`, appending samples; stops
  // early where Newton cannot follow (only next to a fold).
  void walk(const std::vector<double>& targets, double fold, std::vector<Sample>& out) {
    double reached = data_.q[q_foot_];
    for (double t : targets) {
      if (!move_foot(t)) return note_unresolved(reached, fold);
      out.push_back(sample());
      reached = t;
    }
    const double gap = fold - reached;
    for (double f = 0.5; std::abs(gap * f) >= kFoldApproach; f *= 0.5) {
      if (!move_foot(fold - gap * f)) return note_unresolved(reached, fold);
      out.push_back(sample());
      reached = fold - gap * f;
    }
    note_unresolved(reached, fold);
  }
  void note_unresolved(double reached, double fold) { unresolved_ = std::max(unresolved_, std::abs(fold - reached)); }

  // Bisection between samples a and b whose predicates differ; returns the
  // boundary and sets the kind (which of gamma1, gamma2 phi meets there).
  double boundary(const Sample& a, const Sample& b, FootBound* kind, double* phi_at) {
    data_.q = a.q;
    double lo = a.theta3, hi = b.theta3;
    const bool inside_lo = inside(a.phi);
    double last_phi = a.phi;
    for (int iter = 0; iter < 200 && std::abs(hi - lo) > kBracket; ++iter) {
      const double mid = 0.5 * (lo + hi);
      if (!move_foot(mid)) throw Error("foot_range: the loop does not close at theta3 = " + std::to_string(deg(mid)) +
                                       " deg between two closed configurations");
      last_phi = phi();
      (inside(last_phi) == inside_lo ? lo : hi) = mid;
    }
    *kind = std::abs(last_phi - gamma1_) < std::abs(last_phi - gamma2_) ? FootBound::kGamma1 : FootBound::kGamma2;
    *phi_at = last_phi;
    return 0.5 * (lo + hi);
  }

  // The fold (rad) between a closed foot angle and an open one: the root of
  // this leg's reach margin, by TOMS 748 (refine_root) to kBracket; the end
  // of the final bracket on the closed side.
  double fold(double closed, double open, double theta4, FootBound* kind) {
    const auto margin = [&](double theta3) { return reach_margin(q_foot_, ankle_, theta3, theta4); };
    const double a = std::min(closed, open), b = std::max(closed, open);
    const double root = refine_root(margin, a, b, margin(a), margin(b), kBracket);
    // Within kBracket of the root: step to the closed side if need be.
    const double end = margin(root) > 0 ? root : root + (closed < open ? -kBracket : kBracket);
    reach_margin(q_foot_, ankle_, end, theta4, kind);
    return end;
  }

  const Model& model_;
  Data data_;
  bool right_leg_;
  int ind_foot_, ind_other_, ind_crank_, q_foot_, q_other_, q_crank_, phi_output_, ankle_, other_ankle_, hip_;
  double l1_, l2_, gamma1_, gamma2_;
  Eigen::VectorXd scratch_;
  std::vector<double> points_;
  bool solved_ = false;
  double unresolved_ = 0;
};

std::vector<FootArc> FootProbe::range_at(double theta4, double scan_step) {
  // Park the other foot where its leg closes with the largest margin.
  double parked = 0, best = -1e9;
  for (int k = 0; k < 36; ++k) {
    const double t = -kPi + k * kTwoPi / 36;
    const double m = reach_margin(q_other_, other_ankle_, t, theta4);
    if (m > best) best = m, parked = t;
  }
  if (!(best > 0))
    throw Error(std::string("the ") + (right_leg_ ? "left" : "right") +
                " leg cannot reach its pedal at any foot angle, and the model closes both legs' loops at once");

  // Scan where this leg's loop closes.
  const int n = std::max(8, static_cast<int>(std::lround(kTwoPi / scan_step)));
  const double h = kTwoPi / n;
  std::vector<double> margin(n);
  int open = -1;
  for (int i = 0; i < n; ++i) {
    margin[i] = reach_margin(q_foot_, ankle_, -kPi + i * h, theta4);
    if (!(margin[i] > 0) && open < 0) open = i;
  }
  std::vector<Run> runs;
  const bool whole_circle = open < 0;
  if (whole_circle) {
    runs.push_back({0, n});
  } else {
    for (int j = open + 1; j <= open + n; ++j) {
      const bool closed = margin[j % n] > 0;
      if (!closed) continue;
      if (runs.empty() || runs.back().last != j - 1) runs.push_back({j, j});
      else runs.back().last = j;
    }
  }
  std::vector<FootArc> arcs;
  for (const Run& run : runs) {
    const std::vector<FootArc> found = arcs_of_run(run, whole_circle, n, h, parked, theta4);
    arcs.insert(arcs.end(), found.begin(), found.end());
  }
  // Minimum in [-pi, pi), sorted.
  for (FootArc& arc : arcs) {
    const double shift = kTwoPi * std::floor((arc.min + kPi) / kTwoPi);
    arc.min -= shift;
    arc.max -= shift;
  }
  std::sort(arcs.begin(), arcs.end(), [](const FootArc& a, const FootArc& b) { return a.min < b.min; });
  return arcs;
}

// One closed run of the scan: its folds, the walks from its middle to both
// ends, and the arcs of physical foot angles along it.
std::vector<FootArc> FootProbe::arcs_of_run(const Run& run, bool whole_circle, int n, double h, double parked,
                                            double theta4) {
  auto theta = [&](int i) { return -kPi + i * h; };  // i may run past n (unwrapped)
  FootBound lo_kind = FootBound::kNone, hi_kind = FootBound::kNone;
  const double lo = whole_circle ? theta(0) : fold(theta(run.first), theta(run.first - 1), theta4, &lo_kind);
  const double hi = whole_circle ? theta(n) : fold(theta(run.last), theta(run.last + 1), theta4, &hi_kind);
  const int mid = (run.first + run.last) / 2;
  place(theta(mid), parked, theta4);
  const Eigen::VectorXd anchor = data_.q;
  std::vector<Sample> up{sample()}, down;
  // On a whole circle the walks end exactly at theta(0) and theta(n), the
  // same configuration, so there is no fold to approach.
  std::vector<double> targets;
  for (int i = mid + 1; i <= run.last; ++i) targets.push_back(theta(i));
  walk(targets, hi, up);
  data_.q = anchor;
  targets.clear();
  for (int i = mid - 1; i >= run.first; --i) targets.push_back(theta(i));
  walk(targets, lo, down);
  data_.q = anchor;  // the next crank angle continues from the middle of the run
  std::vector<Sample> samples(down.rbegin(), down.rend());
  samples.insert(samples.end(), up.begin(), up.end());
  std::vector<FootArc> found = physical_arcs(samples, lo, lo_kind, hi, hi_kind);
  // On a whole circle the arcs through theta3 = -pi are one arc.
  if (whole_circle && found.size() > 1 && found.front().min_kind == FootBound::kNone &&
      found.back().max_kind == FootBound::kNone) {
    found.front().min = found.back().min - kTwoPi;
    found.front().min_kind = found.back().min_kind;
    found.front().phi_min = found.back().phi_min;
    found.pop_back();
  }
  return found;
}

// Arcs of samples inside [gamma1, gamma2], ends refined by bisection; the
// run's ends lo, hi where the first or last sample is inside.
std::vector<FootArc> FootProbe::physical_arcs(const std::vector<Sample>& samples, double lo, FootBound lo_kind,
                                              double hi, FootBound hi_kind) {
  std::vector<FootArc> found;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (!inside(samples[i].phi)) continue;
    if (i == 0 || !inside(samples[i - 1].phi)) {
      FootArc arc;
      if (i == 0) {
        arc.min = lo;
        arc.min_kind = lo_kind;
        arc.phi_min = samples[0].phi;
      } else {
        arc.min = boundary(samples[i - 1], samples[i], &arc.min_kind, &arc.phi_min);
      }
      found.push_back(arc);
    }
    if (i + 1 == samples.size() || !inside(samples[i + 1].phi)) {
      FootArc& arc = found.back();
      if (i + 1 == samples.size()) {
        arc.max = hi;
        arc.max_kind = hi_kind;
        arc.phi_max = samples[i].phi;
      } else {
        arc.max = boundary(samples[i], samples[i + 1], &arc.max_kind, &arc.phi_max);
      }
    }
  }
  return found;
}

// ---------------------------------------------------------------------------
// The study: six cases, a revolution each.

using Intervals = std::vector<std::array<double, 2>>;  // sorted, disjoint, rad

// The arcs at one crank angle as intervals of [window, window + 2 pi].
Intervals as_intervals(const std::vector<FootArc>& arcs, double window) {
  Intervals out;
  for (const FootArc& a : arcs) {
    if (a.max - a.min >= kTwoPi - 1e-12) return {{window, window + kTwoPi}};
    const double lo = window + wrap_positive(a.min - window), hi = lo + (a.max - a.min);
    if (hi <= window + kTwoPi) {
      out.push_back({lo, hi});
    } else {
      out.push_back({lo, window + kTwoPi});
      out.push_back({window, hi - kTwoPi});
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

Intervals intersect(const Intervals& a, const Intervals& b) {
  Intervals out;
  for (const auto& x : a)
    for (const auto& y : b) {
      const double lo = std::max(x[0], y[0]), hi = std::min(x[1], y[1]);
      if (lo < hi) out.push_back({lo, hi});
    }
  std::sort(out.begin(), out.end());
  return out;
}

bool contains(const Intervals& set, double x) {
  for (const auto& i : set)
    if (x >= i[0] && x <= i[1]) return true;
  return false;
}

// Length (rad) of the part of [lo, hi] where the foot is above the
// horizontal (theta3 in (-pi, 0) modulo 2 pi: the toes higher than the ankle).
double above_horizontal(double lo, double hi) {
  double total = 0;
  for (int k = -2; k <= 2; ++k) {
    const double a = std::max(lo, -kPi + k * kTwoPi), b = std::min(hi, k * kTwoPi);
    if (a < b) total += b - a;
  }
  return total;
}

// The window start: the middle of the widest gap of theta3 that no crank
// angle makes physical, so no arc crosses the window's end (rounded to whole
// degrees for readable axes). -180 deg when there is no gap.
double choose_window(const std::vector<std::vector<FootArc>>& arcs) {
  std::vector<bool> covered(360, false);
  for (const auto& at : arcs)
    for (const FootArc& a : at)
      for (int b = 0; b < 360; ++b) {
        const double x = rad(b + 0.5);
        const double rel = wrap_positive(x - a.min);
        if (rel <= a.max - a.min) covered[b] = true;
      }
  int best_start = -1, best_len = 0;
  for (int start = 0; start < 360; ++start) {
    if (covered[start] || !covered[(start + 359) % 360]) continue;
    int len = 0;
    while (len < 360 && !covered[(start + len) % 360]) ++len;
    if (len > best_len) best_len = len, best_start = start;
  }
  if (best_start < 0) return -kPi;
  // In (-360, 0], so that the window holds theta3 = 0 (a level foot).
  const double w = std::fmod(std::round(best_start + 0.5 * best_len), 360.0);  // deg, in [0, 360)
  return rad(w > 0 ? w - 360 : w);
}

nlohmann::ordered_json interval_json(const Intervals& set) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const auto& i : set) out.push_back({i[0], i[1]});
  return out;
}


void check(const FootRangeOptions& o) {
  if (!(o.step_deg > 0 && o.step_deg <= 90))
    throw Error("foot_range: step must be a crank angle step in (0, 90] deg, got " + std::to_string(o.step_deg));
  if (!(o.scan_deg >= 0.01 && o.scan_deg <= 10))
    throw Error("foot_range: scan must be a foot angle step in [0.01, 10] deg, got " + std::to_string(o.scan_deg));
  if (!std::isfinite(o.fixed_theta3_deg)) throw Error("foot_range: fixed_theta3 must be a finite angle in deg");
}

// One case over the revolution: its arcs, window, and the right foot's
// symmetry (at theta4 = 0 and 90 deg) folded into r.
void sweep_case(FootRangeCase& c, FootRangeResult& r, Progress* progress, const std::string& where) {
  const double step_deg = r.options.step_deg, scan = rad(r.options.scan_deg);
  FootProbe probe(c.model, false);
  for (int k = 0; k < r.crank_steps; ++k) {
    const double theta4 = rad(k * step_deg);
    if (progress) (*progress)(where + ", crank angle " + number(k * step_deg) + " deg (" + std::to_string(k + 1) + "/" +
                              std::to_string(r.crank_steps) + ")");
    try {
      c.arcs.push_back(probe.range_at(theta4, scan));
    } catch (const Error& e) {
      throw Error("foot_range, case " + c.name + ": " + at_crank_angle(c.model, theta4, e));
    }
    r.max_arcs = std::max(r.max_arcs, c.arcs.back().size());
  }
  r.unresolved = std::max(r.unresolved, probe.unresolved());
  c.window = choose_window(c.arcs);
  // The right foot's range at theta4 is the left foot's at theta4 + 180 deg.
  for (double t : {0.0, 90.0}) {
    FootProbe left(c.model, false), right(c.model, true);
    const auto a = left.range_at(rad(t + 180), scan), b = right.range_at(rad(t), scan);
    if (a.size() != b.size()) {
      r.symmetry = std::max(r.symmetry, kTwoPi);
      continue;
    }
    for (size_t i = 0; i < a.size(); ++i)
      r.symmetry = std::max({r.symmetry, std::abs(std::remainder(a[i].min - b[i].min, kTwoPi)),
                             std::abs(std::remainder(a[i].max - b[i].max, kTwoPi))});
  }
}

// Seed 3.2: "for the foot to remain close to perpendicular to the calf
// (phi = 90 deg), theta3 must be close to 90 deg, the calf nearly
// horizontal". Upright, the phi = 90 deg ends of the range [90, 140] deg
// give theta3 there; the calf angle is then theta2 = theta3 + 90 deg.
void perpendicular_foot(const Model& base, const std::vector<std::pair<std::string, double>>& parameters,
                        FootRangeResult& r) {
  Model perpendicular = base.with_preset("upright");
  if (!parameters.empty()) perpendicular = perpendicular.with_parameters(parameters);
  perpendicular = perpendicular.with_parameters({{"gamma1", rad(90)}, {"gamma2", rad(140)}});
  FootProbe probe(perpendicular, false);
  double lo = 1e9, hi = -1e9;
  for (int k = 0; k < r.crank_steps; ++k) {
    const double theta4 = rad(k * r.options.step_deg);
    std::vector<FootArc> arcs;
    try {
      arcs = probe.range_at(theta4, rad(r.options.scan_deg));
    } catch (const Error& e) {
      throw Error("foot_range, phi = 90 deg: " + at_crank_angle(perpendicular, theta4, e));
    }
    bool any = false;
    for (const FootArc& a : arcs)
      for (const auto& [theta3, kind] : {std::pair{a.min, a.min_kind}, std::pair{a.max, a.max_kind}}) {
        if (kind != FootBound::kGamma1) continue;
        const double t = -kPi + wrap_positive(theta3 + kPi);
        lo = std::min(lo, t), hi = std::max(hi, t), any = true;
      }
    r.phi_90_found += any;
  }
  r.phi_90_lo = lo, r.phi_90_hi = hi;
}

// Where an extreme of a quantity over the crank angles occurs.
struct Extreme {
  double min = 1e9, min_at = kNan, max = -1e9, max_at = kNan;
  void add(double v, double at) {
    if (v < min) min = v, min_at = at;
    if (v > max) max = v, max_at = at;
  }
  nlohmann::ordered_json json() const { return {{"min", min}, {"min_at_theta4", min_at}, {"max", max}, {"max_at_theta4", max_at}}; }
};

// The summary of one case: spans, bounds and widths over the revolution,
// and the fixed foot angle's check (all angles rad).
nlohmann::ordered_json case_json(size_t index, const FootRangeCase& c, const FootRangeResult& r) {
  const Eigen::VectorXd& p = c.model.parameters();
  nlohmann::ordered_json j;
  j["index"] = index;
  j["case"] = c.name;
  j["seat"] = c.seat;
  j["ankle_range"] = c.range;
  j["changed_parameters"] = c.model.changed_parameters();
  for (const char* name : {"d", "xi", "gamma1", "gamma2"}) j[name] = p[c.model.parameter_index(name)];
  j["theta3_window"] = {rad(std::round(deg(c.window))), rad(std::round(deg(c.window)) + 360)};
  double lo = 1e9, hi = -1e9, lo_at = kNan, hi_at = kNan;
  Extreme low_bound, high_bound, width_range;
  int unreachable = 0, several = 0, fixed_ok = 0;
  double width_tdc = kNan, width_bdc = kNan, tdc_distance = 1e9, bdc_distance = 1e9, first_fixed_fail = kNan;
  Intervals always{{c.window, c.window + kTwoPi}};
  const double fixed = c.window + wrap_positive(rad(r.options.fixed_theta3_deg) - c.window);
  for (int k = 0; k < r.crank_steps; ++k) {
    const double t4 = k * r.options.step_deg;  // deg, for the distances to TDC and BDC
    const Intervals set = as_intervals(c.arcs[k], c.window);
    always = intersect(always, set);
    if (contains(set, fixed)) ++fixed_ok;
    else if (std::isnan(first_fixed_fail)) first_fixed_fail = rad(t4);
    if (c.arcs[k].empty()) {
      ++unreachable;
      continue;
    }
    several += c.arcs[k].size() > 1;
    double low = 1e9, high = -1e9, width = 0;
    for (const FootArc& a : c.arcs[k]) {
      const double l = c.window + wrap_positive(a.min - c.window);
      low = std::min(low, l), high = std::max(high, l + a.max - a.min), width += a.max - a.min;
    }
    if (low < lo) lo = low, lo_at = rad(t4);
    if (high > hi) hi = high, hi_at = rad(t4);
    low_bound.add(low, rad(t4)), high_bound.add(high, rad(t4)), width_range.add(width, rad(t4));
    if (std::abs(t4 - 90) < tdc_distance) tdc_distance = std::abs(t4 - 90), width_tdc = width;
    if (std::abs(t4 - 270) < bdc_distance) bdc_distance = std::abs(t4 - 270), width_bdc = width;
  }
  j["theta3_span"] = {lo, hi};
  j["theta3_span_at_theta4"] = {lo_at, hi_at};
  j["lower_bound"] = low_bound.json();
  j["upper_bound"] = high_bound.json();
  j["width_at_tdc"] = width_tdc;  // at the crank angle of the grid nearest 90 deg
  j["width_at_bdc"] = width_bdc;  // nearest 270 deg
  j["width"] = width_range.json();
  j["crank_angles"] = r.crank_steps;
  j["crank_angles_with_several_arcs"] = several;
  j["crank_angles_foot_cannot_reach"] = unreachable;
  double above = 0;
  for (const auto& i : always) above += above_horizontal(i[0], i[1]);
  j["fixed_theta3_feasible"] = interval_json(always);
  j["fixed_above_horizontal_feasible"] = above > 0;
  j["fixed_theta3_check"] = {{"theta3", rad(r.options.fixed_theta3_deg)},
                             {"feasible_whole_revolution", fixed_ok == r.crank_steps},
                             {"feasible_crank_fraction", static_cast<double>(fixed_ok) / r.crank_steps}};
  if (!std::isnan(first_fixed_fail))  // absent when feasible all round (no NaN, no null)
    j["fixed_theta3_check"]["first_infeasible_theta4"] = first_fixed_fail;
  return j;
}

// Seed statements next to ours (upright and recumbent at their seed-
// compatible ranges; the seed gives no gamma values).
nlohmann::ordered_json seed_comparison(const nlohmann::ordered_json& jcases, const nlohmann::ordered_json& phi_90) {
  const auto& up_seed = jcases[1];
  const auto& rec_seed = jcases[5];
  const auto& up_phys = jcases[0];
  return {
      {"upright_seed_span", {{"seed", {rad(-90), rad(180)}}, {"ours_seed_compatible", up_seed["theta3_span"]}}},
      {"recumbent_seed_span", {{"seed", {rad(-180), rad(90)}}, {"ours_seed_compatible", rec_seed["theta3_span"]}}},
      {"upright_fixed_foot_above_horizontal",
       {{"seed", "impossible"}, {"ours_seed_compatible", up_seed["fixed_above_horizontal_feasible"]}}},
      {"upright_10deg_fixed_feasible",
       {{"seed", true},
        {"ours_seed_compatible", up_seed["fixed_theta3_check"]["feasible_whole_revolution"]},
        {"ours_physiological", up_phys["fixed_theta3_check"]["feasible_whole_revolution"]}}},
      {"upright_theta3_at_phi_90", {{"seed", "close to 90 deg"}, {"ours", phi_90["theta3"]}}},
      {"raised_wider_near_tdc",
       {{"seed", "wider than upright near TDC"},
        {"ours_physiological", {jcases[0]["width_at_tdc"], jcases[2]["width_at_tdc"]}},
        {"ours_seed_compatible", {jcases[1]["width_at_tdc"], jcases[3]["width_at_tdc"]}}}},
      {"upright_physiological_min_pitch_down",
       {{"models_md", {rad(20), rad(65)}}, {"ours", {up_phys["lower_bound"]["min"], up_phys["lower_bound"]["max"]}}}}};
}

// The units of the summary's numbers (docs/outputs.md).
nlohmann::ordered_json summary_units() {
  nlohmann::ordered_json u = {{"options.step", "rad"}, {"options.scan", "rad"}, {"options.fixed_theta3", "rad"},
                              {"crank_step", "rad"}, {"scan_step", "rad"}, {"boundary_bracket", "rad"},
                              {"fold_unresolved", "rad"}, {"right_leg_symmetry_max_diff", "rad"},
                              {"fixed_theta3", "rad"}, {"cases.d", "m"}};
  for (const char* key : {"xi", "gamma1", "gamma2", "theta3_window", "theta3_span", "theta3_span_at_theta4",
                          "lower_bound.min", "lower_bound.min_at_theta4", "lower_bound.max", "lower_bound.max_at_theta4",
                          "upper_bound.min", "upper_bound.min_at_theta4", "upper_bound.max", "upper_bound.max_at_theta4",
                          "width_at_tdc", "width_at_bdc", "width.min", "width.min_at_theta4", "width.max",
                          "width.max_at_theta4", "fixed_theta3_feasible", "fixed_theta3_check.theta3",
                          "fixed_theta3_check.first_infeasible_theta4"})
    u[std::string("cases.") + key] = "rad";
  u["cases.fixed_theta3_check.feasible_crank_fraction"] = "1";
  for (const char* key : {"upright_phi_90.theta3", "upright_phi_90.theta2"}) u[key] = "rad";
  for (const char* key : {"upright_seed_span", "recumbent_seed_span", "raised_wider_near_tdc",
                          "upright_physiological_min_pitch_down"})
    for (const char* side : {"seed", "models_md", "ours", "ours_seed_compatible", "ours_physiological"})
      if (!(std::string(side) == "seed" && std::string(key) == "raised_wider_near_tdc"))
        u[std::string("seed_comparison.") + key + "." + side] = "rad";
  u["seed_comparison.upright_theta3_at_phi_90.ours"] = "rad";
  return u;
}

// The wide table: per crank angle, up to max_arcs arcs per case (empty
// cells where a case has fewer: gnuplot skips them), in each case's window.
void write_range_csv(const FootRangeResult& r, const std::string& path) {
  std::vector<std::string> columns{"theta4 [rad]"};
  for (const FootRangeCase& c : r.cases)
    for (size_t i = 1; i <= r.max_arcs; ++i) {
      columns.push_back(c.name + "_min" + std::to_string(i) + " [rad]");
      columns.push_back(c.name + "_max" + std::to_string(i) + " [rad]");
    }
  std::ostringstream table;
  table.precision(17);
  for (size_t i = 0; i < columns.size(); ++i) table << (i ? "," : "") << columns[i];
  table << "\n";
  for (int k = 0; k < r.crank_steps; ++k) {
    table << rad(k * r.options.step_deg);
    for (const FootRangeCase& c : r.cases)
      for (size_t i = 0; i < r.max_arcs; ++i) {
        if (i < c.arcs[k].size()) {
          const FootArc& a = c.arcs[k][i];
          const double lo = c.window + wrap_positive(a.min - c.window);
          table << "," << lo << "," << lo + a.max - a.min;
        } else {
          table << ",,";
        }
      }
    table << "\n";
  }
  write_file_atomic(path, table.str());
}

// The long table: every arc with what ends it.
void write_boundaries_csv(const FootRangeResult& r, const std::string& path) {
  CsvWriter table(path, {"case [1]", "theta4 [rad]", "arc [1]", "theta3_min [rad]", "theta3_max [rad]", "min_kind [1]",
                         "max_kind [1]", "phi_at_min [rad]", "phi_at_max [rad]"});
  for (size_t ci = 0; ci < r.cases.size(); ++ci)
    for (int k = 0; k < r.crank_steps; ++k)
      for (size_t i = 0; i < r.cases[ci].arcs[k].size(); ++i) {
        const FootRangeCase& c = r.cases[ci];
        const FootArc& a = c.arcs[k][i];
        const double lo = c.window + wrap_positive(a.min - c.window);
        table.row({static_cast<double>(ci), rad(k * r.options.step_deg), static_cast<double>(i), lo,
                   lo + a.max - a.min, static_cast<double>(a.min_kind), static_cast<double>(a.max_kind), a.phi_min,
                   a.phi_max});
      }
  table.close();
}

// One panel per seat: every arc as a bar over its crank-angle step (an arc
// count that changes with the crank angle needs no bookkeeping), the
// bisected ends as dots; degrees on the axes.
void plot_range(const FootRangeResult& r, const std::string& boundaries_csv, StudyOutput& out) {
  const double step_deg = r.options.step_deg, fixed_deg = r.options.fixed_theta3_deg;
  std::ostringstream gp;
  gp << "set datafile separator ','\nset datafile columnheaders\n"
     << "set multiplot layout 1,3 title 'bicycle_3dof: physical range of the left foot angle theta3 (right foot: "
        "the same, 180 deg of crank later)'\n"
     << "set xlabel 'crank angle theta4 [deg] (TDC 90)'\nset ylabel 'foot angle theta3 [deg] (> 0: toes down)'\n"
     << "set xrange [0:360]\nset xtics 60\nset grid\nset key below font 'Sans,9'\n"
     << "set style fill transparent solid 0.35 noborder\nd(x) = x * 180 / pi\n";
  for (int seat = 0; seat < 3; ++seat) {
    const Model& m = r.cases[2 * seat].model;
    gp << "set title '" << r.cases[2 * seat].seat << " (d = " << m.parameters()[m.parameter_index("d")]
       << " m, xi = " << deg(m.parameters()[m.parameter_index("xi")]) << " deg)'\nplot ";
    for (int which = 0; which < 2; ++which) {
      const size_t ci = 2 * seat + which;
      const FootRangeCase& c = r.cases[ci];
      const char* color = which ? "'#3070d0'" : "'#d05030'";
      char label[160];
      std::snprintf(label, sizeof label, "%s: phi in [%g, %g] deg", c.range.c_str(),
                    deg(c.model.parameters()[c.model.parameter_index("gamma1")]),
                    deg(c.model.parameters()[c.model.parameter_index("gamma2")]));
      const std::string select = "($1 == " + std::to_string(ci) + " ? d($2) : NaN)";
      gp << (which ? ", " : "") << gnuplot_string(boundaries_csv) << " using " << select
         << ":((d($4) + d($5)) / 2):(" << 0.5 * step_deg << "):((d($5) - d($4)) / 2) with boxxyerror lc rgb " << color
         << " title '" << label << "', "
         << "'' using " << select << ":(d($4)) with points pt 7 ps 0.3 lc rgb " << color << " notitle, "
         << "'' using " << select << ":(d($5)) with points pt 7 ps 0.3 lc rgb " << color << " notitle";
    }
    gp << ", " << fixed_deg << " with lines dt 2 lc rgb 'black' title 'theta3 = " << fixed_deg << " deg'\n";
  }
  gp << "unset multiplot\n";
  render_plot(out.path("range.png"), gp.str(), 1650, 680);
}

void run(const StudyArgs& args, StudyOutput& out) {
  allow_options(args, "foot_range", {"step", "scan", "fixed_theta3"});
  FootRangeOptions o;
  o.step_deg = option(args, "step", o.step_deg);
  o.scan_deg = option(args, "scan", o.scan_deg);
  o.fixed_theta3_deg = option(args, "fixed_theta3", o.fixed_theta3_deg);
  report_foot_range(compute_foot_range(configured_model("bicycle_3dof", args), args.parameters, o, &out.progress), out);
}

}  // namespace

FootRangeResult compute_foot_range(const Model& base, const std::vector<std::pair<std::string, double>>& parameters,
                                   const FootRangeOptions& options, Progress* progress) {
  check(options);
  FootRangeResult r;
  r.options = options;
  r.crank_steps = static_cast<int>(std::ceil(360.0 / options.step_deg - 1e-9));
  for (const char* seat : {"upright", "raised", "recumbent"})
    for (const char* range : {"physiological", "seed_compatible"}) {
      // The raised seat is the upright one with d = 0.8 m (seed 3.8).
      Model m = base.with_preset(std::string(seat) == "raised" ? "upright" : seat).with_preset(seat).with_preset(range);
      if (!parameters.empty()) m = m.with_parameters(parameters);
      r.cases.push_back({seat, range, std::string(seat) + "_" + range, m, {}, -kPi});
    }
  for (size_t ci = 0; ci < r.cases.size(); ++ci)
    sweep_case(r.cases[ci], r, progress,
               "case " + r.cases[ci].name + " (" + std::to_string(ci + 1) + "/" + std::to_string(r.cases.size()) + ")");
  if (progress) (*progress)("upright, phi in [90, 140] deg");
  perpendicular_foot(base, parameters, r);
  return r;
}

void report_foot_range(const FootRangeResult& r, StudyOutput& out) {
  const std::string range_csv = out.path("range.csv");
  write_range_csv(r, range_csv);
  const std::string boundaries_csv = out.path("boundaries.csv");
  write_boundaries_csv(r, boundaries_csv);
  auto& s = out.summary;
  s["model"] = "bicycle_3dof";
  s["options"] = {{"step", rad(r.options.step_deg)}, {"scan", rad(r.options.scan_deg)}, {"fixed_theta3", rad(r.options.fixed_theta3_deg)}};
  s["crank_step"] = rad(r.options.step_deg);
  s["scan_step"] = rad(r.options.scan_deg);
  s["boundary_bracket"] = kBracket;
  s["fold_unresolved"] = r.unresolved;
  s["right_leg_symmetry_max_diff"] = r.symmetry;
  s["kinds"] = {{"0", foot_bound_name(FootBound::kNone)},     {"1", foot_bound_name(FootBound::kGamma1)},
                {"2", foot_bound_name(FootBound::kGamma2)},   {"3", foot_bound_name(FootBound::kStretched)},
                {"4", foot_bound_name(FootBound::kFolded)}};
  s["fixed_theta3"] = rad(r.options.fixed_theta3_deg);
  nlohmann::ordered_json jcases = nlohmann::ordered_json::array();
  for (size_t ci = 0; ci < r.cases.size(); ++ci) jcases.push_back(case_json(ci, r.cases[ci], r));
  s["cases"] = jcases;
  s["upright_phi_90"] = {{"theta3", {r.phi_90_lo, r.phi_90_hi}},
                         {"theta2", {r.phi_90_lo + kPi / 2, r.phi_90_hi + kPi / 2}},
                         {"crank_angles_with_phi_90", r.phi_90_found},
                         {"crank_angles", r.crank_steps}};
  s["seed_comparison"] = seed_comparison(jcases, s["upright_phi_90"]);
  s["units"] = summary_units();
  plot_range(r, boundaries_csv, out);
  for (size_t ci : {0, 1}) {
    const auto& span = jcases[ci]["theta3_span"];
    char line[200];
    std::snprintf(line, sizeof line, "%s: theta3 from %.1f to %.1f deg; theta3 = %g deg fixed %s the whole revolution",
                  r.cases[ci].name.c_str(), deg(span[0].get<double>()), deg(span[1].get<double>()),
                  r.options.fixed_theta3_deg,
                  jcases[ci]["fixed_theta3_check"]["feasible_whole_revolution"].get<bool>() ? "holds" : "fails");
    out.say(line);
  }
}

// Arcs [min, max] of theta3 (rad, min in [-pi, pi), max - min <= 2 pi) where
// the foot of the left (or right) leg is physical at crank angle theta4
// (rad), the loop-closure set scanned every `scan_step` rad.
std::vector<std::array<double, 2>> physical_foot_range(const Model& model, bool right_leg, double theta4,
                                                       double scan_step) {
  FootProbe probe(model, right_leg);
  std::vector<std::array<double, 2>> out;
  for (const FootArc& a : probe.range_at(theta4, scan_step)) out.push_back({a.min, a.max});
  return out;
}

BIODYN_REGISTER_STUDY(kFootRange, "foot_range",
                      "physical range of the foot angle theta3 against the crank angle, three seats, two ankle ranges "
                      "(seed 001 Figures 3.2, 3.9, 4.1)",
                      "bicycle_3dof",
                      "step=2: crank angle step in deg; scan=1: foot angle scan step in deg (boundaries are then "
                      "bisected); fixed_theta3=10: a fixed foot angle in deg checked over the revolution",
                      run, "step,scan,fixed_theta3");

}  // namespace biodyn::studies
