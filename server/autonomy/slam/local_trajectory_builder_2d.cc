#include "server/autonomy/slam/local_trajectory_builder_2d.h"

namespace youbot::autonomy::slam {

LocalTrajectoryBuilder2D::LocalTrajectoryBuilder2D(const LocalTrajectoryBuilderOptions& options)
    : options_(options),
      active_submaps_(options.submaps),
      motion_filter_(options.motion_filter),
      real_time_matcher_(options.real_time_correlative_scan_matcher),
      gauss_newton_matcher_(options.gauss_newton_scan_matcher) {}

LocalMatchingResult LocalTrajectoryBuilder2D::AddRangeData(double time, const RangeData& range_data,
                                                           const std::optional<Rigid2d>& odometry,
                                                           std::optional<double> yaw, bool force_insert) {
  LocalMatchingResult result;
  result.time = time;
  RangeData filtered{range_data.origin, VoxelFilter(range_data.returns, options_.voxel_filter_size),
                     VoxelFilter(range_data.misses, options_.voxel_filter_size)};
  auto matching_points =
      std::make_shared<const PointCloud>(AdaptiveVoxelFilter(filtered.returns, options_.adaptive_voxel_filter));

  const Rigid2d prediction = extrapolator_.Predict(time, odometry, yaw);
  result.predicted_pose = prediction;
  Rigid2d pose = prediction;
  const auto submaps = active_submaps_.submaps();
  if (!submaps.empty() && !matching_points->empty()) {
    const ProbabilityGrid& grid = submaps.front()->grid();
    Rigid2d initial = prediction;
    if (options_.use_online_correlative_scan_matching) {
      real_time_matcher_.Match(prediction, *matching_points, grid, &initial);
    }
    ScanMatchSummary summary;
    gauss_newton_matcher_.Match(prediction.translation(), initial, *matching_points, grid, &pose, &summary);
    result.score = summary.mean_probability;
  }
  result.local_pose = pose;
  extrapolator_.AddPose(time, pose, odometry, yaw);

  const bool similar = motion_filter_.IsSimilar(time, pose);
  if (similar && !force_insert) return result;
  result.inserted = true;
  result.insertion_submaps = active_submaps_.InsertRangeData(TransformRangeData(filtered, pose));
  result.range_data = std::make_shared<const RangeData>(std::move(filtered));
  result.matching_points = std::move(matching_points);
  return result;
}

}  // namespace youbot::autonomy::slam
