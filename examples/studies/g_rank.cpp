// g_rank: where the g-matrix G = M_r^-1 B_r of bicycle_3dof (3 x 6, rows
// theta3_l, theta3_r, theta4) loses rank, the question of the seed's sections
// 3.7.1 (upright) and 4.4.1 (recumbent). Feedback linearisation
// u = G^+ (v - f) needs rank 3; the seed measures rank by the smallest
// singular value sigma3 and calls a configuration rank deficient when
// sigma3 < 1e-6, found by local minimisation of sigma3 from a grid of starts.
//
// Writes g_rank_points.csv (the end point of every local search),
// g_rank_map.csv (sigma3 over (theta3, theta4) with theta3_l = theta3_r),
// g_rank_curves.csv (where a leg is straight and where phi = gamma1, gamma2),
// g_rank_points.png (the seed's Figure 3.6 and 4.4), g_rank_map.png.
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

#if BIODYN_HAVE_NLOPT
#include <nlopt.hpp>
#endif

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/io.hpp"
#include "common/cycling.hpp"
#include "common/nlopt_status.hpp"
#include "study.hpp"

namespace biodyn::studies {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A leg is straight (its loop closure singular) within this reach margin, m.
constexpr double kStraight = 1e-9;

double wrap_centered(double a) { return std::remainder(a, 2 * kPi); }  // [-pi, pi]


// The physical range of the foot, phi in [gamma1, gamma2] for both feet.
struct FootRange {
  std::string name;
  double gamma1, gamma2;  // rad
  /// How far (rad) the two phi lie outside the range; 0 inside.
  double violation(double phi_l, double phi_r) const {
    double v = 0;
    for (double phi : {phi_l, phi_r}) v += std::max(0.0, gamma1 - phi) + std::max(0.0, phi - gamma2);
    return v;
  }
};

// sigma (descending), phi, knee angles and reach margins at one configuration.
struct RankSample {
  bool closed = false;
  Eigen::Vector3d sigma = Eigen::Vector3d::Constant(kNaN);
  double phi[2] = {kNaN, kNaN}, knee[2] = {kNaN, kNaN}, margin[2] = {kNaN, kNaN};
};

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

// Where a leg is straight and where phi = gamma on the seed's (theta4,
// theta3) plane, for the plots (the seed's Figures 3.2 and 4.1 are the phi
// curves): scans theta3 at each crank angle and bisects every sign change.
std::string write_curves(const std::vector<Seat>& seats, const std::vector<FootRange>& ranges, StudyOutput& out) {
  const std::string path = out.path("curves.csv");
  CsvWriter csv(path, {"seat", "side", "kind", "theta4_deg", "theta3_deg"});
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
        const auto& f = functions[kind];
        for (int c = 0; c <= 360; ++c) {
          const double crank = rad(c);
          for (int j = -180; j < 180; ++j) {
            double a = rad(j), b = rad(j + 1), fa = f(a, crank), fb = f(b, crank);
            // phi jumps by 2 pi where it wraps: that is not a crossing.
            if (!(fa * fb < 0) || std::abs(fa - fb) > kPi) continue;
            for (int it = 0; it < 50; ++it) {
              const double m = 0.5 * (a + b), fm = f(m, crank);
              if (!std::isfinite(fm)) break;
              (fa * fm <= 0 ? b : a) = m;
              (fa * fm <= 0 ? fb : fa) = fm;
            }
            csv.row({static_cast<double>(k), static_cast<double>(side), static_cast<double>(kind),
                     static_cast<double>(c), deg(0.5 * (a + b))});
          }
        }
      }
    }
  }
  return path;
}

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

nlohmann::ordered_json configuration_json(const std::array<double, 3>& x, const RankSample& r) {
  nlohmann::ordered_json j;
  j["theta3_l_deg"] = deg(wrap_centered(x[0]));
  j["theta3_r_deg"] = deg(wrap_centered(x[1]));
  j["theta4_deg"] = deg(wrap_positive(x[2]));
  j["sigma3"] = r.sigma[2];
  j["phi_l_deg"] = deg(r.phi[0]);
  j["phi_r_deg"] = deg(r.phi[1]);
  j["knee_l_deg"] = deg(r.knee[0]);
  j["knee_r_deg"] = deg(r.knee[1]);
  j["reach_margin_l_m"] = r.margin[0];
  j["reach_margin_r_m"] = r.margin[1];
  return j;
}

void run(const StudyArgs& args, StudyOutput& out) {
  allow_options(args, "g_rank",
                {"theta4_starts", "theta3_starts", "range_starts", "max_evals", "threshold", "map_step"});
  const int theta4_starts = static_cast<int>(option(args, "theta4_starts", 12));
  const int theta3_starts = static_cast<int>(option(args, "theta3_starts", 8));
  const int range_starts = static_cast<int>(option(args, "range_starts", 24));
  const int max_evals = static_cast<int>(option(args, "max_evals", 3000));
  const double threshold = option(args, "threshold", 1e-6);
  const double map_step = option(args, "map_step", 2);
  if (theta4_starts < 1 || theta3_starts < 1 || range_starts < 0 || max_evals < 10)
    throw Error("study g_rank: theta4_starts and theta3_starts must be >= 1, range_starts >= 0, max_evals >= 10");
  if (!(threshold > 0)) throw Error("study g_rank: threshold must be > 0 (the seed uses 1e-6)");
  if (!(map_step >= 0)) throw Error("study g_rank: map_step must be >= 0 deg (0: no map)");

  // The user's preset and parameters apply to both seats; the recumbent seat
  // then sets xi = 20 deg.
  const Model base = configured_model("bicycle_3dof", args);
  const std::vector<Seat> seats = {{"upright", base}, {"recumbent", base.with_preset("recumbent")}};
  std::vector<FootRange> ranges;
  for (const char* preset : {"physiological", "seed_compatible"}) {
    const Model m = base.with_preset(preset);
    ranges.push_back(
        {preset, m.parameters()[m.parameter_index("gamma1")], m.parameters()[m.parameter_index("gamma2")]});
  }

  out.summary["model"] = "bicycle_3dof";
  out.summary["changed_parameters"] = base.changed_parameters();
  out.summary["threshold_sigma3"] = threshold;
  out.summary["method"] =
      "sigma3 = smallest singular value of G = M_r^-1 B_r (Eigen JacobiSVD); NLopt Nelder-Mead minimises it from a "
      "grid of starts (theta4 over the revolution, theta3_l and theta3_r over the circle, those where both loops "
      "close); a point is rank deficient when sigma3 < threshold";
  for (const FootRange& r : ranges) out.summary["foot_ranges_deg"][r.name] = {deg(r.gamma1), deg(r.gamma2)};

  const SearchOptions search_options{max_evals, 1e-2 * threshold};
  const std::string points_csv = out.path("points.csv");
  CsvWriter points(points_csv, {"seat",
                                "start_theta3_l_deg",
                                "start_theta3_r_deg",
                                "start_theta4_deg",
                                "theta3_l_deg",
                                "theta3_r_deg",
                                "theta4_deg",
                                "sigma1",
                                "sigma2",
                                "sigma3",
                                "phi_l_deg",
                                "phi_r_deg",
                                "knee_l_deg",
                                "knee_r_deg",
                                "reach_margin_l_m",
                                "reach_margin_r_m",
                                "rank_deficient",
                                "inside_physiological",
                                "inside_seed_compatible",
                                "evaluations"});
  for (size_t k = 0; k < seats.size(); ++k) {
    const Model& model = seats[k].model;
    const CyclistLegs legs(model);
    Data data(model);
    Search search{&model, &legs, &data};
    auto& js = out.summary["seats"][seats[k].name];
    js["changed_parameters"] = model.changed_parameters();

    // Unrestricted searches (the loops must close), as the seed's Figure 3.6.
    int runs = 0, deficient = 0, straight[2] = {0, 0}, inside[2] = {0, 0}, evaluations = 0, edge_above = 0;
    int other_turned = 0, other_still_deficient = 0;
    std::vector<int> crank_histogram(12, 0);
    std::vector<double> cranks[2], feet[2];  // deg, of the rank-deficient points by straight leg
    double interior_min = std::numeric_limits<double>::infinity(), max_deficient_margin = 0;
    std::array<double, 3> interior_x{};
    search.statuses.clear();
    for (int c = 0; c < theta4_starts; ++c) {
      for (int i = 0; i < theta3_starts; ++i) {
        for (int j = 0; j < theta3_starts; ++j) {
          const std::array<double, 3> start = {rad(-180 + (i + 0.5) * 360.0 / theta3_starts),
                                               rad(-180 + (j + 0.5) * 360.0 / theta3_starts),
                                               rad(c * 360.0 / theta4_starts)};
          if (!evaluate(model, legs, data, start.data()).closed) continue;
          search.evaluations = 0;
          const std::array<double, 3> x = local_search(search, start, search_options);
          const RankSample r = evaluate(model, legs, data, x.data());
          if (!r.closed) continue;  // cannot happen: the best point is always a closed one
          ++runs;
          evaluations += search.evaluations;
          const bool is_deficient = r.sigma[2] < threshold;
          bool in_range[2];
          for (int q = 0; q < 2; ++q) in_range[q] = ranges[q].violation(r.phi[0], r.phi[1]) == 0;
          if (is_deficient) {
            ++deficient;
            // The leg nearer to straight is the one whose loop closure is singular.
            const int side = r.margin[0] < r.margin[1] ? 0 : 1;
            ++straight[side];
            max_deficient_margin = std::max(max_deficient_margin, r.margin[side]);
            const double crank = deg(wrap_positive(x[2])), foot = deg(wrap_centered(x[side]));
            cranks[side].push_back(crank);
            feet[side].push_back(foot);
            for (int q = 0; q < 2; ++q) inside[q] += in_range[q];
            ++crank_histogram[static_cast<int>(crank / 30) % 12];
            // The other foot does not matter: turned by 30 deg (where its
            // loop still closes), sigma3 stays below the threshold.
            std::array<double, 3> turned = x;
            turned[1 - side] += rad(30);
            const RankSample t = evaluate(model, legs, data, turned.data());
            if (t.closed) ++other_turned, other_still_deficient += t.sigma[2] < threshold;
          } else if (std::min(r.margin[0], r.margin[1]) < kStraight) {
            ++edge_above;  // on the edge, but rounding stopped the search above the threshold
          } else if (r.sigma[2] < interior_min) {
            interior_min = r.sigma[2];
            interior_x = x;
          }
          points.row({static_cast<double>(k),
                      deg(start[0]),
                      deg(start[1]),
                      deg(start[2]),
                      deg(wrap_centered(x[0])),
                      deg(wrap_centered(x[1])),
                      deg(wrap_positive(x[2])),
                      r.sigma[0],
                      r.sigma[1],
                      r.sigma[2],
                      deg(r.phi[0]),
                      deg(r.phi[1]),
                      deg(r.knee[0]),
                      deg(r.knee[1]),
                      r.margin[0],
                      r.margin[1],
                      static_cast<double>(is_deficient),
                      static_cast<double>(in_range[0]),
                      static_cast<double>(in_range[1]),
                      static_cast<double>(search.evaluations)});
        }
      }
    }
    js["local_searches"] = runs;
    js["evaluations"] = evaluations;
    // NLopt's stops, counted: MAXEVAL_REACHED means a search ran out of max_evals.
    js["search_status"] = search.statuses;
    js["rank_deficient_points"] = deficient;
    js["rank_deficient_theta4_histogram_30deg_bins"] = crank_histogram;
    js["rank_deficient_with_the_other_foot_turned_30deg"] = {{"closed", other_turned},
                                                             {"still_rank_deficient", other_still_deficient}};
    js["largest_reach_margin_of_rank_deficient_points_m"] = max_deficient_margin;
    js["searches_ending_at_a_straight_leg_above_threshold"] = edge_above;
    js["searches_ending_at_an_interior_local_minimum"] = runs - deficient - edge_above;
    for (int side = 0; side < 2; ++side) {
      auto& jl = js["rank_deficient_with_straight_leg"][side ? "right" : "left"];
      jl["points"] = straight[side];
      if (straight[side]) {
        jl["theta4_deg"] = circular_span(cranks[side]);
        jl["theta3_of_that_leg_deg"] = circular_span(feet[side]);
      }
    }
    for (int q = 0; q < 2; ++q) {
      js["rank_deficient_inside_range"][ranges[q].name] = inside[q];
      js["rank_deficient_outside_range"][ranges[q].name] = deficient - inside[q];
    }
    if (std::isfinite(interior_min)) {
      js["lowest_interior_local_minimum"] =
          configuration_json(interior_x, evaluate(model, legs, data, interior_x.data()));
    }

    // The smallest sigma3 inside each physical range: searches restricted to
    // the range, started from the grid samples inside it with the smallest
    // sigma3 (a finer grid, since the physiological range is narrow).
    for (const FootRange& range : ranges) {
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
      auto& jr = js["smallest_sigma3_inside_range"][range.name];
      jr["grid_samples_inside"] = candidates.size();
      if (candidates.empty()) continue;
      std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      search.range = &range;
      double best = std::numeric_limits<double>::infinity();
      std::array<double, 3> best_x{};
      search.statuses.clear();
      for (int n = 0; n < std::min<int>(range_starts, candidates.size()); ++n) {
        const std::array<double, 3> x = local_search(search, candidates[n].second, search_options);
        const RankSample r = evaluate(model, legs, data, x.data());
        if (r.closed && range.violation(r.phi[0], r.phi[1]) == 0 && r.sigma[2] < best) best = r.sigma[2], best_x = x;
      }
      if (!std::isfinite(best)) best = candidates[0].first, best_x = candidates[0].second;
      search.range = nullptr;
      jr["search_status"] = search.statuses;
      jr["minimum"] = configuration_json(best_x, evaluate(model, legs, data, best_x.data()));
      jr["rank_deficient"] = best < threshold;
    }
  }
  points.close();

  // How sigma3 vanishes at the edge: the left foot turned at left BDC
  // (theta4 = 270 deg, right foot at 77 deg) until the left leg is straight.
  // sigma3 falls like the square root of the reach margin, so the seed's
  // 1e-6 is met only within about 1e-14 m of a straight leg.
  {
    const Model& model = seats[0].model;
    const CyclistLegs legs(model);
    Data data(model);
    const double crank = rad(270), other = rad(77);
    auto& jn = out.summary["sigma3_near_a_straight_left_leg_upright"];
    for (int j = -180; j < 180 && jn.empty(); ++j) {
      if (!(legs.reach_margin(0, rad(j), crank) > 0 && legs.reach_margin(0, rad(j + 1), crank) <= 0)) continue;
      for (double target : {1e-3, 1e-5, 1e-7, 1e-9, 1e-11, 1e-13}) {
        double a = rad(j - 10), b = rad(j + 1);  // margin(a) > target >= margin(b)
        if (!(legs.reach_margin(0, a, crank) > target)) continue;
        for (int it = 0; it < 200 && std::abs(a - b) > 0; ++it) {
          const double m = 0.5 * (a + b);
          if (m == a || m == b) break;
          (legs.reach_margin(0, m, crank) > target ? a : b) = m;
        }
        const std::array<double, 3> x = {a, other, crank};
        const RankSample r = evaluate(model, legs, data, x.data());
        if (r.closed) jn.push_back({{"reach_margin_m", r.margin[0]}, {"theta3_l_deg", deg(a)}, {"sigma3", r.sigma[2]}});
      }
    }
  }

  // G holds no gravity and no absolute direction (kinetic energy and the
  // input angles are unchanged when the whole cyclist turns), so the
  // recumbent seat's G is the upright one with every angle turned by the
  // difference of the seat angles xi. Checked at pseudo-random configurations.
  {
    const double turn = seats[0].model.parameters()[seats[0].model.parameter_index("xi")] -
                        seats[1].model.parameters()[seats[1].model.parameter_index("xi")];
    const CyclistLegs up_legs(seats[0].model), rec_legs(seats[1].model);
    Data up_data(seats[0].model), rec_data(seats[1].model);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> angle(-kPi, kPi);
    double worst = 0;
    int compared = 0;
    for (int n = 0; n < 400; ++n) {
      const std::array<double, 3> x = {angle(rng), angle(rng), angle(rng)};
      const std::array<double, 3> y = {x[0] - turn, x[1] - turn, x[2] - turn};
      const RankSample a = evaluate(seats[0].model, up_legs, up_data, x.data());
      const RankSample b = evaluate(seats[1].model, rec_legs, rec_data, y.data());
      if (!a.closed || !b.closed) continue;
      ++compared;
      worst = std::max(worst, (a.sigma - b.sigma).cwiseAbs().maxCoeff() / a.sigma[0]);
    }
    auto& jt = out.summary["recumbent_is_upright_turned"];
    jt["turn_deg"] = deg(turn);
    jt["configurations_compared"] = compared;
    jt["largest_singular_value_difference_relative_to_sigma1"] = worst;
  }

  // sigma3 over (theta3, theta4) with both feet at the same angle, one
  // table per seat (a regular grid, as gnuplot's image style needs).
  std::vector<std::string> map_csv;
  if (map_step > 0) {
    for (size_t k = 0; k < seats.size(); ++k) {
      map_csv.push_back(out.path("map_" + seats[k].name + ".csv"));
      CsvWriter map(map_csv.back(), {"theta3_deg", "theta4_deg", "sigma3", "log10_sigma3", "phi_l_deg", "phi_r_deg",
                                     "inside_physiological", "inside_seed_compatible"});
      const CyclistLegs legs(seats[k].model);
      Data data(seats[k].model);
      double lowest = std::numeric_limits<double>::infinity();
      std::array<double, 3> lowest_x{};
      const int n = static_cast<int>(std::round(360 / map_step));
      for (int i = 0; i <= n; ++i) {
        for (int c = 0; c <= n; ++c) {
          const double foot = -180 + i * 360.0 / n, crank = c * 360.0 / n;
          const std::array<double, 3> x = {rad(foot), rad(foot), rad(crank)};
          const RankSample r = evaluate(seats[k].model, legs, data, x.data());
          if (r.closed && r.sigma[2] < lowest) lowest = r.sigma[2], lowest_x = x;
          map.row_with_gaps({foot, crank, r.sigma[2], std::log10(r.sigma[2]), deg(r.phi[0]), deg(r.phi[1]),
                   r.closed ? static_cast<double>(ranges[0].violation(r.phi[0], r.phi[1]) == 0) : kNaN,
                   r.closed ? static_cast<double>(ranges[1].violation(r.phi[0], r.phi[1]) == 0) : kNaN});
        }
      }
      if (std::isfinite(lowest))
        out.summary["seats"][seats[k].name]["map_smallest_sigma3"] =
            configuration_json(lowest_x, evaluate(seats[k].model, legs, data, lowest_x.data()));
    }
  }
  const std::string curves_csv = write_curves(seats, ranges, out);

  // Plots. Points: the seed's Figure 3.6 (upright) and 4.4 (recumbent),
  // ankle angles of rank-deficient points against the crank angle, with the
  // curves where a leg is straight and where phi reaches the physiological limits.
  std::ostringstream limits_text;
  limits_text << deg(ranges[0].gamma1) << ", " << deg(ranges[0].gamma2);
  const std::string limits = limits_text.str();  // the physiological range
  std::ostringstream gp;
  gp << "set datafile separator ','\nset multiplot layout 1,2\nset grid\nset key below font ',9'\n"
     << "set xlabel 'crank angle theta4 [deg]'\nset ylabel 'foot angle theta3 [deg]'\n"
     << "set xrange [0:360]\nset yrange [-180:180]\nset xtics 45\nset ytics 45\n";
  for (size_t k = 0; k < seats.size(); ++k) {
    gp << "set title '" << seats[k].name << ": rank(G) < 3 (sigma3 < " << threshold << ")'\n"
       << "plot " << gnuplot_string(curves_csv) << " skip 1 using ($1==" << k
       << " && $2==0 && $3==0 ? $4 : NaN):5 with points pt 7 ps 0.15 lc rgb '#1f77b4' title 'left leg straight', \\\n"
       << "     " << gnuplot_string(curves_csv) << " skip 1 using ($1==" << k
       << " && $2==1 && $3==0 ? $4 : NaN):5 with points pt 7 ps 0.15 lc rgb '#d62728' title 'right leg straight', \\\n"
       << "     " << gnuplot_string(curves_csv) << " skip 1 using ($1==" << k
       << " && $2==0 && ($3==1 || $3==2) ? $4 : NaN):5 with points pt 7 ps 0.1 lc rgb '#7fb3d5' title 'left phi = "
       << limits << " deg', \\\n"
       << "     " << gnuplot_string(curves_csv) << " skip 1 using ($1==" << k
       << " && $2==1 && ($3==1 || $3==2) ? $4 : NaN):5 with points pt 7 ps 0.1 lc rgb '#f1948a' title 'right phi = "
       << limits << " deg', \\\n"
       << "     " << gnuplot_string(points_csv) << " skip 1 using ($1==" << k
       << " && $17==1 ? $7 : NaN):5 with points pt 6 ps 0.9 lc rgb '#1f77b4' title 'theta3_l', \\\n"
       << "     " << gnuplot_string(points_csv) << " skip 1 using ($1==" << k
       << " && $17==1 ? $7 : NaN):6 with points pt 2 ps 0.9 lc rgb '#d62728' title 'theta3_r'\n";
  }
  gp << "unset multiplot\n";
  render_plot(out.path("points.png"), gp.str(), 1400, 650);

  if (map_step > 0) {
    std::ostringstream mp;
    mp << "set datafile separator ','\nset multiplot layout 1,2\n"
       << "set xlabel 'crank angle theta4 [deg]'\nset ylabel 'theta3_l = theta3_r [deg]'\nset cblabel 'log10 sigma3'\n"
       << "set xrange [0:360]\nset yrange [-180:180]\nset xtics 45\nset ytics 45\nset cbrange [-1:1]\nunset key\n";
    for (size_t k = 0; k < seats.size(); ++k) {
      // An empty cell (a loop cannot close) is a white pixel: read as text, since
      // gnuplot drops a point with a missing number, which breaks the image grid.
      mp << "set title '" << seats[k].name << ": log10 sigma3 (white: a loop cannot close; dots: both phi in " << limits
         << " deg)'\n"
         << "plot " << gnuplot_string(map_csv[k]) << " skip 1 using 2:1:(strcol(4) eq '' ? NaN : real(strcol(4))) with image, \\\n"
         << "     " << gnuplot_string(map_csv[k]) << " skip 1 using ($7==1 ? $2 : NaN):1 with dots lc rgb 'black'\n";
    }
    mp << "unset multiplot\n";
    render_plot(out.path("map.png"), mp.str(), 1400, 650);
  }

  out.summary["seed"] = {
      {"upright",
       "rank(g) < 3 (sigma3 < 1e-6, fmins from a grid) near theta4 ~ 90 and 270 deg, i.e. one foot near "
       "TDC, the foot nearly aligned with the crank arm; the other foot's angle nearly random (Figure 3.6)"},
      {"recumbent",
       "rank deficient only near theta4 ~ 130 deg, theta3 ~ -220 deg and theta4 ~ 305 deg, "
       "theta3' ~ -220 deg, outside the physical range (Figure 4.4)"}};
}

}  // namespace

BIODYN_REGISTER_STUDY(
    kGRank, "g_rank", "where the 3x6 g-matrix of bicycle_3dof loses rank (seed 001, 3.7.1, 4.4.1)", "bicycle_3dof",
    "theta4_starts=12: crank-angle starts; theta3_starts=8: starts per foot; range_starts=24: searches "
    "inside each foot range; max_evals=3000: per search; threshold=1e-6: on sigma3; map_step=2: deg, "
    "0 = no map",
    run);

}  // namespace biodyn::studies
