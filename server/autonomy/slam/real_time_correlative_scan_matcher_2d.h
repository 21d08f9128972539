// RealTimeCorrelativeScanMatcher2D: an exhaustive search of a small pose window for the
// pose under which the scan best agrees with a probability grid. Olson 2009,
// "Real-Time Correlative Scan Matching" (ICRA), in the single-resolution form of
// Cartographer's real_time_correlative_scan_matcher_2d.h.
//
// Steps: (1) discretise the window (correlative_scan_matcher_2d.h); (2) score every
// candidate as the mean grid probability at the scan's cells; (3) weight each score by
// exp(-(w_t * |dt| + w_r * |dtheta|)^2) so that, among equals, the candidate nearest
// the prediction wins; (4) return the best. Used as the initial guess of the
// Gauss-Newton refinement when the prediction may be off by more than a few cells.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_REAL_TIME_CORRELATIVE_SCAN_MATCHER_2D_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_REAL_TIME_CORRELATIVE_SCAN_MATCHER_2D_H_

#include <vector>

#include "server/autonomy/slam/correlative_scan_matcher_2d.h"
#include "server/autonomy/slam/probability_grid.h"
#include "server/autonomy/slam/range_data.h"
#include "server/autonomy/slam/rigid2d.h"

namespace youbot::autonomy::slam {

struct RealTimeCorrelativeScanMatcherOptions {
  double linear_search_window = 0.1;      // m
  double angular_search_window = 0.35;    // rad (20 deg)
  double translation_delta_cost_weight = 1e-1;
  double rotation_delta_cost_weight = 1e-1;
  double max_range_for_angular_step = 10.0;  // m, 0 = the farthest point
};

class RealTimeCorrelativeScanMatcher2D {
 public:
  explicit RealTimeCorrelativeScanMatcher2D(const RealTimeCorrelativeScanMatcherOptions& options = {});

  // Searches around initial_pose (pose of the tracking frame in the grid frame) for
  // `points` (tracking frame). Writes the best pose and returns its score in [0, 1].
  double Match(const Rigid2d& initial_pose, const PointCloud& points, const ProbabilityGrid& grid,
               Rigid2d* pose_estimate) const;

  // Scores candidates in place (exposed for tests).
  void ScoreCandidates(const ProbabilityGrid& grid, const std::vector<DiscreteScan2D>& discrete_scans,
                       std::vector<Candidate2D>* candidates) const;

 private:
  RealTimeCorrelativeScanMatcherOptions options_;
};

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_REAL_TIME_CORRELATIVE_SCAN_MATCHER_2D_H_
