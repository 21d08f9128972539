// Shared parts of the correlative scan matchers (Olson 2009, "Real-Time Correlative
// Scan Matching"; Hess et al. 2016), as Cartographer's
// mapping/internal/2d/scan_matching/correlative_scan_matcher_2d.h.
//
// The search space is discretised: rotations in steps small enough that the farthest
// point moves by at most one cell, translations in whole cells. Each rotation of the
// scan is computed once ("rotated scans"), then turned into cell indices at the initial
// translation ("discrete scans"); a candidate is then (scan index, x offset, y offset).
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_CORRELATIVE_SCAN_MATCHER_2D_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_CORRELATIVE_SCAN_MATCHER_2D_H_

#include <vector>

#include <Eigen/Core>

#include "server/autonomy/slam/probability_grid.h"
#include "server/autonomy/slam/range_data.h"
#include "server/autonomy/slam/rigid2d.h"

namespace youbot::autonomy::slam {

using DiscreteScan2D = std::vector<Eigen::Array2i>;

struct SearchParameters {
  struct LinearBounds {
    int min_x, max_x, min_y, max_y;  // cell offsets, inclusive
  };

  // The search window around an initial pose: +-linear_window (m), +-angular_window
  // (rad). The angular step follows the farthest point, capped at max_range_for_step
  // (m, 0 = no cap) so that long-range scans don't force tiny steps.
  SearchParameters(double linear_window, double angular_window, const PointCloud& points,
                   double resolution, double max_range_for_step = 0.0);
  // An explicit discretisation (tests).
  SearchParameters(int num_linear_perturbations, int num_angular_perturbations,
                   double angular_step, double resolution);

  // Tightens the linear bounds so that no discrete scan falls wholly outside the grid.
  void ShrinkToFit(const std::vector<DiscreteScan2D>& scans, const Eigen::Array2i& grid_size);

  int num_angular_perturbations = 0;
  double angular_step = 0.0;
  double resolution = 0.0;
  int num_scans = 0;
  std::vector<LinearBounds> linear_bounds;  // one per scan
};

// The scan (tracking frame, already rotated to the initial orientation) rotated by each
// angular perturbation -n * step .. +n * step.
std::vector<PointCloud> GenerateRotatedScans(const PointCloud& points, const SearchParameters& parameters);

// Cell indices of each rotated scan translated by `initial_translation`.
std::vector<DiscreteScan2D> DiscretizeScans(const MapLimits& limits, const std::vector<PointCloud>& scans,
                                            const Eigen::Vector2d& initial_translation);

struct Candidate2D {
  Candidate2D(int scan_index, int x_offset, int y_offset, const SearchParameters& parameters)
      : scan_index(scan_index),
        x_offset(x_offset),
        y_offset(y_offset),
        x(x_offset * parameters.resolution),
        y(y_offset * parameters.resolution),
        orientation((scan_index - parameters.num_angular_perturbations) * parameters.angular_step) {}

  int scan_index = 0;
  int x_offset = 0;  // cells
  int y_offset = 0;  // cells
  double x = 0.0;    // m, relative to the initial pose
  double y = 0.0;
  double orientation = 0.0;  // rad, relative to the initial pose
  float score = 0.0f;

  bool operator<(const Candidate2D& other) const { return score < other.score; }
  bool operator>(const Candidate2D& other) const { return score > other.score; }
};

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_CORRELATIVE_SCAN_MATCHER_2D_H_
