// Slam2D: the whole 2D SLAM, local and global, behind one object (Cartographer's
// MapBuilder + TrajectoryBuilder for one planar trajectory). Used online by the robot
// (one AddScan per lidar scan, inside the 50 ms tick) and offline on logs (carmen_slam).
//
// Frames: `tracking` is the robot base (x forward, y left); the scan's mount pose maps
// the laser frame into it. `local` is the frame of local SLAM, where the tracking frame
// starts at the identity. `global` (the map frame) is where the pose graph puts nodes;
// it equals `initial_pose * local` until the first optimisation. With no absolute data
// the map frame starts at the robot's start pose (initial_pose = identity). With
// absolute fixes (GPS position, compass yaw) the graph is anchored by their priors and
// the map frame is their world frame; pass the first fix as initial_pose.
//
// Per scan: (1) odometry (a pose, or a delta accumulated into one) and optional yaw
// predict the pose; (2) local SLAM matches the scan into the active submaps; (3) if the
// motion filter (or a position fix) inserts it, the pose graph adds a node with its
// priors, runs a bounded number of loop-closure searches, and optimises when due.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_SLAM_2D_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_SLAM_2D_H_

#include <optional>
#include <vector>

#include "server/autonomy/io/robot_io.h"
#include "server/autonomy/slam/local_trajectory_builder_2d.h"
#include "server/autonomy/slam/map_renderer_2d.h"
#include "server/autonomy/slam/pose_graph_2d.h"
#include "server/autonomy/slam/rigid2d.h"

namespace youbot::autonomy::slam {

struct SlamOptions {
  LocalTrajectoryBuilderOptions local;
  PoseGraphOptions pose_graph;
  bool use_yaw_priors = true;        // an input yaw also becomes a prior on the node
  double yaw_prior_sigma = 0.01;     // rad
  double position_fix_sigma = 0.05;  // m
};

struct SlamInput {
  double time = 0.0;                           // s
  LidarScan scan;                              // any angle_min / increment / range_max / mount
  std::optional<Rigid2d> odometry;             // odometry pose at `time`, any fixed frame
  std::optional<Rigid2d> odometry_delta;       // or: the motion since the previous input
  std::optional<double> yaw;                   // absolute yaw at `time` (IMU / compass), rad
  std::optional<Eigen::Vector2d> position_fix; // absolute position at `time` (GPS), m
};

struct SlamUpdate {
  bool inserted = false;  // became a pose-graph node
  int node_id = -1;
  Rigid2d local_pose;
  Rigid2d global_pose;
  double score = 0.0;     // local match quality, mean grid probability
  bool optimized = false; // this call optimised the pose graph
  double local_ms = 0.0;  // wall time of local SLAM
  double global_ms = 0.0; // wall time of the pose graph (searches, optimisation)
};

// A node and where it stood when an estimate was hung on it (Slam2D::MotionSince).
struct NodeAnchor {
  size_t node = 0;
  Rigid2d pose;  // global, then
};

struct TrajectoryPose {
  double time = 0.0;
  Rigid2d pose;  // global
};

class Slam2D {
 public:
  explicit Slam2D(const SlamOptions& options = {}, const Rigid2d& initial_pose = Rigid2d::Identity());

  SlamUpdate AddScan(const SlamInput& input);

  // The best global pose at the last scan.
  Rigid2d global_pose() const { return pose_graph_.local_to_global() * last_local_pose_; }
  // The global pose at `time` from odometry since the last scan (for ticks without scan).
  Rigid2d EstimateGlobalPose(double time, const std::optional<Rigid2d>& odometry,
                             std::optional<double> yaw = std::nullopt) const;

  // Optimised node poses, in order.
  std::vector<TrajectoryPose> Trajectory() const;
  // The newest node as it stands now; none before the first.
  std::optional<NodeAnchor> NewestNode() const;
  // The motion the optimisations have applied to the anchor's node since: what was
  // estimated at p beside it (a landmark seen from there) lies at MotionSince(anchor) * p.
  Rigid2d MotionSince(const NodeAnchor& anchor) const;
  // The global map from the optimised nodes.
  OccupancyGrid2D RenderMap(const MapRenderOptions& options = {}) const {
    return RenderOccupancyGrid(pose_graph_.nodes(), options);
  }
  // Runs every pending loop-closure search and a final optimisation.
  void Finish() { pose_graph_.RunFinalOptimization(); }

  const PoseGraph2D& pose_graph() const { return pose_graph_; }
  PoseGraph2D& mutable_pose_graph() { return pose_graph_; }
  const LocalTrajectoryBuilder2D& local_trajectory_builder() const { return local_; }
  const SlamOptions& options() const { return options_; }

 private:
  SlamOptions options_;
  LocalTrajectoryBuilder2D local_;
  PoseGraph2D pose_graph_;
  std::optional<Rigid2d> accumulated_odometry_;
  Rigid2d last_local_pose_;
};

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_SLAM_2D_H_
