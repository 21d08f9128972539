// Depth clouds in the map frame: stitching scans taken at several pan angles (and, if the
// robot moved, several poses), with range, self and voxel filtering.
//
// DepthCloud points are already in the base frame (the sim applies the pan); stitching
// only moves them into the map frame with the robot pose each scan was taken at.
#ifndef YOUBOT_SERVER_AUTONOMY_PERCEPTION_DEPTH_CLOUD_H_
#define YOUBOT_SERVER_AUTONOMY_PERCEPTION_DEPTH_CLOUD_H_

#include <span>
#include <vector>

#include <Eigen/Core>

#include "server/autonomy/io/robot_io.h"

namespace youbot::autonomy::perception {

// A scan with the robot pose (x, y, yaw in the map frame) it was taken at.
struct PosedCloud {
  DepthCloud cloud;
  Eigen::Vector3d robot_pose = Eigen::Vector3d::Zero();
};

struct StitchOptions {
  double min_range = 0.05;   // m from the sensor
  double max_range = 4.9;    // m; the sensor reports "no hit" at 5 m
  bool remove_robot = true;  // drop points inside the robot's own box (base frame)
  double robot_half_length = 0.32;  // m, |x| bound of that box
  double robot_half_width = 0.21;   // m, |y| bound
  double robot_height = 0.7;        // m, z bound
  double voxel = 0.0;        // m; > 0 keeps one point (the mean) per voxel
};

// Points in the map frame, each tagged with the scan it came from.
struct MapCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<int> source;                 // index into viewpoints, per point
  std::vector<Eigen::Vector3d> viewpoints; // sensor origin of each scan, map frame
};

// Base-frame point -> map frame, for a robot at pose (x, y, yaw).
Eigen::Vector3d BaseToMap(const Eigen::Vector3d& robot_pose, const Eigen::Vector3d& p);
// Map-frame point -> base frame.
Eigen::Vector3d MapToBase(const Eigen::Vector3d& robot_pose, const Eigen::Vector3d& p);

MapCloud StitchClouds(std::span<const PosedCloud> clouds, const StitchOptions& options = {});

// Indices of the points within `radius` (xy) of `center` with z in [z_min, z_max].
std::vector<int> CropCylinder(std::span<const Eigen::Vector3d> points, const Eigen::Vector2d& center,
                              double radius, double z_min, double z_max);

}  // namespace youbot::autonomy::perception

#endif  // YOUBOT_SERVER_AUTONOMY_PERCEPTION_DEPTH_CLOUD_H_
