// Range data: one lidar scan as points in a planar frame, as Cartographer's
// sensor::RangeData. `returns` are beam end points that hit something; `misses` are
// the ends of beams that saw nothing within range, clipped to the "missing data ray
// length": the space along them is free, their end is not an obstacle.
//
// Also the filters of the front end (Cartographer's sensor/internal/voxel_filter):
// a voxel filter, and the adaptive voxel filter that picks the coarsest voxel size that
// still keeps a minimum number of points for scan matching.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_RANGE_DATA_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_RANGE_DATA_H_

#include <vector>

#include <Eigen/Core>

#include "server/autonomy/io/robot_io.h"
#include "server/autonomy/slam/rigid2d.h"

namespace youbot::autonomy::slam {

using PointCloud = std::vector<Eigen::Vector2f>;

struct RangeData {
  Eigen::Vector2f origin = Eigen::Vector2f::Zero();
  PointCloud returns;
  PointCloud misses;
};

PointCloud TransformPointCloud(const PointCloud& points, const Rigid2d& transform);
RangeData TransformRangeData(const RangeData& range_data, const Rigid2d& transform);

// How a LidarScan becomes RangeData.
struct RangeDataOptions {
  double min_range = 0.05;  // m; shorter readings are dropped (the robot itself, noise)
  // m; readings >= min(max_range, scan.range_max) are "no hit". 0 = use scan.range_max.
  double max_range = 0.0;
  // m; a no-hit beam marks free space up to this length (never beyond the range limit).
  double missing_data_ray_length = 5.0;
};

// Converts a scan into range data in the tracking (base) frame, through scan.mount.
// Non-finite readings are dropped.
RangeData ScanToRangeData(const LidarScan& scan, const RangeDataOptions& options);

// Keeps one point (the first) per square voxel of side `resolution`.
PointCloud VoxelFilter(const PointCloud& points, double resolution);

struct AdaptiveVoxelFilterOptions {
  double max_length = 0.5;  // m, the coarsest voxel tried
  int min_num_points = 200; // keep at least this many points, when there are as many
  double max_range = 50.0;  // m, points farther than this from the origin are dropped
};

// Cartographer's adaptive voxel filter: the largest voxel size <= max_length that keeps
// at least min_num_points (found by bisection).
PointCloud AdaptiveVoxelFilter(const PointCloud& points, const AdaptiveVoxelFilterOptions& options);

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_RANGE_DATA_H_
