// g_rank: where the g-matrix G = M_r^-1 B_r of bicycle_3dof (3 x 6, rows
// theta3_l, theta3_r, theta4) loses rank, the question of the seed's sections
// 3.7.1 (upright) and 4.4.1 (recumbent). Feedback linearisation
// u = G^+ (v - f) needs rank 3; the seed measures rank by the smallest
// singular value sigma3 and calls a configuration rank deficient when
// sigma3 < 1e-6, found by local minimisation of sigma3 from a grid of starts.
//
// Writes g_rank_points.csv (the end point of every local search),
// g_rank_map_<seat>.csv (sigma3 over (theta3, theta4) with theta3_l =
// theta3_r), g_rank_curves.csv (where a leg is straight and where phi =
// gamma1, gamma2), g_rank_points.png (the seed's Figure 3.6 and 4.4),
// g_rank_map.png; angles in rad in the CSV, in deg on the plots.
#include "biodyn/analysis/studies/g_rank.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <boost/math/tools/roots.hpp>

#if BIODYN_HAVE_NLOPT
#include <nlopt.hpp>
#endif

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/io.hpp"
#include "biodyn/analysis/cycling.hpp"
#include "biodyn/analysis/nlopt_status.hpp"
#include "biodyn/analysis/report.hpp"

namespace biodyn::studies {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// A leg is straight (its loop closure singular) within this reach margin, m.
constexpr double kStraight = 1e-9;

double wrap_centered(double a) { return std::remainder(a, 2 * kPi); }  // [-pi, pi]

RankSample evaluate(const Model& model, const CyclistLegs& legs, Data& data, const double* x) {
  RankSample s;
  for (int side = 0; side < 2; ++side) s.margin[side] = legs.reach_margin(side, x[side], x[2]);
  try {
    if (!legs.close(model, data, x)) return s;
    // G depends on the configuration only; the rates and inputs are zero so
    // that forward_dynamics fills the reduced matrices without a state.
    data.qd.setZero();
    data.u.setZero();
    forward_dynamics(model, data);
    compute_g_matrix(model, data);
  } catch (const Error&) {
    // Within rounding of a straight leg the dependent Jacobian is singular:
    // that is the edge of the region where the loops close.
    return s;
  }
  // The SVD itself, not the eigenvalues of G G^T: squaring would lose sigma3
  // below about 1e-8 sigma1, and the searches go to 1e-8.
  s.sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(data.g_matrix).singularValues();
  s.closed = s.sigma.allFinite();
  for (int side = 0; side < 2; ++side) {
    s.phi[side] = wrap_positive(kPi - data.q[legs.calf(side)] + x[side]);
    s.knee[side] = wrap_positive(data.q[legs.thigh(side)] + kPi - data.q[legs.calf(side)]);
  }
  return s;
}

// One local search: minimise sigma3 over (theta3_l, theta3_r, theta4) where
// the loops close (and, with a range, where both phi lie in it). Outside, the
// objective is a cliff (10 plus the distance outside) so that the simplex,
// which starts inside, stays inside and can converge onto the edge.
struct Search {
  const Model* model;
  const CyclistLegs* legs;
  Data* data;
  const FootRange* range = nullptr;
  double best = std::numeric_limits<double>::infinity();
  std::array<double, 3> best_x{};
  int evaluations = 0;
  std::map<std::string, int> statuses{};  // how the local searches stopped (run_nlopt), counted
};

double search_objective(unsigned, const double* x, double*, void* context) {
  Search& s = *static_cast<Search*>(context);
  ++s.evaluations;
  const RankSample r = evaluate(*s.model, *s.legs, *s.data, x);
  double value = 10 + 100 * (std::max(0.0, -r.margin[0]) + std::max(0.0, -r.margin[1]));
  if (r.closed) {
    const double outside = s.range ? s.range->violation(r.phi[0], r.phi[1]) : 0.0;
    value = outside > 0 ? 10 + 100 * outside : r.sigma[2];
  }
  if (value < s.best) {
    s.best = value;
    std::copy(x, x + 3, s.best_x.begin());
  }
  return value;
}

struct SearchOptions {
  int max_evaluations;
  double stop_value;  // below the threshold: no need to go further
};

std::array<double, 3> local_search(Search& search, const std::array<double, 3>& start, const SearchOptions& options) {
#if BIODYN_HAVE_NLOPT
  // Nelder-Mead, as the seed's fmins: the objective has a cliff at the edge
  // of the region and sigma3 falls like the square root of the distance to
  // a straight leg, which a quadratic model (BOBYQA) fits badly.
  nlopt::opt opt(nlopt::LN_NELDERMEAD, 3);
  opt.set_min_objective(search_objective, &search);
  opt.set_initial_step(std::vector<double>(3, 0.1));
  opt.set_xtol_abs(1e-15);
  opt.set_ftol_abs(1e-15);
  opt.set_stopval(options.stop_value);
  opt.set_maxeval(options.max_evaluations);
  std::vector<double> x(start.begin(), start.end());
  double value;
  search.best = std::numeric_limits<double>::infinity();
  ++search.statuses[run_nlopt(opt, x, value)];  // the best point so far is kept by the objective
  return search.best_x;
#else
  (void)search, (void)start, (void)options;
  throw Error("study g_rank needs NLopt (install libnlopt-cxx-dev and reconfigure)");
#endif
}

struct Seat {
  std::string name;
  Model model;
};

// The loop closes at the end of a search (the best point is always a closed
// one); sorts one end point into the seat's counts.
void classify(const Model& model, const CyclistLegs& legs, Data& data, const std::vector<FootRange>& ranges,
              double threshold, RankPoint& p, SeatRank& seat) {
  const RankSample& r = p.sample;
  ++seat.runs;
  seat.evaluations += p.evaluations;
  p.deficient = r.sigma[2] < threshold;
  for (int q = 0; q < 2; ++q) p.inside[q] = ranges[q].violation(r.phi[0], r.phi[1]) == 0;
  if (p.deficient) {
    ++seat.deficient;
    // The leg nearer to straight is the one whose loop closure is singular.
    const int side = r.margin[0] < r.margin[1] ? 0 : 1;
    ++seat.straight[side];
    seat.max_deficient_margin = std::max(seat.max_deficient_margin, r.margin[side]);
    const double crank = deg(wrap_positive(p.x[2])), foot = deg(wrap_centered(p.x[side]));
    seat.cranks[side].push_back(crank);
    seat.feet[side].push_back(foot);
    for (int q = 0; q < 2; ++q) seat.inside[q] += p.inside[q];
    ++seat.crank_histogram[static_cast<int>(crank / 30) % 12];
    // The other foot does not matter: turned by 30 deg (where its loop
    // still closes), sigma3 stays below the threshold.
    std::array<double, 3> turned = p.x;
    turned[1 - side] += rad(30);
    const RankSample t = evaluate(model, legs, data, turned.data());
    if (t.closed) ++seat.other_turned, seat.other_still_deficient += t.sigma[2] < threshold;
  } else if (std::min(r.margin[0], r.margin[1]) < kStraight) {
    ++seat.edge_above;  // on the edge, but rounding stopped the search above the threshold
  } else if (!seat.interior || r.sigma[2] < seat.interior->sample.sigma[2]) {
    seat.interior = RankConfiguration{p.x, r};
  }
}

// Unrestricted searches (the loops must close), as the seed's Figure 3.6,
// from a grid of starts.
void unrestricted_searches(const Model& model, const std::vector<FootRange>& ranges, const GRankOptions& options,
                           SeatRank& seat, Progress* progress) {
  const CyclistLegs legs(model);
  Data data(model);
  Search search{&model, &legs, &data};
  const SearchOptions search_options{options.max_evals, 1e-2 * options.threshold};
  const int total = options.theta4_starts * options.theta3_starts * options.theta3_starts;
  for (int c = 0; c < options.theta4_starts; ++c) {
    for (int i = 0; i < options.theta3_starts; ++i) {
      for (int j = 0; j < options.theta3_starts; ++j) {
        const int n = (c * options.theta3_starts + i) * options.theta3_starts + j;
        if (progress)
          (*progress)(seat.name + " seat: minimising sigma3 from start " + std::to_string(n + 1) + "/" +
                      std::to_string(total) + " (theta4 = " + number(c * 360.0 / options.theta4_starts) + " deg), " +
                      std::to_string(seat.deficient) + " rank-deficient points so far");
        RankPoint p;
        p.start = {rad(-180 + (i + 0.5) * 360.0 / options.theta3_starts),
                   rad(-180 + (j + 0.5) * 360.0 / options.theta3_starts), rad(c * 360.0 / options.theta4_starts)};
        if (!evaluate(model, legs, data, p.start.data()).closed) continue;
        search.evaluations = 0;
        p.x = local_search(search, p.start, search_options);
        p.sample = evaluate(model, legs, data, p.x.data());
        if (!p.sample.closed) continue;  // cannot happen: the best point is always a closed one
        p.evaluations = search.evaluations;
        classify(model, legs, data, ranges, options.threshold, p, seat);
        seat.points.push_back(p);
      }
    }
  }
  seat.statuses = search.statuses;
}

// The smallest sigma3 inside a physical range: searches restricted to the
// range, started from the grid samples inside it with the smallest sigma3
// (a finer grid, since the physiological range is narrow).
RangeMinimum range_minimum(const Model& model, const FootRange& range, const GRankOptions& options) {
  const CyclistLegs legs(model);
  Data data(model);
  std::vector<std::pair<double, std::array<double, 3>>> candidates;
  for (int c = 0; c < 36; ++c)
    for (int i = 0; i < 36; ++i)
      for (int j = 0; j < 36; ++j) {
        const std::array<double, 3> x = {rad(-180 + 10 * i + 5), rad(-180 + 10 * j + 5), rad(10 * c)};
        // phi depends on a leg's own angles: cheap to test before the dynamics.
        if (range.violation(legs.phi(0, x[0], x[2]), legs.phi(1, x[1], x[2])) != 0) continue;
        const RankSample r = evaluate(model, legs, data, x.data());
        if (r.closed) candidates.push_back({r.sigma[2], x});
      }
  RangeMinimum m;
  m.grid_samples_inside = candidates.size();
  if (candidates.empty()) return m;
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  Search search{&model, &legs, &data, &range};
  const SearchOptions search_options{options.max_evals, 1e-2 * options.threshold};
  double best = kInf;
  std::array<double, 3> best_x{};
  for (int n = 0; n < std::min<int>(options.range_starts, candidates.size()); ++n) {
    const std::array<double, 3> x = local_search(search, candidates[n].second, search_options);
    const RankSample r = evaluate(model, legs, data, x.data());
    if (r.closed && range.violation(r.phi[0], r.phi[1]) == 0 && r.sigma[2] < best) best = r.sigma[2], best_x = x;
  }
  if (!std::isfinite(best)) best = candidates[0].first, best_x = candidates[0].second;
  m.statuses = search.statuses;
  m.minimum = RankConfiguration{best_x, evaluate(model, legs, data, best_x.data())};
  m.rank_deficient = best < options.threshold;
  return m;
}

// How sigma3 vanishes at the edge: the left foot turned at left BDC
// (theta4 = 270 deg, right foot at 77 deg) until the left leg is straight.
// sigma3 falls like the square root of the reach margin, so the seed's
// 1e-6 is met only within about 1e-14 m of a straight leg. Each foot angle
// is the last double where the margin is above the target (TOMS 748 to a
// bracket of adjacent doubles).
std::vector<GRankResult::NearStraight> near_straight(const Model& model) {
  const CyclistLegs legs(model);
  Data data(model);
  const double crank = rad(270), other = rad(77);
  std::vector<GRankResult::NearStraight> found;
  for (int j = -180; j < 180 && found.empty(); ++j) {
    if (!(legs.reach_margin(0, rad(j), crank) > 0 && legs.reach_margin(0, rad(j + 1), crank) <= 0)) continue;
    for (double target : {1e-3, 1e-5, 1e-7, 1e-9, 1e-11, 1e-13}) {
      const auto f = [&](double foot) { return legs.reach_margin(0, foot, crank) - target; };
      const double lo = rad(j - 10), hi = rad(j + 1);  // f(lo) > 0 >= f(hi)
      if (!(f(lo) > 0)) continue;
      std::uintmax_t iterations = 200;
      const auto bracket = boost::math::tools::toms748_solve(f, lo, hi, boost::math::tools::eps_tolerance<double>(),
                                                             iterations);
      const double a = f(bracket.first) > 0 ? bracket.first : bracket.second;
      const std::array<double, 3> x = {a, other, crank};
      const RankSample r = evaluate(model, legs, data, x.data());
      if (r.closed) found.push_back({r.margin[0], a, r.sigma[2]});
    }
  }
  return found;
}

// G holds no gravity and no absolute direction (kinetic energy and the
// input angles are unchanged when the whole cyclist turns), so the
// recumbent seat's G is the upright one with every angle turned by the
// difference of the seat angles xi. Checked at pseudo-random configurations.
void turned_check(const std::vector<Seat>& seats, GRankResult& result) {
  result.turn = seats[0].model.parameters()[seats[0].model.parameter_index("xi")] -
                seats[1].model.parameters()[seats[1].model.parameter_index("xi")];
  const CyclistLegs up_legs(seats[0].model), rec_legs(seats[1].model);
  Data up_data(seats[0].model), rec_data(seats[1].model);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (int n = 0; n < 400; ++n) {
    const std::array<double, 3> x = {angle(rng), angle(rng), angle(rng)};
    const std::array<double, 3> y = {x[0] - result.turn, x[1] - result.turn, x[2] - result.turn};
    const RankSample a = evaluate(seats[0].model, up_legs, up_data, x.data());
    const RankSample b = evaluate(seats[1].model, rec_legs, rec_data, y.data());
    if (!a.closed || !b.closed) continue;
    ++result.compared;
    result.turned_difference = std::max(result.turned_difference, (a.sigma - b.sigma).cwiseAbs().maxCoeff() / a.sigma[0]);
  }
}

// sigma3 over (theta3, theta4) with both feet at the same angle (a regular
// grid, as gnuplot's image style needs).
void seat_map(const Model& model, const std::vector<FootRange>& ranges, double step, SeatRank& seat) {
  const CyclistLegs legs(model);
  Data data(model);
  const int n = static_cast<int>(std::round(360 / step));
  for (int i = 0; i <= n; ++i) {
    for (int c = 0; c <= n; ++c) {
      const double foot = rad(-180 + i * 360.0 / n), crank = rad(c * 360.0 / n);
      const std::array<double, 3> x = {foot, foot, crank};
      MapCell cell{foot, crank, evaluate(model, legs, data, x.data()), {kNaN, kNaN}};
      const RankSample& r = cell.sample;
      if (r.closed && (!seat.map_smallest || r.sigma[2] < seat.map_smallest->sample.sigma[2]))
        seat.map_smallest = RankConfiguration{x, r};
      for (int q = 0; q < 2; ++q)
        if (r.closed) cell.inside[q] = ranges[q].violation(r.phi[0], r.phi[1]) == 0;
      seat.map.push_back(cell);
    }
  }
}

// Where a leg is straight and where phi = gamma on the seed's (theta4,
// theta3) plane, for the plots (the seed's Figures 3.2 and 4.1 are the phi
// curves): scans theta3 at each crank angle and refines every sign change
// (TOMS 748).
std::vector<RankCurvePoint> curves(const std::vector<Seat>& seats, const std::vector<FootRange>& ranges) {
  std::vector<RankCurvePoint> points;
  for (size_t k = 0; k < seats.size(); ++k) {
    const CyclistLegs legs(seats[k].model);
    for (int side = 0; side < 2; ++side) {
      // kind 0: straight leg (reach margin 0); 1 + 2 r, 2 + 2 r: phi = gamma1, gamma2 of range r.
      std::vector<std::function<double(double, double)>> functions = {
          [&](double foot, double crank) { return legs.reach_margin(side, foot, crank); }};
      for (const FootRange& r : ranges) {
        functions.push_back([&, r](double foot, double crank) { return legs.phi(side, foot, crank) - r.gamma1; });
        functions.push_back([&, r](double foot, double crank) { return legs.phi(side, foot, crank) - r.gamma2; });
      }
      for (size_t kind = 0; kind < functions.size(); ++kind) {
        for (int c = 0; c <= 360; ++c) {
          const double crank = rad(c);
          const auto f = [&](double foot) { return functions[kind](foot, crank); };
          for (int j = -180; j < 180; ++j) {
            const double a = rad(j), b = rad(j + 1), fa = f(a), fb = f(b);
            // phi jumps by 2 pi where it wraps: that is not a crossing.
            if (!(fa * fb < 0) || std::abs(fa - fb) > kPi) continue;
            double root = 0.5 * (a + b);
            try {
              root = refine_root(f, a, b, fa, fb, 1e-14);
            } catch (const std::exception&) {
              // phi is NaN where a leg cannot reach: the bracket's middle.
            }
            points.push_back({static_cast<int>(k), side, static_cast<int>(kind), crank, root});
          }
        }
      }
    }
  }
  return points;
}

}  // namespace

GRankResult compute_g_rank(const Model& base, const GRankOptions& options, Progress* progress) {
  GRankResult result;
  result.options = options;
  result.changed_parameters = base.changed_parameters();
  // The user's preset and parameters apply to both seats; the recumbent seat
  // then sets xi = 20 deg.
  const std::vector<Seat> seats = {{"upright", base}, {"recumbent", base.with_preset("recumbent")}};
  result.ranges = foot_ranges(base);
  for (const Seat& s : seats) {
    SeatRank seat;
    seat.name = s.name;
    seat.changed_parameters = s.model.changed_parameters();
    unrestricted_searches(s.model, result.ranges, options, seat, progress);
    for (const FootRange& range : result.ranges) {
      if (progress) (*progress)(s.name + " seat: minimising sigma3 inside the " + range.name + " foot range");
      seat.ranges.push_back(range_minimum(s.model, range, options));
    }
    if (options.map_step > 0) {
      if (progress) (*progress)(s.name + " seat: mapping sigma3 every " + number(options.map_step) + " deg");
      seat_map(s.model, result.ranges, options.map_step, seat);
    }
    result.seats.push_back(std::move(seat));
  }
  result.near_straight = near_straight(seats[0].model);
  turned_check(seats, result);
  result.curves = curves(seats, result.ranges);
  return result;
}

namespace {

// ----- output -------------------------------------------------------------------

const std::map<std::string, std::string> kUnits = {
    {"threshold_sigma3", "1/(kg m^2)"}, {"physiological", "rad"},   {"seed_compatible", "rad"},
    {"theta3_l", "rad"},                {"theta3_r", "rad"},         {"theta4", "rad"},
    {"sigma3", "1/(kg m^2)"},           {"phi_l", "rad"},            {"phi_r", "rad"},
    {"knee_l", "rad"},                  {"knee_r", "rad"},           {"reach_margin_l", "m"},
    {"reach_margin_r", "m"},            {"reach_margin", "m"},       {"theta3_of_that_leg", "rad"},
    {"largest_reach_margin_of_rank_deficient_points", "m"},          {"turn", "rad"},
    {"largest_singular_value_difference_relative_to_sigma1", "1"}};

// The smallest arc (deg) holding all the angles, as [start, end] with the
// end possibly beyond 360: angles near 0 and near 360 are neighbours.
std::array<double, 2> circular_span(std::vector<double> angles) {
  std::sort(angles.begin(), angles.end());
  // The arc is the circle minus its largest gap between neighbours.
  double gap = angles.front() + 360 - angles.back();
  size_t start = 0;
  for (size_t i = 1; i < angles.size(); ++i)
    if (angles[i] - angles[i - 1] > gap) gap = angles[i] - angles[i - 1], start = i;
  const double first = angles[start], last = angles[(start + angles.size() - 1) % angles.size()];
  return {first, last < first ? last + 360 : last};
}

nlohmann::ordered_json configuration_json(const RankConfiguration& c) {
  const std::array<double, 3>& x = c.x;
  const RankSample& r = c.sample;
  nlohmann::ordered_json j;
  j["theta3_l"] = wrap_centered(x[0]);
  j["theta3_r"] = wrap_centered(x[1]);
  j["theta4"] = wrap_positive(x[2]);
  j["sigma3"] = r.sigma[2];
  j["phi_l"] = r.phi[0];
  j["phi_r"] = r.phi[1];
  j["knee_l"] = r.knee[0];
  j["knee_r"] = r.knee[1];
  j["reach_margin_l"] = r.margin[0];
  j["reach_margin_r"] = r.margin[1];
  return j;
}


std::string write_points(const GRankResult& result, StudyOutput& out) {
  const std::string path = out.path("points.csv");
  std::vector<std::string> header = {header_cell("seat", "1")};
  for (const char* name : {"start_theta3_l", "start_theta3_r", "start_theta4", "theta3_l", "theta3_r", "theta4"})
    header.push_back(header_cell(name, "rad"));
  for (const char* name : {"sigma1", "sigma2", "sigma3"}) header.push_back(header_cell(name, "1/(kg m^2)"));
  for (const char* name : {"phi_l", "phi_r", "knee_l", "knee_r"}) header.push_back(header_cell(name, "rad"));
  for (const char* name : {"reach_margin_l", "reach_margin_r"}) header.push_back(header_cell(name, "m"));
  for (const char* name : {"rank_deficient", "inside_physiological", "inside_seed_compatible", "evaluations"})
    header.push_back(header_cell(name, "1"));
  CsvWriter csv(path, header);
  for (size_t k = 0; k < result.seats.size(); ++k)
    for (const RankPoint& p : result.seats[k].points) {
      const RankSample& r = p.sample;
      csv.row({static_cast<double>(k), p.start[0], p.start[1], p.start[2], wrap_centered(p.x[0]), wrap_centered(p.x[1]),
               wrap_positive(p.x[2]), r.sigma[0], r.sigma[1], r.sigma[2], r.phi[0], r.phi[1], r.knee[0], r.knee[1],
               r.margin[0], r.margin[1], static_cast<double>(p.deficient), static_cast<double>(p.inside[0]),
               static_cast<double>(p.inside[1]), static_cast<double>(p.evaluations)});
    }
  csv.close();
  return path;
}

std::string write_map(const SeatRank& seat, StudyOutput& out) {
  const std::string path = out.path("map_" + seat.name + ".csv");
  CsvWriter map(path, {header_cell("theta3", "rad"), header_cell("theta4", "rad"), header_cell("sigma3", "1/(kg m^2)"),
                       header_cell("log10_sigma3", "1"), header_cell("phi_l", "rad"), header_cell("phi_r", "rad"),
                       header_cell("inside_physiological", "1"), header_cell("inside_seed_compatible", "1")});
  for (const MapCell& c : seat.map) {
    const RankSample& r = c.sample;
    map.row_with_gaps({c.foot, c.crank, r.sigma[2], std::log10(r.sigma[2]), r.phi[0], r.phi[1], c.inside[0], c.inside[1]});
  }
  map.close();
  return path;
}

std::string write_curves(const GRankResult& result, StudyOutput& out) {
  const std::string path = out.path("curves.csv");
  CsvWriter csv(path, {header_cell("seat", "1"), header_cell("side", "1"), header_cell("kind", "1"), header_cell("theta4", "rad"),
                       header_cell("theta3", "rad")});
  for (const RankCurvePoint& p : result.curves)
    csv.row({static_cast<double>(p.seat), static_cast<double>(p.side), static_cast<double>(p.kind), p.theta4, p.theta3});
  csv.close();
  return path;
}

nlohmann::ordered_json seat_json(const GRankResult& result, const SeatRank& s) {
  nlohmann::ordered_json js;
  js["changed_parameters"] = s.changed_parameters;
  js["local_searches"] = s.runs;
  js["evaluations"] = s.evaluations;
  // NLopt's stops, counted: MAXEVAL_REACHED means a search ran out of max_evals.
  js["search_status"] = s.statuses;
  js["rank_deficient_points"] = s.deficient;
  js["rank_deficient_theta4_histogram_30deg_bins"] = s.crank_histogram;
  js["rank_deficient_with_the_other_foot_turned_30deg"] = {{"closed", s.other_turned},
                                                           {"still_rank_deficient", s.other_still_deficient}};
  js["largest_reach_margin_of_rank_deficient_points"] = s.max_deficient_margin;
  js["searches_ending_at_a_straight_leg_above_threshold"] = s.edge_above;
  js["searches_ending_at_an_interior_local_minimum"] = s.runs - s.deficient - s.edge_above;
  for (int side = 0; side < 2; ++side) {
    auto& jl = js["rank_deficient_with_straight_leg"][side ? "right" : "left"];
    jl["points"] = s.straight[side];
    if (s.straight[side]) {
      const auto in_rad = [](std::array<double, 2> span) { return std::array<double, 2>{rad(span[0]), rad(span[1])}; };
      jl["theta4"] = in_rad(circular_span(s.cranks[side]));
      jl["theta3_of_that_leg"] = in_rad(circular_span(s.feet[side]));
    }
  }
  for (int q = 0; q < 2; ++q) {
    js["rank_deficient_inside_range"][result.ranges[q].name] = s.inside[q];
    js["rank_deficient_outside_range"][result.ranges[q].name] = s.deficient - s.inside[q];
  }
  if (s.interior) js["lowest_interior_local_minimum"] = configuration_json(*s.interior);
  for (size_t q = 0; q < result.ranges.size(); ++q) {
    const RangeMinimum& m = s.ranges[q];
    auto& jr = js["smallest_sigma3_inside_range"][result.ranges[q].name];
    jr["grid_samples_inside"] = m.grid_samples_inside;
    if (!m.minimum) continue;
    jr["search_status"] = m.statuses;
    jr["minimum"] = configuration_json(*m.minimum);
    jr["rank_deficient"] = m.rank_deficient;
  }
  if (s.map_smallest) js["map_smallest_sigma3"] = configuration_json(*s.map_smallest);
  return js;
}

// The seed's Figure 3.6 (upright) and 4.4 (recumbent): ankle angles of
// rank-deficient points against the crank angle, with the curves where a
// leg is straight and where phi reaches the physiological limits.
void plot_points(const GRankResult& result, const std::string& points_csv, const std::string& curves_csv,
                 const std::string& limits, StudyOutput& out) {
  std::ostringstream gp;
  gp << "set datafile separator ','\nset multiplot layout 1,2\nset grid\nset key below font ',9'\n"
     << "set xlabel 'crank angle theta4 [deg]'\nset ylabel 'foot angle theta3 [deg]'\n"
     << "set xrange [0:360]\nset yrange [-180:180]\nset xtics 45\nset ytics 45\nd = 180/pi\n";
  for (size_t k = 0; k < result.seats.size(); ++k) {
    gp << "set title '" << result.seats[k].name << ": rank(G) < 3 (sigma3 < " << result.options.threshold << ")'\n"
       << "plot " << gnuplot_string(curves_csv) << " skip 1 using ($1==" << k
       << " && $2==0 && $3==0 ? $4*d : NaN):($5*d) with points pt 7 ps 0.15 lc rgb '#1f77b4' title 'left leg straight', \\\n"
       << "     " << gnuplot_string(curves_csv) << " skip 1 using ($1==" << k
       << " && $2==1 && $3==0 ? $4*d : NaN):($5*d) with points pt 7 ps 0.15 lc rgb '#d62728' title 'right leg straight', \\\n"
       << "     " << gnuplot_string(curves_csv) << " skip 1 using ($1==" << k
       << " && $2==0 && ($3==1 || $3==2) ? $4*d : NaN):($5*d) with points pt 7 ps 0.1 lc rgb '#7fb3d5' title 'left phi = "
       << limits << " deg', \\\n"
       << "     " << gnuplot_string(curves_csv) << " skip 1 using ($1==" << k
       << " && $2==1 && ($3==1 || $3==2) ? $4*d : NaN):($5*d) with points pt 7 ps 0.1 lc rgb '#f1948a' title 'right phi = "
       << limits << " deg', \\\n"
       << "     " << gnuplot_string(points_csv) << " skip 1 using ($1==" << k
       << " && $17==1 ? $7*d : NaN):($5*d) with points pt 6 ps 0.9 lc rgb '#1f77b4' title 'theta3_l', \\\n"
       << "     " << gnuplot_string(points_csv) << " skip 1 using ($1==" << k
       << " && $17==1 ? $7*d : NaN):($6*d) with points pt 2 ps 0.9 lc rgb '#d62728' title 'theta3_r'\n";
  }
  gp << "unset multiplot\n";
  render_plot(out.path("points.png"), gp.str(), 1400, 650);
}

void plot_maps(const GRankResult& result, const std::vector<std::string>& map_csv, const std::string& limits,
               StudyOutput& out) {
  std::ostringstream mp;
  mp << "set datafile separator ','\nset multiplot layout 1,2\n"
     << "set xlabel 'crank angle theta4 [deg]'\nset ylabel 'theta3_l = theta3_r [deg]'\nset cblabel 'log10 sigma3'\n"
     << "set xrange [0:360]\nset yrange [-180:180]\nset xtics 45\nset ytics 45\nset cbrange [-1:1]\nunset key\n"
     << "d = 180/pi\n";
  for (size_t k = 0; k < result.seats.size(); ++k) {
    // An empty cell (a loop cannot close) is a white pixel: read as text, since
    // gnuplot drops a point with a missing number, which breaks the image grid.
    mp << "set title '" << result.seats[k].name << ": log10 sigma3 (white: a loop cannot close; dots: both phi in "
       << limits << " deg)'\n"
       << "plot " << gnuplot_string(map_csv[k])
       << " skip 1 using ($2*d):($1*d):(strcol(4) eq '' ? NaN : real(strcol(4))) with image, \\\n"
       << "     " << gnuplot_string(map_csv[k]) << " skip 1 using ($7==1 ? $2*d : NaN):($1*d) with dots lc rgb 'black'\n";
  }
  mp << "unset multiplot\n";
  render_plot(out.path("map.png"), mp.str(), 1400, 650);
}

}  // namespace

void report_g_rank(const GRankResult& result, StudyOutput& out) {
  const std::string points_csv = write_points(result, out);
  std::vector<std::string> map_csv;
  if (result.options.map_step > 0)
    for (const SeatRank& s : result.seats) map_csv.push_back(write_map(s, out));
  const std::string curves_csv = write_curves(result, out);
  out.summary["model"] = "bicycle_3dof";
  out.summary["changed_parameters"] = result.changed_parameters;
  out.summary["threshold_sigma3"] = result.options.threshold;
  out.summary["method"] =
      "sigma3 = smallest singular value of G = M_r^-1 B_r (Eigen JacobiSVD); NLopt Nelder-Mead minimises it from a "
      "grid of starts (theta4 over the revolution, theta3_l and theta3_r over the circle, those where both loops "
      "close); a point is rank deficient when sigma3 < threshold";
  for (const FootRange& r : result.ranges) out.summary["foot_ranges"][r.name] = {r.gamma1, r.gamma2};
  for (const SeatRank& s : result.seats) out.summary["seats"][s.name] = seat_json(result, s);
  auto& jn = out.summary["sigma3_near_a_straight_left_leg_upright"];
  jn = nlohmann::ordered_json::array();
  for (const auto& n : result.near_straight)
    jn.push_back({{"reach_margin", n.margin}, {"theta3_l", n.theta3_l}, {"sigma3", n.sigma3}});
  auto& jt = out.summary["recumbent_is_upright_turned"];
  jt["turn"] = result.turn;
  jt["configurations_compared"] = result.compared;
  jt["largest_singular_value_difference_relative_to_sigma1"] = result.turned_difference;

  std::ostringstream limits_text;
  limits_text << deg(result.ranges[0].gamma1) << ", " << deg(result.ranges[0].gamma2);
  plot_points(result, points_csv, curves_csv, limits_text.str(), out);
  if (result.options.map_step > 0) plot_maps(result, map_csv, limits_text.str(), out);
  out.summary["seed"] = {
      {"upright",
       "rank(g) < 3 (sigma3 < 1e-6, fmins from a grid) near theta4 ~ 90 and 270 deg, i.e. one foot near "
       "TDC, the foot nearly aligned with the crank arm; the other foot's angle nearly random (Figure 3.6)"},
      {"recumbent",
       "rank deficient only near theta4 ~ 130 deg, theta3 ~ -220 deg and theta4 ~ 305 deg, "
       "theta3' ~ -220 deg, outside the physical range (Figure 4.4)"}};
  out.summary["units"] = units_of(out.summary, kUnits);
  for (const SeatRank& s : result.seats)
    out.say(s.name + ": " + std::to_string(s.deficient) + " of " + std::to_string(s.runs) +
            " local searches end rank deficient (sigma3 < " + number(result.options.threshold) + "), " +
            std::to_string(s.straight[0] + s.straight[1]) + " where a leg is straight; " +
            std::to_string(s.inside[0]) + " inside the " + result.ranges[0].name + " foot range, " +
            std::to_string(s.inside[1]) + " inside " + result.ranges[1].name);
}

namespace {

void run(const StudyArgs& args, StudyOutput& out) {
  allow_options(args, "g_rank",
                {"theta4_starts", "theta3_starts", "range_starts", "max_evals", "threshold", "map_step"});
  GRankOptions o;
  o.theta4_starts = static_cast<int>(option(args, "theta4_starts", o.theta4_starts));
  o.theta3_starts = static_cast<int>(option(args, "theta3_starts", o.theta3_starts));
  o.range_starts = static_cast<int>(option(args, "range_starts", o.range_starts));
  o.max_evals = static_cast<int>(option(args, "max_evals", o.max_evals));
  o.threshold = option(args, "threshold", o.threshold);
  o.map_step = option(args, "map_step", o.map_step);
  if (o.theta4_starts < 1 || o.theta3_starts < 1 || o.range_starts < 0 || o.max_evals < 10)
    throw Error("study g_rank: theta4_starts and theta3_starts must be >= 1, range_starts >= 0, max_evals >= 10");
  if (!(o.threshold > 0)) throw Error("study g_rank: threshold must be > 0 (the seed uses 1e-6)");
  if (!(o.map_step >= 0)) throw Error("study g_rank: map_step must be >= 0 deg (0: no map)");
  report_g_rank(compute_g_rank(configured_model("bicycle_3dof", args), o, &out.progress), out);
}

}  // namespace

BIODYN_REGISTER_STUDY(
    kGRank, "g_rank", "where the 3x6 g-matrix of bicycle_3dof loses rank (seed 001, 3.7.1, 4.4.1)", "bicycle_3dof",
    "theta4_starts=12: crank-angle starts; theta3_starts=8: starts per foot; range_starts=24: searches "
    "inside each foot range; max_evals=3000: per search; threshold=1e-6: on sigma3; map_step=2: deg, "
    "0 = no map",
    run, "map_step");

}  // namespace biodyn::studies
