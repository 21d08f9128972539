// LocalTrajectoryBuilder2D: local SLAM, scan-to-submap matching into overlapping submaps,
// as Cartographer's mapping/internal/2d/local_trajectory_builder_2d.h (Hess et al. 2016,
// section IV).
//
// For each scan: (1) convert to range data in the tracking frame; no-hit beams become
// free-space rays of the missing-data length; (2) voxel filter (for insertion) and
// adaptive voxel filter (for matching); (3) predict the pose from odometry / yaw
// (PoseExtrapolator2D); (4) optionally, real-time correlative search (Olson 2009) around
// the prediction; (5) Gauss-Newton refinement on the interpolated older active submap,
// regularised toward the prediction; (6) if the motion filter lets it through, insert the
// scan into both active submaps and hand it to the pose graph as a node.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_LOCAL_TRAJECTORY_BUILDER_2D_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_LOCAL_TRAJECTORY_BUILDER_2D_H_

#include <memory>
#include <optional>
#include <vector>

#include "server/autonomy/slam/gauss_newton_scan_matcher_2d.h"
#include "server/autonomy/slam/motion_filter.h"
#include "server/autonomy/slam/pose_extrapolator_2d.h"
#include "server/autonomy/slam/range_data.h"
#include "server/autonomy/slam/real_time_correlative_scan_matcher_2d.h"
#include "server/autonomy/slam/submap_2d.h"

namespace youbot::autonomy::slam {

struct LocalTrajectoryBuilderOptions {
  RangeDataOptions range_data;
  double voxel_filter_size = 0.025;  // m, for insertion into submaps
  AdaptiveVoxelFilterOptions adaptive_voxel_filter{0.5, 200, 50.0};  // points for local matching
  bool use_online_correlative_scan_matching = true;
  RealTimeCorrelativeScanMatcherOptions real_time_correlative_scan_matcher;
  GaussNewtonScanMatcherOptions gauss_newton_scan_matcher;
  MotionFilterOptions motion_filter;
  SubmapsOptions submaps;
};

struct LocalMatchingResult {
  double time = 0.0;
  Rigid2d local_pose;       // the tracking frame in the local frame
  Rigid2d predicted_pose;   // the prior of the match
  double score = 0.0;       // mean grid probability at the matched pose (0 before a map exists)
  bool inserted = false;    // passed the motion filter and went into the submaps
  // Set when inserted: the data of the new pose-graph node.
  std::shared_ptr<const RangeData> range_data;   // tracking frame, voxel filtered
  std::shared_ptr<const PointCloud> matching_points;  // tracking frame, adaptive-filtered returns
  std::vector<std::shared_ptr<const Submap2D>> insertion_submaps;  // older first
};

class LocalTrajectoryBuilder2D {
 public:
  explicit LocalTrajectoryBuilder2D(const LocalTrajectoryBuilderOptions& options = {});

  // range_data in the tracking frame. odometry: the odometry pose at `time` (any fixed
  // odometry frame); yaw: an absolute yaw at `time`. force_insert bypasses the motion filter.
  LocalMatchingResult AddRangeData(double time, const RangeData& range_data,
                                   const std::optional<Rigid2d>& odometry, std::optional<double> yaw,
                                   bool force_insert = false);

  // The local pose predicted for `time` (for poses between scans).
  Rigid2d PredictLocalPose(double time, const std::optional<Rigid2d>& odometry, std::optional<double> yaw) const {
    return extrapolator_.Predict(time, odometry, yaw);
  }

  const ActiveSubmaps2D& active_submaps() const { return active_submaps_; }

 private:
  LocalTrajectoryBuilderOptions options_;
  ActiveSubmaps2D active_submaps_;
  MotionFilter motion_filter_;
  PoseExtrapolator2D extrapolator_;
  RealTimeCorrelativeScanMatcher2D real_time_matcher_;
  GaussNewtonScanMatcher2D gauss_newton_matcher_;
};

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_LOCAL_TRAJECTORY_BUILDER_2D_H_
