// FastCorrelativeScanMatcher2D: branch-and-bound scan matching over precomputed grids,
// the loop-closure matcher of Hess et al. 2016, "Real-Time Loop Closure in 2D LIDAR
// SLAM" (ICRA), section V (Algorithms 2 and 3), as Cartographer's
// fast_correlative_scan_matcher_2d.h.
//
// Steps: (1) discretise the search window (rotations by the farthest-point rule,
// translations in cells); (2) at the coarsest level (width 2^(depth-1)) tile every
// rotation's translation window and score each tile with the max grid of that level,
// which bounds from above the score of every pose inside the tile; (3) depth-first,
// best-first: split a tile into 4, rescore with the next finer max grid, and recurse;
// (4) prune every tile whose bound does not beat the best full-resolution score found
// so far (initially min_score). The result is the exact optimum of the exhaustive
// search at full resolution.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_FAST_CORRELATIVE_SCAN_MATCHER_2D_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_FAST_CORRELATIVE_SCAN_MATCHER_2D_H_

#include <vector>

#include "server/autonomy/slam/correlative_scan_matcher_2d.h"
#include "server/autonomy/slam/precomputation_grid_2d.h"
#include "server/autonomy/slam/probability_grid.h"
#include "server/autonomy/slam/range_data.h"
#include "server/autonomy/slam/rigid2d.h"

namespace youbot::autonomy::slam {

struct FastCorrelativeScanMatcherOptions {
  double linear_search_window = 7.0;     // m
  double angular_search_window = 0.5236;  // rad (30 deg)
  int branch_and_bound_depth = 7;
  double max_range_for_angular_step = 10.0;  // m, 0 = the farthest point
};

class FastCorrelativeScanMatcher2D {
 public:
  // Precomputes the max grids of `grid` (which must outlive nothing: limits are copied).
  FastCorrelativeScanMatcher2D(const ProbabilityGrid& grid, const FastCorrelativeScanMatcherOptions& options);

  // Searches the window around initial_pose (tracking frame in the grid frame) for
  // `points` (tracking frame). Returns true and the pose when the best score > min_score.
  bool Match(const Rigid2d& initial_pose, const PointCloud& points, float min_score, float* score,
             Rigid2d* pose_estimate) const;
  // The same within a window of +-linear_window (m) and +-angular_window (rad).
  bool MatchInWindow(const Rigid2d& initial_pose, const PointCloud& points, double linear_window,
                     double angular_window, float min_score, float* score, Rigid2d* pose_estimate) const;

  // The same search with explicit parameters; exhaustive = true scores every
  // full-resolution candidate (the reference for tests).
  bool MatchWithSearchParameters(SearchParameters parameters, const Rigid2d& initial_pose,
                                 const PointCloud& points, float min_score, bool exhaustive, float* score,
                                 Rigid2d* pose_estimate) const;

  size_t memory_bytes() const { return stack_.memory_bytes(); }

 private:
  std::vector<Candidate2D> ComputeLowestResolutionCandidates(const std::vector<DiscreteScan2D>& scans,
                                                             const SearchParameters& parameters) const;
  void ScoreCandidates(const PrecomputationGrid2D& grid, const std::vector<DiscreteScan2D>& scans,
                       std::vector<Candidate2D>* candidates) const;
  Candidate2D BranchAndBound(const std::vector<DiscreteScan2D>& scans, const SearchParameters& parameters,
                             const std::vector<Candidate2D>& candidates, int depth, float min_score) const;

  FastCorrelativeScanMatcherOptions options_;
  MapLimits limits_;
  PrecomputationGridStack2D stack_;
};

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_FAST_CORRELATIVE_SCAN_MATCHER_2D_H_
