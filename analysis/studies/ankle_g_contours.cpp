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
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/io.hpp"
#include "biodyn/analysis/cycling.hpp"
#include "biodyn/analysis/foot_range.hpp"
#include "biodyn/analysis/study.hpp"

namespace biodyn::studies {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2 * kPi;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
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

double wrap_2pi(double a) {
  a = std::fmod(a, kTwoPi);
  return a < 0 ? a + kTwoPi : a;
}
// `a` (rad) expressed in [window, window + 2 pi).
double in_window(double a, double window) { return window + wrap_2pi(a - window); }

int point_index(const ModelInfo& info, const char* name) {
  for (int i = 0; i < info.num_points; ++i)
    if (std::string_view(info.points[i].name) == name) return i;
  throw Error(std::string(info.name) + ": no point '" + name + "' (ankle_g_contours needs bicycle_3dof's points)");
}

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
    ankle_[0] = point_index(info, "A_l");
    ankle_[1] = point_index(info, "A_r");
    hip_ = point_index(info, "H");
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
  double phi(int which) const { return wrap_2pi(data_.outputs[phi_[which]]); }
  Data& data() { return data_; }
  std::array<double, 3> independent() const { return {data_.q[q_[0]], data_.q[q_[1]], data_.q[q_[2]]}; }

 private:
  // Linear path in the independent coordinates, the step halved when
  // Newton fails; false (data_.q at the last closed configuration) if stuck.
  bool move(const std::array<double, 3>& target) {
    const std::array<double, 3> start = independent();
    good_ = data_.q;
    double done = 0, step = 1;
    for (int failures = 0; done < 1;) {
      const double next = std::min(1.0, done + step);
      for (int k = 0; k < 3; ++k) data_.q[q_[k]] = start[k] + next * (target[k] - start[k]);
      try {
        solve_positions(model_, data_);
        done = next;
        good_ = data_.q;
        step = std::min(1.0, 2 * step);
      } catch (const Error&) {
        data_.q = good_;
        step *= 0.5;
        if (++failures > 30) return false;
      }
    }
    return true;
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
  Eigen::VectorXd scratch_, good_;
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

struct ZeroPoint {
  int seat, which;
  double delta;  // deg
  double theta3_l, theta3_r, theta4, g, phi_l, phi_r;  // rad; g in rad s^-2 per N m
  int direction;     // 0: found along theta3, 1: along theta4
  bool physical[2];  // inside the physiological / seed-compatible range
};

struct Seat {
  std::string name;
  Model model;             // physiological ankle range (the g-functions do not depend on it)
  double gamma[2][2];      // [range][gamma1, gamma2], rad
  double window = -kPi;    // theta3 shown in [window, window + 2 pi)
  // physical_foot_range of the left foot per range_step_deg, per range.
  std::vector<std::vector<std::array<double, 2>>> range[2];
};

bool inside(double phi, const double gamma[2]) { return phi >= gamma[0] && phi <= gamma[1]; }

// The middle of the widest gap of theta3 that the left foot's physical range
// (either ankle range) never reaches, in (-2 pi, 0], so that no range arc
// crosses the window's end and theta3 = 0 lies inside it.
double choose_window(const Seat& seat) {
  std::vector<bool> covered(360, false);
  for (int r = 0; r < 2; ++r)
    for (const auto& arcs : seat.range[r])
      for (const auto& a : arcs)
        for (int b = 0; b < 360; ++b)
          if (wrap_2pi(rad(b + 0.5) - a[0]) <= a[1] - a[0]) covered[b] = true;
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
// `gap` apart.
nlohmann::ordered_json merge_intervals(std::vector<double> values, double gap) {
  std::sort(values.begin(), values.end());
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (size_t i = 0; i < values.size();) {
    size_t j = i;
    while (j + 1 < values.size() && values[j + 1] - values[j] <= gap) ++j;
    out.push_back({values[i], values[j]});
    i = j + 1;
  }
  return out;
}

std::string fmt(double v, const char* format = "%.1f") {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// --set theta3=DEG: g_3al and g_3'ar over a revolution with both feet fixed
// at theta3, on the model as the user configured it. Both feet must stay in
// their physical range at every crank angle.
void fixed_foot_profile(const Model& model, double theta3, int steps, StudyOutput& out) {
  const double gamma1 = model.parameters()[model.parameter_index("gamma1")];
  const double gamma2 = model.parameters()[model.parameter_index("gamma2")];
  for (int k = 0; k < steps; ++k) {
    const double theta4 = kTwoPi * k / steps;
    for (int leg = 0; leg < 2; ++leg) {
      const auto arcs = physical_foot_range(model, leg == 1, theta4, rad(kRangeScanDeg));
      bool ok = false;
      std::string range;
      for (const auto& a : arcs) {
        ok |= wrap_2pi(theta3 - a[0]) <= a[1] - a[0];
        range += (range.empty() ? "" : " or ") + std::string("[") + fmt(deg(a[0]), "%.2f") + ", " +
                 fmt(deg(a[1]), "%.2f") + "]";
      }
      if (ok) continue;
      if (range.empty()) range = "no interval (the leg cannot reach)";
      const std::string changed = model.changed_parameters();
      throw Error("ankle_g_contours: theta3 = " + fmt(deg(theta3), "%g") + " deg is outside the physical range of the " +
                  (leg ? "right" : "left") + " foot at crank angle theta4 = " + fmt(deg(theta4), "%g") +
                  " deg: there theta3 must lie in " + range + " deg (phi in [" + fmt(deg(gamma1), "%g") + ", " +
                  fmt(deg(gamma2), "%g") + "] deg" + (changed.empty() ? "" : ", " + changed) + ")");
    }
  }
  AnkleG probe(model);
  const std::string csv = out.path("profile.csv");
  CsvWriter table(csv, {"theta4_deg", "g_3al", "g_3ar", "phi_l_deg", "phi_r_deg"});
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (int k = 0; k < steps; ++k) {
    const double theta4 = kTwoPi * k / steps;
    if (!probe.at({theta3, theta3, theta4}, k > 0))
      throw Error("ankle_g_contours: " + at_crank_angle(model, theta4, Error("the loops cannot close")));
    table.row({deg(theta4), probe.g(0), probe.g(1), deg(probe.phi(0)), deg(probe.phi(1))});
    for (int w = 0; w < 2; ++w) lo[w] = std::min(lo[w], probe.g(w)), hi[w] = std::max(hi[w], probe.g(w));
  }
  table.close();
  out.summary["fixed_foot_profile"] = {{"theta3_deg", deg(theta3)},
                                       {"changed_parameters", model.changed_parameters()},
                                       {"g_3al_range", {lo[0], hi[0]}},
                                       {"g_3ar_range", {lo[1], hi[1]}}};
  std::ostringstream gp;
  gp << "set datafile separator ','\nset datafile columnheaders\nset grid\nset xrange [0:360]\nset xtics 60\n"
     << "set title 'bicycle_3dof: ankle g-functions with both feet fixed at theta3 = " << deg(theta3) << " deg'\n"
     << "set xlabel 'crank angle theta4 [deg]'\nset ylabel 'g [rad/s^2 per N m]'\n"
     << "plot " << gnuplot_string(csv) << " using 1:2 with lines lw 2 title 'g_3al (left foot, u_al)', '' using 1:3 with lines lw 2 "
     << "title \"g_3'ar (right foot, u_ar)\", 0 with lines lc rgb 'black' notitle\n";
  render_plot(out.path("profile.png"), gp.str(), 1000, 600);
}

void run(const StudyArgs& args, StudyOutput& out) {
  allow_options(args, "ankle_g_contours", {"step", "delta_step", "theta3"});
  const double step_request = option(args, "step", 10.0);
  const double delta_step = option(args, "delta_step", 10.0);
  if (!(step_request >= 0.5 && step_request <= 45))
    throw Error("ankle_g_contours: step must be a grid step in [0.5, 45] deg, got " + fmt(step_request, "%g"));
  const int n = static_cast<int>(std::lround(360.0 / step_request));
  const double step = 360.0 / n;  // deg, so that the grid closes on itself
  const int half = static_cast<int>(std::lround(50.0 / delta_step));
  if (!(delta_step > 0) || std::abs(half * delta_step - 50.0) > 1e-9)
    throw Error("ankle_g_contours: delta_step must divide 50 deg (the seed's deltas are -50 to 50 in 10), got " +
                fmt(delta_step, "%g"));
  const Model base = configured_model("bicycle_3dof", args);
  if (args.options.count("theta3")) fixed_foot_profile(base, rad(option(args, "theta3", 0)), n, out);

  const char* range_names[2] = {"physiological", "seed_compatible"};
  const double range_step = range_step_deg(step);
  std::vector<Seat> seats;
  for (const char* name : {"upright", "recumbent"}) {
    Model ranged[2] = {base.with_preset(name).with_preset(range_names[0]),
                       base.with_preset(name).with_preset(range_names[1])};
    if (!args.parameters.empty())
      for (Model& m : ranged) m = m.with_parameters(args.parameters);
    Seat seat{name, ranged[0], {}, -kPi, {}};
    for (int r = 0; r < 2; ++r) {
      seat.gamma[r][0] = ranged[r].parameters()[ranged[r].parameter_index("gamma1")];
      seat.gamma[r][1] = ranged[r].parameters()[ranged[r].parameter_index("gamma2")];
      const int range_steps = static_cast<int>(std::lround(360 / range_step));
      for (int k = 0; k < range_steps; ++k) {
        const double theta4 = rad(k * range_step);
        try {
          seat.range[r].push_back(physical_foot_range(ranged[r], false, theta4, rad(kRangeScanDeg)));
        } catch (const Error& e) {
          throw Error("ankle_g_contours, " + std::string(name) + " " + range_names[r] + ": " +
                      at_crank_angle(ranged[r], theta4, e));
        }
      }
    }
    seat.window = choose_window(seat);
    seats.push_back(std::move(seat));
  }

  std::vector<double> delta_degs;  // kept in degrees so the tables show whole numbers
  for (int k = -half; k <= half; ++k) delta_degs.push_back(k * delta_step);

  const std::string grid_csv = out.path("grid.csv");
  CsvWriter grid_table(grid_csv, {"seat", "delta_deg", "theta3_l_deg", "theta3_r_deg", "theta4_deg", "g_3al", "g_3ar",
                                  "phi_l_deg", "phi_r_deg", "physical_physiological", "physical_seed_compatible"});
  std::vector<ZeroPoint> zeros;
  int poles = 0, stuck_edges = 0, unsolved = 0, configurations = 0, refinements = 0;
  // Per seat, range, function: g over the physical grid points.
  double g_min[2][2][2], g_max[2][2][2];
  int physical_points[2][2] = {};
  std::fill(&g_min[0][0][0], &g_min[0][0][0] + 8, 1e300);
  std::fill(&g_max[0][0][0], &g_max[0][0][0] + 8, -1e300);

  for (size_t si = 0; si < seats.size(); ++si) {
    const Seat& seat = seats[si];
    AnkleG probe(seat.model);
    const ModelInfo& info = seat.model.info();
    const int q_theta3_l = info.independent_index[seat.model.independent_position("theta3_l")];
    const int q_theta4 = info.independent_index[seat.model.independent_position("theta4")];
    const double window_deg = std::round(deg(seat.window));
    for (double delta_deg : delta_degs) {
      const double delta = rad(delta_deg);
      // grid[j][i]: theta4 = j * step, theta3_l = -180 deg + i * step.
      std::vector<std::vector<GridPoint>> grid(n, std::vector<GridPoint>(n));
      auto theta3_of = [&](double i) { return rad(-180 + i * step); };
      auto theta4_of = [&](double j) { return rad(j * step); };
      for (int j = 0; j < n; ++j) {
        // Walk the row from a point where a loop is open, so that each run
        // of closed points is followed by continuation from its first.
        int start = 0;
        for (int i = 0; i < n; ++i)
          if (!probe.closes(theta3_of(i), theta3_of(i) + delta, theta4_of(j))) {
            start = i;
            break;
          }
        bool previous = false;
        for (int s = 0; s < n; ++s) {
          const int i = (start + s) % n;
          const double t3 = theta3_of(start + s);  // unwrapped along the walk
          GridPoint& p = grid[j][i];
          if (!probe.closes(t3, t3 + delta, theta4_of(j))) {
            previous = false;
            continue;
          }
          ++configurations;
          if (!probe.at({t3, t3 + delta, theta4_of(j)}, previous)) {
            ++unsolved;
            previous = false;
            continue;
          }
          previous = true;
          p.ok = true;
          p.q = probe.data().q;
          for (int w = 0; w < 2; ++w) p.g[w] = probe.g(w), p.phi[w] = probe.phi(w);
          bool physical[2];
          for (int r = 0; r < 2; ++r) {
            physical[r] = inside(p.phi[0], seat.gamma[r]) && inside(p.phi[1], seat.gamma[r]);
            if (!physical[r]) continue;
            ++physical_points[si][r];
            for (int w = 0; w < 2; ++w)
              g_min[si][r][w] = std::min(g_min[si][r][w], p.g[w]), g_max[si][r][w] = std::max(g_max[si][r][w], p.g[w]);
          }
          double t3_deg = -180 + i * step;  // in the seat's window
          if (t3_deg < window_deg) t3_deg += 360;
          if (t3_deg >= window_deg + 360) t3_deg -= 360;
          grid_table.row({static_cast<double>(si), delta_deg, t3_deg, t3_deg + delta_deg, j * step, p.g[0], p.g[1],
                          deg(p.phi[0]), deg(p.phi[1]),
                          static_cast<double>(physical[0]), static_cast<double>(physical[1])});
        }
      }

      // Sign changes on the edges to the next point in theta3 and in theta4.
      // An edge with one end where a loop is open is followed from its
      // closed end toward the fold: the zeros lie next to the stretched leg.
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
          for (int direction = 0; direction < 2; ++direction) {
            const GridPoint& p0 = grid[j][i];
            const GridPoint& p1 = direction == 0 ? grid[j][(i + 1) % n] : grid[(j + 1) % n][i];
            if (!p0.ok && !p1.ok) continue;
            const bool reversed = !p0.ok;  // follow the edge from its closed end
            const GridPoint& a = reversed ? p1 : p0;
            const GridPoint& b = reversed ? p0 : p1;
            if (b.ok && !(a.g[0] * b.g[0] <= 0 || a.g[1] * b.g[1] <= 0)) continue;
            // From a's configuration along the edge (unwrapped angles), s in [0, 1].
            const double sign = reversed ? -1 : 1;
            const double d3 = direction == 0 ? sign * rad(step) : 0, d4 = direction == 1 ? sign * rad(step) : 0;
            const double from3 = a.q[q_theta3_l], from4 = a.q[q_theta4];
            auto point = [&](double s) {
              const double t3 = from3 + s * d3;
              return std::array<double, 3>{t3, t3 + delta, from4 + s * d4};
            };
            std::vector<EdgeSample> samples{{0, a.q, {a.g[0], a.g[1]}}};
            probe.data().q = a.q;
            if (b.ok) {
              if (!probe.at(point(1), true)) {
                ++stuck_edges;
                continue;
              }
              samples.push_back({1, probe.data().q, {probe.g(0), probe.g(1)}});
            } else {
              // The fold on the edge, by bisection on the point kernel; then
              // samples halving the distance to it.
              double closed = 0, open = 1;
              while ((open - closed) * rad(step) > kBracket) {
                const double s = 0.5 * (closed + open);
                const auto at = point(s);
                (probe.closes(at[0], at[1], at[2]) ? closed : open) = s;
              }
              for (double f = 0.5; f * closed * rad(step) >= kFoldApproach; f *= 0.5) {
                if (!probe.at(point(closed * (1 - f)), true)) break;
                samples.push_back({closed * (1 - f), probe.data().q, {probe.g(0), probe.g(1)}});
              }
            }
            for (size_t k = 0; k + 1 < samples.size(); ++k)
              for (int w = 0; w < 2; ++w) {
                const EdgeSample& lo = samples[k];
                const EdgeSample& hi = samples[k + 1];
                if (!(lo.g[w] * hi.g[w] < 0 || hi.g[w] == 0)) continue;
                ++refinements;
                probe.data().q = lo.q;
                double s_lo = lo.s, s_hi = hi.s;
                bool stuck = false;
                while ((s_hi - s_lo) * rad(step) > kBracket) {
                  const double s = 0.5 * (s_lo + s_hi);
                  if (!probe.at(point(s), true)) {
                    stuck = true;
                    break;
                  }
                  const double g = probe.g(w);
                  if (g == 0) {
                    s_lo = s_hi = s;
                    break;
                  }
                  (g * lo.g[w] > 0 ? s_lo : s_hi) = s;
                }
                const double s = 0.5 * (s_lo + s_hi);
                if (stuck || !probe.at(point(s), true)) {
                  ++stuck_edges;
                  continue;
                }
                const double g = probe.g(w);
                if (std::abs(g) > std::max(kZeroFloor, kPoleRatio * std::max(std::abs(lo.g[w]), std::abs(hi.g[w])))) {
                  ++poles;
                  continue;
                }
                ZeroPoint z;
                z.seat = static_cast<int>(si), z.which = w, z.delta = delta_deg, z.direction = direction;
                const auto at = point(s);
                z.theta3_l = in_window(at[0], seat.window);
                z.theta3_r = z.theta3_l + delta;
                z.theta4 = wrap_2pi(at[2]);
                z.g = g;
                z.phi_l = probe.phi(0), z.phi_r = probe.phi(1);
                for (int r = 0; r < 2; ++r)
                  z.physical[r] = inside(z.phi_l, seat.gamma[r]) && inside(z.phi_r, seat.gamma[r]);
                zeros.push_back(z);
              }
          }
    }
  }
  grid_table.close();

  const std::string zeros_csv = out.path("zeros.csv");
  {
    CsvWriter table(zeros_csv, {"seat", "function", "delta_deg", "theta3_l_deg", "theta3_r_deg", "theta4_deg", "g",
                                "direction", "phi_l_deg", "phi_r_deg", "physical_physiological",
                                "physical_seed_compatible"});
    for (const ZeroPoint& z : zeros)
      table.row({static_cast<double>(z.seat), static_cast<double>(z.which), z.delta, deg(z.theta3_l),
                 deg(z.theta3_r), deg(z.theta4), z.g, static_cast<double>(z.direction), deg(z.phi_l), deg(z.phi_r),
                 static_cast<double>(z.physical[0]), static_cast<double>(z.physical[1])});
    table.close();
  }
  // The physical range of each foot: the right foot's at theta4 is the left
  // foot's at theta4 + 180 deg.
  const std::string range_csv = out.path("range.csv");
  {
    CsvWriter table(range_csv, {"seat", "range", "foot", "theta4_deg", "arc", "theta3_min_deg", "theta3_max_deg"});
    for (size_t si = 0; si < seats.size(); ++si)
      for (int r = 0; r < 2; ++r) {
        const auto& arcs = seats[si].range[r];
        const int m = static_cast<int>(arcs.size());
        for (int foot = 0; foot < 2; ++foot)
          for (int k = 0; k < m; ++k) {
            const auto& at = arcs[(k + foot * m / 2) % m];
            for (size_t a = 0; a < at.size(); ++a) {
              const double lo = in_window(at[a][0], seats[si].window);
              table.row({static_cast<double>(si), static_cast<double>(r), static_cast<double>(foot),
                         k * range_step, static_cast<double>(a), deg(lo), deg(lo + at[a][1] - at[a][0])});
            }
          }
      }
    table.close();
  }

  // Summary: per seat, ankle range and function, where the zeros are.
  auto& s = out.summary;
  s["model"] = "bicycle_3dof";
  s["grid_step_deg"] = step;
  s["deltas_deg"] = [&] {
    nlohmann::ordered_json d = nlohmann::ordered_json::array();
    for (double x : delta_degs) d.push_back(x);
    return d;
  }();
  s["configurations"] = configurations;
  s["configurations_unsolved"] = unsolved;
  s["refined_sign_changes"] = refinements;
  s["poles_discarded"] = poles;
  s["edges_not_followed"] = stuck_edges;
  s["zero_points"] = zeros.size();
  double worst = 0;
  for (const ZeroPoint& z : zeros) worst = std::max(worst, std::abs(z.g));
  s["max_abs_g_at_zero_points"] = worst;
  s["functions"] = {{"0", "g_3al = G(theta3_l, u_al), plotted over theta3_l"},
                    {"1", "g_3'ar = G(theta3_r, u_ar), plotted over theta3_r"}};
  const char* seed_says[2] = {"avoid theta3, theta3' in about [5, 180] deg (Figure 3.3)",
                              "no zero contour inside the physical range; g_3al, g_3'ar > 0 there"};
  nlohmann::ordered_json jseats = nlohmann::ordered_json::array();
  for (size_t si = 0; si < seats.size(); ++si) {
    nlohmann::ordered_json js;
    js["seat"] = seats[si].name;
    js["changed_parameters"] = seats[si].model.changed_parameters();
    js["theta3_window_deg"] = {std::round(deg(seats[si].window)), std::round(deg(seats[si].window)) + 360};
    js["seed"] = seed_says[si];
    for (int r = 0; r < 2; ++r) {
      nlohmann::ordered_json jr;
      jr["gamma_deg"] = {deg(seats[si].gamma[r][0]), deg(seats[si].gamma[r][1])};
      jr["physical_grid_points"] = physical_points[si][r];
      for (int w = 0; w < 2; ++w) {
        std::vector<double> own, crank;
        int total = 0;
        for (const ZeroPoint& z : zeros) {
          if (z.seat != static_cast<int>(si) || z.which != w) continue;
          ++total;
          if (!z.physical[r]) continue;
          own.push_back(deg(w == 0 ? z.theta3_l : z.theta3_r));
          crank.push_back(deg(z.theta4));
        }
        nlohmann::ordered_json jf;
        jf["zero_points"] = total;
        jf["zero_points_inside"] = own.size();
        if (!own.empty()) {
          jf["avoid_theta3_hull_deg"] = {*std::min_element(own.begin(), own.end()),
                                         *std::max_element(own.begin(), own.end())};
          jf["avoid_theta3_intervals_deg"] = merge_intervals(own, 2 * step);
          jf["at_theta4_intervals_deg"] = merge_intervals(crank, 2 * step);
        } else {
          jf["avoid_theta3_hull_deg"] = nullptr;
        }
        if (physical_points[si][r] > 0) jf["g_range_inside"] = {g_min[si][r][w], g_max[si][r][w]};
        jr[w == 0 ? "g_3al" : "g_3ar"] = jf;
      }
      js[range_names[r]] = jr;
    }
    jseats.push_back(js);
  }
  s["seats"] = jseats;

  // Plot: rows = seats, columns = functions; zero points coloured by delta,
  // the foot's physical range as dots (red physiological, blue seed-compatible).
  std::ostringstream gp;
  gp << "set datafile separator ','\nset datafile columnheaders\nset grid\n"
     << "set multiplot layout 2,2 title 'bicycle_3dof: zeros of the ankle g-functions (dots: delta = theta3_r - "
        "theta3_l, colour); physical range of the foot: red physiological, blue seed-compatible'\n"
     << "set xrange [0:360]\nset xtics 60\nset xlabel 'crank angle theta4 [deg]'\n"
     << "set cblabel 'delta [deg]'\nset cbrange [-50:50]\nset palette defined (-50 '#1b9e77', 0 '#303030', 50 "
        "'#d95f02')\nset key bottom left font 'Sans,9'\n";
  for (size_t si = 0; si < seats.size(); ++si)
    for (int w = 0; w < 2; ++w) {
      const double lo = std::round(deg(seats[si].window));
      gp << "set yrange [" << lo << ":" << lo + 360 << "]\nset ytics 45\n"
         << "set ylabel '" << (w ? "theta3_r" : "theta3_l") << " [deg]'\n"
         << "set title '" << seats[si].name << ": " << (w ? "g_3''ar (right foot, u_ar)" : "g_3al (left foot, u_al)")
         << "'\n";
      const std::string zsel = "(($1 == " + std::to_string(si) + " && $2 == " + std::to_string(w) + ") ? $6 : NaN)";
      const std::string rsel = "(($1 == " + std::to_string(si) + " && $3 == " + std::to_string(w);
      gp << "plot " << gnuplot_string(range_csv) << " using " << rsel << " && $2 == 0) ? $4 : NaN):6 with points pt 7 ps 0.3 lc rgb "
         << "'#d05030' title 'physiological range', '' using " << rsel
         << " && $2 == 0) ? $4 : NaN):7 with points pt 7 ps 0.3 lc rgb '#d05030' notitle, '' using " << rsel
         << " && $2 == 1) ? $4 : NaN):6 with points pt 7 ps 0.3 lc rgb '#3070d0' title 'seed-compatible range', "
         << "'' using " << rsel << " && $2 == 1) ? $4 : NaN):7 with points pt 7 ps 0.3 lc rgb '#3070d0' notitle, "
         << gnuplot_string(zeros_csv) << " using " << zsel << ":" << (w ? 5 : 4) << ":3 with points pt 7 ps 0.35 lc palette "
         << "title 'g = 0'\n";
    }
  gp << "unset multiplot\n";
  render_plot(out.path("zeros.png"), gp.str(), 1500, 1100);
}

}  // namespace

BIODYN_REGISTER_STUDY(kAnkleGContours, "ankle_g_contours",
                      "zero contours of the ankle g-functions g_3al, g_3'ar over (theta3, theta4), upright and "
                      "recumbent, with the physical range of the foot (seed 001 sections 3.4, 4.3)",
                      "bicycle_3dof",
                      "step=10: grid step of theta3 and theta4 in deg; delta_step=10: step of theta3_r - theta3_l "
                      "in deg (-50 to 50); theta3=DEG: also g over a revolution with both feet fixed at theta3 (must "
                      "lie in the physical range of the configured model)",
                      run);

}  // namespace biodyn::studies
