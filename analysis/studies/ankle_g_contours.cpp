// ankle_g_contours: where the ankle g-functions of bicycle_3dof vanish (seed
// 001, sections 3.4 and 4.3, Figure 3.3). The g-matrix G = M_r^-1 B_r maps
// the inputs to the independent accelerations; its entries G(theta3_l, u_al)
// ("g_3al", the left ankle torque on the left foot) and G(theta3_r, u_ar)
// ("g_3'ar") depend on the configuration only. Where one is zero, that ankle
// torque cannot move its own foot. As in the seed, both are tabulated on a
// grid of (theta3, theta4) with theta3_l = theta3 and theta3_r = theta3 + delta
// for delta = -50, -40, ..., 50 deg, upright and recumbent; sign changes
// between neighbouring grid points are refined by bisection to zero-contour
// points, and each point is classified as inside or outside the physical
// range (both feet with phi in [gamma1, gamma2], for the physiological and
// the seed-compatible ankle ranges).
//
// The seats and ankle ranges are applied to the model the user configured
// (--preset, then the seat and range presets, then --param, which wins).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/io.hpp"
#include "biodyn/analysis/cycling.hpp"
#include "biodyn/analysis/foot_range.hpp"
#include "biodyn/analysis/report.hpp"
#include "biodyn/analysis/study.hpp"
#include "biodyn/analysis/studies/ankle_g_contours.hpp"

namespace biodyn::studies {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2 * kPi;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
// Continuation between nearby configurations: the whole way first, halving
// the step at most 30 times.
const ContinuationOptions kWalk{.max_step = std::numeric_limits<double>::infinity(), .max_failures = 30};
// Bisection on a grid edge stops at this bracket (rad).
constexpr double kBracket = 1e-12;
// A sign change whose refined |g| stays above this fraction of the edge's
// end values, and above kZeroFloor, is a pole (g through infinity), not a
// zero. The floor (rad s^-2 per N m; g is of order 1 to 30) accepts zeros
// next to a fold, where g is small on both sides and its rounding noise
// near the singular configuration is about 1e-9.
constexpr double kPoleRatio = 1e-6;
constexpr double kZeroFloor = 1e-8;
// Samples toward a fold on a grid edge stop this close to it (rad).
constexpr double kFoldApproach = 1e-10;
// Foot angle scan step (deg) of the physical-range computation.
constexpr double kRangeScanDeg = 1;

// Crank angle step (deg) of the physical-range curves: the largest divisor
// of 180 deg (so that the right foot's range is the left foot's shifted by
// 180 deg) not above the grid step, and at most 5 deg apart for fine grids.
double range_step_deg(double grid_step_deg) {
  double best = 1;
  for (double d : {1, 2, 3, 4, 5, 6, 9, 10, 12, 15, 18, 20, 30, 36, 45})
    if (d <= std::max(grid_step_deg, 5.0) + 1e-9) best = d;
  return best;
}

// `a` (rad) expressed in [window, window + 2 pi).
double in_window(double a, double window) { return window + wrap_positive(a - window); }

/// g_3al and g_3'ar of bicycle_3dof at configurations reached by
/// continuation from the last one, with the loops closed.
class AnkleG {
 public:
  explicit AnkleG(const Model& model) : model_(model), data_(model) {
    const ModelInfo& info = model.info();
    const int ind[3] = {model.independent_position("theta3_l"), model.independent_position("theta3_r"),
                        model.independent_position("theta4")};
    for (int k = 0; k < 3; ++k) position_[k] = ind[k], q_[k] = info.independent_index[ind[k]];
    input_[0] = model.input_index("u_al");
    input_[1] = model.input_index("u_ar");
    phi_[0] = model.output_index("phi_l");
    phi_[1] = model.output_index("phi_r");
    ankle_[0] = point_index(info, "A_l", "ankle_g_contours");
    ankle_[1] = point_index(info, "A_r", "ankle_g_contours");
    hip_ = point_index(info, "H", "ankle_g_contours");
    l1_ = model.parameters()[model.parameter_index("l1")];
    l2_ = model.parameters()[model.parameter_index("l2")];
    points_.resize(2 * info.num_points);
    data_.qd.setZero();
    data_.u.setZero();
  }

  /// True when both legs' loops close at (theta3_l, theta3_r, theta4) (rad):
  /// each ankle-hip distance strictly between |l1 - l2| and l1 + l2, from the
  /// model's point kernel (Newton is singular at the fold, so it is not asked).
  bool closes(double theta3_l, double theta3_r, double theta4) {
    scratch_ = data_.q;
    scratch_[q_[0]] = theta3_l, scratch_[q_[1]] = theta3_r, scratch_[q_[2]] = theta4;
    model_.info().point_positions(model_.args(scratch_.data()), points_.data());
    for (int leg = 0; leg < 2; ++leg) {
      const double dist = std::hypot(points_[2 * ankle_[leg]] - points_[2 * hip_],
                                     points_[2 * ankle_[leg] + 1] - points_[2 * hip_ + 1]);
      if (!(dist > std::abs(l1_ - l2_) && dist < l1_ + l2_)) return false;
    }
    return true;
  }

  /// Closes the loops at the target by continuation from the current
  /// configuration (`continue_from`), else by assembly; then evaluates.
  /// Returns false when the loops cannot be closed there.
  bool at(const std::array<double, 3>& target, bool continue_from) {
    if (!(continue_from && move(target)) && !assemble_any_turn(target)) return false;
    forward_dynamics(model_, data_);
    compute_g_matrix(model_, data_);
    compute_outputs(model_, data_);
    return true;
  }

  /// g_3al (`which` 0) or g_3'ar (1), rad s^-2 per N m; phi_l or phi_r in [0, 2 pi).
  double g(int which) const { return data_.g_matrix(position_[which], input_[which]); }
  double phi(int which) const { return wrap_positive(data_.outputs[phi_[which]]); }
  Data& data() { return data_; }
  std::array<double, 3> independent() const { return {data_.q[q_[0]], data_.q[q_[1]], data_.q[q_[2]]}; }

 private:
  // Linear path in the independent coordinates (the whole way first), the
  // step halved when Newton fails; false (data_.q at the last closed
  // configuration) if stuck.
  bool move(const std::array<double, 3>& target) {
    double q_independent[3];
    for (int k = 0; k < 3; ++k) q_independent[position_[k]] = target[k];
    return continue_positions(model_, data_, q_independent, kWalk).closed;
  }

  // Assembly at the target, else at the same configuration with the foot
  // angles a turn away: assemble's continuation from the reference
  // configuration follows straight paths in the coordinates, and for some
  // reachable targets (feet pointing backward, theta3 near 200 deg) every
  // path it tries leaves the region where the loops close, while the path to
  // theta3 - 360 deg does not. The requested angles are restored after.
  bool assemble_any_turn(const std::array<double, 3>& target) {
    for (double turn_l : {0.0, -kTwoPi, kTwoPi})
      for (double turn_r : {0.0, -kTwoPi, kTwoPi}) {
        double q_independent[3];
        q_independent[position_[0]] = target[0] + turn_l;
        q_independent[position_[1]] = target[1] + turn_r;
        q_independent[position_[2]] = target[2];
        try {
          assemble(model_, data_, q_independent);
          data_.q[q_[0]] = target[0], data_.q[q_[1]] = target[1];
          solve_positions(model_, data_);
          return true;
        } catch (const Error&) {
        }
      }
    return false;
  }

  const Model& model_;
  Data data_;
  int position_[3], q_[3], input_[2], phi_[2], ankle_[2], hip_;
  double l1_, l2_;
  Eigen::VectorXd scratch_;
  std::vector<double> points_;
};

struct GridPoint {
  bool ok = false;
  Eigen::VectorXd q;
  double g[2] = {kNan, kNan}, phi[2] = {kNan, kNan};
};

struct EdgeSample {
  double s;  // position along the edge, 0 to 1
  Eigen::VectorXd q;
  double g[2];
};

bool inside(double phi, const double gamma[2]) { return phi >= gamma[0] && phi <= gamma[1]; }

// The middle of the widest gap of theta3 that the left foot's physical range
// (either ankle range) never reaches, in (-2 pi, 0], so that no range arc
// crosses the window's end and theta3 = 0 lies inside it.
double choose_window(const AnkleGSeat& seat) {
  std::vector<bool> covered(360, false);
  for (int r = 0; r < 2; ++r)
    for (const auto& arcs : seat.range[r])
      for (const auto& a : arcs)
        for (int b = 0; b < 360; ++b)
          if (wrap_positive(rad(b + 0.5) - a[0]) <= a[1] - a[0]) covered[b] = true;
  int best_start = -1, best_len = 0;
  for (int start = 0; start < 360; ++start) {
    if (covered[start] || !covered[(start + 359) % 360]) continue;
    int len = 0;
    while (len < 360 && !covered[(start + len) % 360]) ++len;
    if (len > best_len) best_len = len, best_start = start;
  }
  if (best_start < 0) return -kPi;
  const double w = std::fmod(std::round(best_start + 0.5 * best_len), 360.0);
  return rad(w > 0 ? w - 360 : w);
}

// Sorted values (deg) merged into intervals where neighbours are at most
// `gap` (deg) apart; the intervals in rad.
nlohmann::ordered_json merge_intervals(std::vector<double> values, double gap) {
  std::sort(values.begin(), values.end());
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (size_t i = 0; i < values.size();) {
    size_t j = i;
    while (j + 1 < values.size() && values[j + 1] - values[j] <= gap) ++j;
    out.push_back({rad(values[i]), rad(values[j])});
    i = j + 1;
  }
  return out;
}


const char* const kRangeNames[2] = {"physiological", "seed_compatible"};

// Both feet fixed at theta3 must stay in their physical range at every
// crank angle k * 2 pi / steps; else a one-line error saying where not.
void check_fixed_foot(const Model& model, double theta3, int steps) {
  const double gamma1 = model.parameters()[model.parameter_index("gamma1")];
  const double gamma2 = model.parameters()[model.parameter_index("gamma2")];
  for (int k = 0; k < steps; ++k) {
    const double theta4 = kTwoPi * k / steps;
    for (int leg = 0; leg < 2; ++leg) {
      const auto arcs = physical_foot_range(model, leg == 1, theta4, rad(kRangeScanDeg));
      bool ok = false;
      std::string range;
      for (const auto& a : arcs) {
        ok |= wrap_positive(theta3 - a[0]) <= a[1] - a[0];
        range += (range.empty() ? "" : " or ") + std::string("[") + format("%.2f", deg(a[0])) + ", " +
                 format("%.2f", deg(a[1])) + "]";
      }
      if (ok) continue;
      if (range.empty()) range = "no interval (the leg cannot reach)";
      const std::string changed = model.changed_parameters();
      throw Error("ankle_g_contours: theta3 = " + format("%g", deg(theta3)) + " deg is outside the physical range of the " +
                  (leg ? "right" : "left") + " foot at crank angle theta4 = " + format("%g", deg(theta4)) +
                  " deg: there theta3 must lie in " + range + " deg (phi in [" + format("%g", deg(gamma1)) + ", " +
                  format("%g", deg(gamma2)) + "] deg" + (changed.empty() ? "" : ", " + changed) + ")");
    }
  }
}

// --set theta3=DEG: g_3al and g_3'ar over a revolution with both feet fixed
// at theta3, on the model as the user configured it.
AnkleGProfile fixed_foot_profile(const Model& model, double theta3, int steps) {
  check_fixed_foot(model, theta3, steps);
  AnkleG probe(model);
  AnkleGProfile p;
  p.theta3 = theta3;
  p.changed_parameters = model.changed_parameters();
  p.lo[0] = p.lo[1] = 1e300, p.hi[0] = p.hi[1] = -1e300;
  for (int k = 0; k < steps; ++k) {
    const double theta4 = kTwoPi * k / steps;
    if (!probe.at({theta3, theta3, theta4}, k > 0))
      throw Error("ankle_g_contours: " + at_crank_angle(model, theta4, Error("the loops cannot close")));
    p.rows.push_back({theta4, probe.g(0), probe.g(1), probe.phi(0), probe.phi(1)});
    for (int w = 0; w < 2; ++w) p.lo[w] = std::min(p.lo[w], probe.g(w)), p.hi[w] = std::max(p.hi[w], probe.g(w));
  }
  return p;
}

// The two seats with the left foot's physical range for both ankle ranges,
// every range_step (deg).
std::vector<AnkleGSeat> make_seats(const Model& base, const std::vector<std::pair<std::string, double>>& parameters,
                                   double range_step, Progress* progress) {
  std::vector<AnkleGSeat> seats;
  for (const char* name : {"upright", "recumbent"}) {
    Model ranged[2] = {base.with_preset(name).with_preset(kRangeNames[0]),
                       base.with_preset(name).with_preset(kRangeNames[1])};
    if (!parameters.empty())
      for (Model& m : ranged) m = m.with_parameters(parameters);
    AnkleGSeat seat{name, ranged[0], {}, -kPi, {}, {}, {}, {}};
    for (int r = 0; r < 2; ++r) {
      seat.gamma[r][0] = ranged[r].parameters()[ranged[r].parameter_index("gamma1")];
      seat.gamma[r][1] = ranged[r].parameters()[ranged[r].parameter_index("gamma2")];
      for (int w = 0; w < 2; ++w) seat.g_min[r][w] = 1e300, seat.g_max[r][w] = -1e300;
      const int range_steps = static_cast<int>(std::lround(360 / range_step));
      for (int k = 0; k < range_steps; ++k) {
        const double theta4 = rad(k * range_step);
        if (progress)
          (*progress)(std::string("physical foot range, ") + name + " " + kRangeNames[r] + ", crank angle " +
                      format("%g", k * range_step) + " deg (" + std::to_string(k + 1) + "/" + std::to_string(range_steps) +
                      ")");
        try {
          seat.range[r].push_back(physical_foot_range(ranged[r], false, theta4, rad(kRangeScanDeg)));
        } catch (const Error& e) {
          throw Error("ankle_g_contours, " + std::string(name) + " " + kRangeNames[r] + ": " +
                      at_crank_angle(ranged[r], theta4, e));
        }
      }
    }
    seat.window = choose_window(seat);
    seats.push_back(std::move(seat));
  }
  return seats;
}

// The grid and its zeros for one seat and one delta: n x n points, theta4 =
// j * step, theta3_l = -180 deg + i * step (deg, as the tables show them).
class DeltaGrid {
 public:
  DeltaGrid(AnkleGSeat& seat, int seat_index, AnkleG& probe, int n, double step_deg, double delta_deg,
            AnkleGContoursResult& r)
      : seat_(seat), si_(seat_index), probe_(probe), n_(n), step_(step_deg), delta_deg_(delta_deg),
        delta_(rad(delta_deg)), r_(r), grid_(n, std::vector<GridPoint>(n)) {
    const ModelInfo& info = seat.model.info();
    q_theta3_l_ = info.independent_index[seat.model.independent_position("theta3_l")];
    q_theta4_ = info.independent_index[seat.model.independent_position("theta4")];
  }
  void fill_row(int j);
  void follow_edges();

 private:
  double theta3_of(double i) const { return rad(-180 + i * step_); }
  double theta4_of(double j) const { return rad(j * step_); }
  void record(int i, int j, GridPoint& p);
  void follow(int i, int j, int direction);
  void refine(const EdgeSample& lo, const EdgeSample& hi, int w, int direction,
              const std::function<std::array<double, 3>(double)>& point);

  AnkleGSeat& seat_;
  int si_;
  AnkleG& probe_;
  int n_;
  double step_, delta_deg_, delta_;
  AnkleGContoursResult& r_;
  std::vector<std::vector<GridPoint>> grid_;  // grid_[j][i]
  int q_theta3_l_, q_theta4_;
};

// Walks the row from a point where a loop is open, so that each run of
// closed points is followed by continuation from its first.
void DeltaGrid::fill_row(int j) {
  int start = 0;
  for (int i = 0; i < n_; ++i)
    if (!probe_.closes(theta3_of(i), theta3_of(i) + delta_, theta4_of(j))) {
      start = i;
      break;
    }
  bool previous = false;
  for (int s = 0; s < n_; ++s) {
    const int i = (start + s) % n_;
    const double t3 = theta3_of(start + s);  // unwrapped along the walk
    if (!probe_.closes(t3, t3 + delta_, theta4_of(j))) {
      previous = false;
      continue;
    }
    ++r_.configurations;
    if (!probe_.at({t3, t3 + delta_, theta4_of(j)}, previous)) {
      ++r_.unsolved;
      previous = false;
      continue;
    }
    previous = true;
    record(i, j, grid_[j][i]);
  }
}

// The closed point (i, j) at the probe's configuration: its values, the
// ranges it lies in, and its row of the grid table.
void DeltaGrid::record(int i, int j, GridPoint& p) {
  p.ok = true;
  p.q = probe_.data().q;
  for (int w = 0; w < 2; ++w) p.g[w] = probe_.g(w), p.phi[w] = probe_.phi(w);
  AnkleGGridPoint row{si_, delta_, 0, 0, theta4_of(j), {p.g[0], p.g[1]}, {p.phi[0], p.phi[1]}, {false, false}};
  for (int r = 0; r < 2; ++r) {
    row.physical[r] = inside(p.phi[0], seat_.gamma[r]) && inside(p.phi[1], seat_.gamma[r]);
    if (!row.physical[r]) continue;
    ++seat_.physical_points[r];
    for (int w = 0; w < 2; ++w)
      seat_.g_min[r][w] = std::min(seat_.g_min[r][w], p.g[w]), seat_.g_max[r][w] = std::max(seat_.g_max[r][w], p.g[w]);
  }
  const double window_deg = std::round(deg(seat_.window));
  double t3_deg = -180 + i * step_;  // in the seat's window
  if (t3_deg < window_deg) t3_deg += 360;
  if (t3_deg >= window_deg + 360) t3_deg -= 360;
  row.theta3_l = rad(t3_deg), row.theta3_r = rad(t3_deg + delta_deg_);
  r_.grid.push_back(row);
}

// Sign changes on the edges to the next point in theta3 and in theta4.
void DeltaGrid::follow_edges() {
  for (int j = 0; j < n_; ++j)
    for (int i = 0; i < n_; ++i)
      for (int direction = 0; direction < 2; ++direction) follow(i, j, direction);
}

// One edge. An edge with one end where a loop is open is followed from its
// closed end toward the fold: the zeros lie next to the stretched leg.
void DeltaGrid::follow(int i, int j, int direction) {
  const GridPoint& p0 = grid_[j][i];
  const GridPoint& p1 = direction == 0 ? grid_[j][(i + 1) % n_] : grid_[(j + 1) % n_][i];
  if (!p0.ok && !p1.ok) return;
  const bool reversed = !p0.ok;  // follow the edge from its closed end
  const GridPoint& a = reversed ? p1 : p0;
  const GridPoint& b = reversed ? p0 : p1;
  if (b.ok && !(a.g[0] * b.g[0] <= 0 || a.g[1] * b.g[1] <= 0)) return;
  // From a's configuration along the edge (unwrapped angles), s in [0, 1].
  const double sign = reversed ? -1 : 1;
  const double d3 = direction == 0 ? sign * rad(step_) : 0, d4 = direction == 1 ? sign * rad(step_) : 0;
  const double from3 = a.q[q_theta3_l_], from4 = a.q[q_theta4_];
  const std::function<std::array<double, 3>(double)> point = [&](double s) {
    const double t3 = from3 + s * d3;
    return std::array<double, 3>{t3, t3 + delta_, from4 + s * d4};
  };
  std::vector<EdgeSample> samples{{0, a.q, {a.g[0], a.g[1]}}};
  probe_.data().q = a.q;
  if (b.ok) {
    if (!probe_.at(point(1), true)) {
      ++r_.stuck_edges;
      return;
    }
    samples.push_back({1, probe_.data().q, {probe_.g(0), probe_.g(1)}});
  } else {
    // The fold on the edge, by bisection on the point kernel (a yes/no
    // test); then samples halving the distance to it.
    double closed = 0, open = 1;
    while ((open - closed) * rad(step_) > kBracket) {
      const double s = 0.5 * (closed + open);
      const auto at = point(s);
      (probe_.closes(at[0], at[1], at[2]) ? closed : open) = s;
    }
    for (double f = 0.5; f * closed * rad(step_) >= kFoldApproach; f *= 0.5) {
      if (!probe_.at(point(closed * (1 - f)), true)) break;
      samples.push_back({closed * (1 - f), probe_.data().q, {probe_.g(0), probe_.g(1)}});
    }
  }
  for (size_t k = 0; k + 1 < samples.size(); ++k)
    for (int w = 0; w < 2; ++w)
      if (samples[k].g[w] * samples[k + 1].g[w] < 0 || samples[k + 1].g[w] == 0)
        refine(samples[k], samples[k + 1], w, direction, point);
}

// The zero of g_w between two samples of an edge, by bisection to kBracket
// with the loops closed by continuation at every step; a pole (|g| large
// there) is discarded.
void DeltaGrid::refine(const EdgeSample& lo, const EdgeSample& hi, int w, int direction,
                       const std::function<std::array<double, 3>(double)>& point) {
  ++r_.refinements;
  probe_.data().q = lo.q;
  double s_lo = lo.s, s_hi = hi.s;
  bool stuck = false;
  while ((s_hi - s_lo) * rad(step_) > kBracket) {
    const double s = 0.5 * (s_lo + s_hi);
    if (!probe_.at(point(s), true)) {
      stuck = true;
      break;
    }
    const double g = probe_.g(w);
    if (g == 0) {
      s_lo = s_hi = s;
      break;
    }
    (g * lo.g[w] > 0 ? s_lo : s_hi) = s;
  }
  const double s = 0.5 * (s_lo + s_hi);
  if (stuck || !probe_.at(point(s), true)) {
    ++r_.stuck_edges;
    return;
  }
  const double g = probe_.g(w);
  if (std::abs(g) > std::max(kZeroFloor, kPoleRatio * std::max(std::abs(lo.g[w]), std::abs(hi.g[w])))) {
    ++r_.poles;
    return;
  }
  AnkleGZero z;
  z.seat = si_, z.which = w, z.delta = delta_, z.direction = direction;
  const auto at = point(s);
  z.theta3_l = in_window(at[0], seat_.window);
  z.theta3_r = z.theta3_l + delta_;
  z.theta4 = wrap_positive(at[2]);
  z.g = g;
  z.phi_l = probe_.phi(0), z.phi_r = probe_.phi(1);
  for (int r = 0; r < 2; ++r) z.physical[r] = inside(z.phi_l, seat_.gamma[r]) && inside(z.phi_r, seat_.gamma[r]);
  r_.zeros.push_back(z);
}

void write_grid_csv(const AnkleGContoursResult& r, const std::string& path) {
  CsvWriter table(path, {"seat [1]", "delta [rad]", "theta3_l [rad]", "theta3_r [rad]", "theta4 [rad]",
                         "g_3al [rad/(N m s^2)]", "g_3ar [rad/(N m s^2)]", "phi_l [rad]", "phi_r [rad]",
                         "physical_physiological [1]", "physical_seed_compatible [1]"});
  for (const AnkleGGridPoint& p : r.grid)
    table.row({static_cast<double>(p.seat), p.delta, p.theta3_l, p.theta3_r, p.theta4, p.g[0], p.g[1], p.phi[0],
               p.phi[1], static_cast<double>(p.physical[0]), static_cast<double>(p.physical[1])});
  table.close();
}

void write_zeros_csv(const AnkleGContoursResult& r, const std::string& path) {
  CsvWriter table(path, {"seat [1]", "function [1]", "delta [rad]", "theta3_l [rad]", "theta3_r [rad]", "theta4 [rad]",
                         "g [rad/(N m s^2)]", "direction [1]", "phi_l [rad]", "phi_r [rad]",
                         "physical_physiological [1]", "physical_seed_compatible [1]"});
  for (const AnkleGZero& z : r.zeros)
    table.row({static_cast<double>(z.seat), static_cast<double>(z.which), z.delta, z.theta3_l, z.theta3_r, z.theta4,
               z.g, static_cast<double>(z.direction), z.phi_l, z.phi_r, static_cast<double>(z.physical[0]),
               static_cast<double>(z.physical[1])});
  table.close();
}

// The physical range of each foot: the right foot's at theta4 is the left
// foot's at theta4 + 180 deg.
void write_range_csv(const AnkleGContoursResult& r, const std::string& path) {
  CsvWriter table(path, {"seat [1]", "range [1]", "foot [1]", "theta4 [rad]", "arc [1]", "theta3_min [rad]",
                         "theta3_max [rad]"});
  for (size_t si = 0; si < r.seats.size(); ++si)
    for (int range = 0; range < 2; ++range) {
      const auto& arcs = r.seats[si].range[range];
      const int m = static_cast<int>(arcs.size());
      for (int foot = 0; foot < 2; ++foot)
        for (int k = 0; k < m; ++k) {
          const auto& at = arcs[(k + foot * m / 2) % m];
          for (size_t a = 0; a < at.size(); ++a) {
            const double lo = in_window(at[a][0], r.seats[si].window);
            table.row({static_cast<double>(si), static_cast<double>(range), static_cast<double>(foot),
                       k * r.range_step, static_cast<double>(a), lo, lo + at[a][1] - at[a][0]});
          }
        }
    }
  table.close();
}

void report_profile(const AnkleGProfile& p, StudyOutput& out) {
  const std::string csv = out.path("profile.csv");
  CsvWriter table(csv, {"theta4 [rad]", "g_3al [rad/(N m s^2)]", "g_3ar [rad/(N m s^2)]", "phi_l [rad]", "phi_r [rad]"});
  for (const auto& row : p.rows) table.row({row[0], row[1], row[2], row[3], row[4]});
  table.close();
  out.summary["fixed_foot_profile"] = {{"theta3", p.theta3},
                                       {"changed_parameters", p.changed_parameters},
                                       {"g_3al_range", {p.lo[0], p.hi[0]}},
                                       {"g_3ar_range", {p.lo[1], p.hi[1]}}};
  std::ostringstream gp;
  gp << "set datafile separator ','\nset datafile columnheaders\nset grid\nset xrange [0:360]\nset xtics 60\n"
     << "set title 'bicycle_3dof: ankle g-functions with both feet fixed at theta3 = " << deg(p.theta3) << " deg'\n"
     << "set xlabel 'crank angle theta4 [deg]'\nset ylabel 'g [rad/s^2 per N m]'\nset key outside right\n"
     << "plot " << gnuplot_string(csv) << " using ($1*180/pi):2 with lines lw 2 title 'g_3al (left foot, u_al)', '' using "
     << "($1*180/pi):3 with lines lw 2 title \"g_3'ar (right foot, u_ar)\", 0 with lines lc rgb 'black' notitle\n";
  render_plot(out.path("profile.png"), gp.str(), 1100, 600);
}

// Per seat, ankle range and function: where the zeros are (rad).
nlohmann::ordered_json seats_json(const AnkleGContoursResult& r) {
  const char* seed_says[2] = {"avoid theta3, theta3' in about [5, 180] deg (Figure 3.3)",
                              "no zero contour inside the physical range; g_3al, g_3'ar > 0 there"};
  const double step_deg = 360.0 / std::lround(360.0 / r.options.step_deg);  // as the grid was made
  nlohmann::ordered_json jseats = nlohmann::ordered_json::array();
  for (size_t si = 0; si < r.seats.size(); ++si) {
    const AnkleGSeat& seat = r.seats[si];
    nlohmann::ordered_json js;
    js["seat"] = seat.name;
    js["changed_parameters"] = seat.model.changed_parameters();
    js["theta3_window"] = {rad(std::round(deg(seat.window))), rad(std::round(deg(seat.window)) + 360)};
    js["seed"] = seed_says[si];
    for (int range = 0; range < 2; ++range) {
      nlohmann::ordered_json jr;
      jr["gamma"] = {seat.gamma[range][0], seat.gamma[range][1]};
      jr["physical_grid_points"] = seat.physical_points[range];
      for (int w = 0; w < 2; ++w) {
        std::vector<double> own, crank;
        int total = 0;
        for (const AnkleGZero& z : r.zeros) {
          if (z.seat != static_cast<int>(si) || z.which != w) continue;
          ++total;
          if (!z.physical[range]) continue;
          own.push_back(deg(w == 0 ? z.theta3_l : z.theta3_r));
          crank.push_back(deg(z.theta4));
        }
        nlohmann::ordered_json jf;
        jf["zero_points"] = total;
        jf["zero_points_inside"] = own.size();
        if (!own.empty()) {  // absent when there are none (no null)
          jf["avoid_theta3_hull"] = {rad(*std::min_element(own.begin(), own.end())),
                                     rad(*std::max_element(own.begin(), own.end()))};
          jf["avoid_theta3_intervals"] = merge_intervals(own, 2 * step_deg);
          jf["at_theta4_intervals"] = merge_intervals(crank, 2 * step_deg);
        }
        if (seat.physical_points[range] > 0) jf["g_range_inside"] = {seat.g_min[range][w], seat.g_max[range][w]};
        jr[w == 0 ? "g_3al" : "g_3ar"] = jf;
      }
      js[kRangeNames[range]] = jr;
    }
    jseats.push_back(js);
  }
  return jseats;
}

nlohmann::ordered_json summary_units() {
  nlohmann::ordered_json u = {{"options.step", "rad"},         {"options.delta_step", "rad"},
                              {"options.theta3", "rad"},       {"grid_step", "rad"},
                              {"deltas", "rad"},               {"max_abs_g_at_zero_points", "rad/(N m s^2)"},
                              {"fixed_foot_profile.theta3", "rad"}, {"fixed_foot_profile.g_3al_range", "rad/(N m s^2)"},
                              {"fixed_foot_profile.g_3ar_range", "rad/(N m s^2)"}, {"seats.theta3_window", "rad"}};
  for (const char* range : kRangeNames) {
    u[std::string("seats.") + range + ".gamma"] = "rad";
    for (const char* f : {"g_3al", "g_3ar"}) {
      const std::string key = std::string("seats.") + range + "." + f + ".";
      for (const char* angle : {"avoid_theta3_hull", "avoid_theta3_intervals", "at_theta4_intervals"}) u[key + angle] = "rad";
      u[key + "g_range_inside"] = "rad/(N m s^2)";
    }
  }
  return u;
}

// Rows = seats, columns = functions; zero points coloured by delta (deg),
// the foot's physical range as dots (red physiological, blue seed-compatible).
void plot_zeros(const AnkleGContoursResult& r, const std::string& range_csv, const std::string& zeros_csv,
                StudyOutput& out) {
  std::ostringstream gp;
  gp << "set datafile separator ','\nset datafile columnheaders\nset grid\nd(x) = x * 180 / pi\n"
     << "set multiplot layout 2,2 title 'bicycle_3dof: zeros of the ankle g-functions (dots: delta = theta3_r - "
        "theta3_l, colour); physical range of the foot: red physiological, blue seed-compatible'\n"
     << "set xrange [0:360]\nset xtics 60\nset xlabel 'crank angle theta4 [deg]'\n"
     << "set cblabel 'delta [deg]'\nset cbrange [-50:50]\nset palette defined (-50 '#1b9e77', 0 '#303030', 50 "
        "'#d95f02')\nset key below font 'Sans,9'\n";
  for (size_t si = 0; si < r.seats.size(); ++si)
    for (int w = 0; w < 2; ++w) {
      const double lo = std::round(deg(r.seats[si].window));
      gp << "set yrange [" << lo << ":" << lo + 360 << "]\nset ytics 45\n"
         << "set ylabel '" << (w ? "theta3_r" : "theta3_l") << " [deg]'\n"
         << "set title '" << r.seats[si].name << ": " << (w ? "g_3''ar (right foot, u_ar)" : "g_3al (left foot, u_al)")
         << "'\n";
      const std::string zsel = "(($1 == " + std::to_string(si) + " && $2 == " + std::to_string(w) + ") ? d($6) : NaN)";
      const std::string rsel = "(($1 == " + std::to_string(si) + " && $3 == " + std::to_string(w);
      gp << "plot " << gnuplot_string(range_csv) << " using " << rsel
         << " && $2 == 0) ? d($4) : NaN):(d($6)) with points pt 7 ps 0.3 lc rgb "
         << "'#d05030' title 'physiological range', '' using " << rsel
         << " && $2 == 0) ? d($4) : NaN):(d($7)) with points pt 7 ps 0.3 lc rgb '#d05030' notitle, '' using " << rsel
         << " && $2 == 1) ? d($4) : NaN):(d($6)) with points pt 7 ps 0.3 lc rgb '#3070d0' title 'seed-compatible range', "
         << "'' using " << rsel << " && $2 == 1) ? d($4) : NaN):(d($7)) with points pt 7 ps 0.3 lc rgb '#3070d0' notitle, "
         << gnuplot_string(zeros_csv) << " using " << zsel << ":(d($" << (w ? 5 : 4)
         << "))" << ":(d($3)) with points pt 7 ps 0.35 lc palette title 'g = 0'\n";
    }
  gp << "unset multiplot\n";
  render_plot(out.path("zeros.png"), gp.str(), 1500, 1150);
}

void run(const StudyArgs& args, StudyOutput& out) {
  allow_options(args, "ankle_g_contours", {"step", "delta_step", "theta3"});
  AnkleGContoursOptions o;
  o.step_deg = option(args, "step", o.step_deg);
  o.delta_step_deg = option(args, "delta_step", o.delta_step_deg);
  if (args.options.count("theta3")) o.fixed_theta3 = rad(option(args, "theta3", 0));
  report_ankle_g_contours(
      compute_ankle_g_contours(configured_model("bicycle_3dof", args), args.parameters, o, &out.progress), out);
}

}  // namespace

AnkleGContoursResult compute_ankle_g_contours(const Model& base,
                                              const std::vector<std::pair<std::string, double>>& parameters,
                                              const AnkleGContoursOptions& options, Progress* progress) {
  if (!(options.step_deg >= 0.5 && options.step_deg <= 45))
    throw Error("ankle_g_contours: step must be a grid step in [0.5, 45] deg, got " + format("%g", options.step_deg));
  const int n = static_cast<int>(std::lround(360.0 / options.step_deg));
  const double step = 360.0 / n;  // deg, so that the grid closes on itself
  const int half = static_cast<int>(std::lround(50.0 / options.delta_step_deg));
  if (!(options.delta_step_deg > 0) || std::abs(half * options.delta_step_deg - 50.0) > 1e-9)
    throw Error("ankle_g_contours: delta_step must divide 50 deg (the seed's deltas are -50 to 50 in 10), got " +
                format("%g", options.delta_step_deg));
  AnkleGContoursResult r;
  r.options = options;
  r.step = rad(step);
  if (options.fixed_theta3) r.profile = fixed_foot_profile(base, *options.fixed_theta3, n);
  const double range_step = range_step_deg(step);
  r.range_step = rad(range_step);
  r.seats = make_seats(base, parameters, range_step, progress);
  std::vector<double> delta_degs;  // kept in degrees so the grid is the seed's whole numbers
  for (int k = -half; k <= half; ++k) delta_degs.push_back(k * options.delta_step_deg);
  for (double d : delta_degs) r.deltas.push_back(rad(d));
  for (size_t si = 0; si < r.seats.size(); ++si) {
    AnkleG probe(r.seats[si].model);
    for (size_t di = 0; di < delta_degs.size(); ++di) {
      DeltaGrid grid(r.seats[si], static_cast<int>(si), probe, n, step, delta_degs[di], r);
      for (int j = 0; j < n; ++j) {
        if (progress)
          (*progress)("grid of seat " + r.seats[si].name + " (" + std::to_string(si + 1) + "/" +
                      std::to_string(r.seats.size()) + "), delta = " + format("%g", delta_degs[di]) + " deg (" +
                      std::to_string(di + 1) + "/" + std::to_string(delta_degs.size()) + "), theta4 row " +
                      std::to_string(j + 1) + "/" + std::to_string(n) + ", " + std::to_string(r.zeros.size()) +
                      " zero points so far");
        grid.fill_row(j);
      }
      grid.follow_edges();
    }
  }
  return r;
}

void report_ankle_g_contours(const AnkleGContoursResult& r, StudyOutput& out) {
  if (r.profile) report_profile(*r.profile, out);
  write_grid_csv(r, out.path("grid.csv"));
  const std::string zeros_csv = out.path("zeros.csv");
  write_zeros_csv(r, zeros_csv);
  const std::string range_csv = out.path("range.csv");
  write_range_csv(r, range_csv);
  auto& s = out.summary;
  s["model"] = "bicycle_3dof";
  s["options"] = {{"step", rad(r.options.step_deg)}, {"delta_step", rad(r.options.delta_step_deg)}};
  if (r.options.fixed_theta3) s["options"]["theta3"] = *r.options.fixed_theta3;
  s["grid_step"] = r.step;
  s["deltas"] = r.deltas;
  s["configurations"] = r.configurations;
  s["configurations_unsolved"] = r.unsolved;
  s["refined_sign_changes"] = r.refinements;
  s["poles_discarded"] = r.poles;
  s["edges_not_followed"] = r.stuck_edges;
  s["zero_points"] = r.zeros.size();
  double worst = 0;
  for (const AnkleGZero& z : r.zeros) worst = std::max(worst, std::abs(z.g));
  s["max_abs_g_at_zero_points"] = worst;
  s["functions"] = {{"0", "g_3al = G(theta3_l, u_al), plotted over theta3_l"},
                    {"1", "g_3'ar = G(theta3_r, u_ar), plotted over theta3_r"}};
  const nlohmann::ordered_json jseats = seats_json(r);
  s["seats"] = jseats;
  s["units"] = summary_units();
  plot_zeros(r, range_csv, zeros_csv, out);
  out.say(std::to_string(r.configurations) + " configurations on a " + format("%g", deg(r.step)) + " deg grid, " +
          std::to_string(r.zeros.size()) + " zero points of g_3al and g_3'ar (|g| <= " + format("%.1e", worst) + ")");
  for (size_t si = 0; si < r.seats.size(); ++si) {
    std::string line = r.seats[si].name + ":";
    for (int range = 0; range < 2; ++range) {
      int inside_points = 0;
      for (const char* f : {"g_3al", "g_3ar"}) inside_points += jseats[si][kRangeNames[range]][f]["zero_points_inside"].get<int>();
      line += std::string(range ? ";" : "") + " " + std::to_string(inside_points) + " zero points inside the " +
              kRangeNames[range] + " range";
    }
    out.say(line);
  }
}

BIODYN_REGISTER_STUDY(kAnkleGContours, "ankle_g_contours",
                      "zero contours of the ankle g-functions g_3al, g_3'ar over (theta3, theta4), upright and "
                      "recumbent, with the physical range of the foot (seed 001 sections 3.4, 4.3)",
                      "bicycle_3dof",
                      "step=10: grid step of theta3 and theta4 in deg; delta_step=10: step of theta3_r - theta3_l "
                      "in deg (-50 to 50); theta3=DEG: also g over a revolution with both feet fixed at theta3 (must "
                      "lie in the physical range of the configured model)",
                      run, "step,delta_step,theta3");

}  // namespace biodyn::studies
