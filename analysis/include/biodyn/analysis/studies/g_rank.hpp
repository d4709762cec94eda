// The study `g_rank`: where the g-matrix G = M_r^-1 B_r of bicycle_3dof
// (3 x 6) loses rank (seed 001, sections 3.7.1 and 4.4.1); compute half
// (plain results, no files) and report half (CSV, JSON, plots).
#pragma once

#include <Eigen/Core>

#include <array>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "biodyn/model.hpp"
#include "biodyn/analysis/cycling.hpp"  // FootRange
#include "biodyn/analysis/study.hpp"

namespace biodyn::studies {

struct GRankOptions {
  int theta4_starts = 12;   // crank-angle starts of the unrestricted searches
  int theta3_starts = 8;    // starts per foot
  int range_starts = 24;    // searches inside each foot range
  int max_evals = 3000;     // per search
  double threshold = 1e-6;  // rank deficient: sigma3 below it
  double map_step = 2;      // deg, 0: no map
};

/// sigma (descending), phi, knee angles (rad) and reach margins (m) at one
/// configuration (theta3_l, theta3_r, theta4).
struct RankSample {
  bool closed = false;
  Eigen::Vector3d sigma = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double phi[2] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  double knee[2] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  double margin[2] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
};

struct RankConfiguration {
  std::array<double, 3> x{};  // rad: theta3_l, theta3_r, theta4
  RankSample sample;
};

/// The end of one unrestricted local search.
struct RankPoint {
  std::array<double, 3> start{}, x{};  // rad
  RankSample sample;
  bool deficient = false;
  bool inside[2] = {false, false};  // of GRankResult::ranges
  int evaluations = 0;
};

/// The smallest sigma3 inside one foot range.
struct RangeMinimum {
  size_t grid_samples_inside = 0;
  std::map<std::string, int> statuses;  // NLopt's stops, counted
  std::optional<RankConfiguration> minimum;
  bool rank_deficient = false;
};

/// sigma3 on the map's grid, both feet at `foot` (rad).
struct MapCell {
  double foot, crank;  // rad
  RankSample sample;
  double inside[2];  // 1, 0, or NaN where a loop cannot close
};

struct SeatRank {
  std::string name, changed_parameters;
  std::vector<RankPoint> points;
  int runs = 0, deficient = 0, evaluations = 0, edge_above = 0, other_turned = 0, other_still_deficient = 0;
  int straight[2] = {0, 0}, inside[2] = {0, 0};  // rank-deficient points by straight leg; inside each range
  std::vector<int> crank_histogram = std::vector<int>(12, 0);  // 30 deg bins
  std::vector<double> cranks[2], feet[2];  // deg, of the rank-deficient points by straight leg
  double max_deficient_margin = 0;         // m
  std::optional<RankConfiguration> interior;  // the lowest interior local minimum
  std::map<std::string, int> statuses;
  std::vector<RangeMinimum> ranges;  // as GRankResult::ranges
  std::vector<MapCell> map;
  std::optional<RankConfiguration> map_smallest;
};

/// A point of a curve on the (theta4, theta3) plane: kind 0 a straight leg,
/// 1 + 2 r and 2 + 2 r phi = gamma1, gamma2 of range r.
struct RankCurvePoint {
  int seat, side, kind;
  double theta4, theta3;  // rad
};

struct GRankResult {
  GRankOptions options;
  std::string changed_parameters;
  std::vector<FootRange> ranges;  // physiological, seed_compatible
  std::vector<SeatRank> seats;    // upright, recumbent
  struct NearStraight {
    double margin, theta3_l, sigma3;  // m, rad, 1/(kg m^2)
  };
  std::vector<NearStraight> near_straight;  // upright, left leg at BDC
  double turn = 0;                          // rad: recumbent = upright turned by this
  int compared = 0;
  double turned_difference = 0;  // largest |sigma - sigma'| / sigma1
  std::vector<RankCurvePoint> curves;
};

/// Every search and check; `base` is bicycle_3dof with the user's presets.
GRankResult compute_g_rank(const Model& base, const GRankOptions& options, Progress* progress = nullptr);
/// g_rank_points.csv, _map_<seat>.csv, _curves.csv, _points.png, _map.png and the summary.
void report_g_rank(const GRankResult& result, StudyOutput& out);

}  // namespace biodyn::studies
