// Runs Slam2D, the same code as on the robot, over a CARMEN log, and returns the pose of
// every FLASER scan (for the relation metric) beside the log's own odometry (the
// dead-reckoning baseline). A scan that did not become a node takes the optimised pose
// of the last node before it, composed with their relative local pose.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_CARMEN_RUNNER_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_CARMEN_RUNNER_H_

#include <cstdint>
#include <vector>

#include "server/autonomy/slam/carmen_log.h"
#include "server/autonomy/slam/map_renderer_2d.h"
#include "server/autonomy/slam/pose_graph_2d.h"
#include "server/autonomy/slam/relation_metrics.h"
#include "server/autonomy/slam/slam_2d.h"

namespace youbot::autonomy::slam {

// The options for the 180-beam, 1-deg CARMEN logs, offline: SlamOptions' defaults with
// the loop-closure search changed (carmen_runner.cc; the robot's own defaults are
// RobotSlamDefaults in ../localization/slam_localizer.cc and are not these).
// max_range: the clip of CarmenRunOptions (m, 0 = the full data).
SlamOptions DefaultCarmenSlamOptions(double max_range = 0.0);

struct CarmenRunOptions {
  SlamOptions slam = DefaultCarmenSlamOptions();  // for clipped runs: DefaultCarmenSlamOptions(max_range)
  // m; clip every range here (readings beyond become no-hit). 0 = the full data.
  double max_range = 0.0;
  // m; the logs' "no return" readings (intel 81.83, aces 50.00) are at or above this.
  double sensor_range_max = 49.0;
  size_t max_scans = 0;  // 0 = all
  bool use_odometry = true;
  size_t progress_every = 0;  // scans; print a progress line to stderr this often (0 = never)
  bool render_map = false;  // also render the global map from the optimised nodes
  MapRenderOptions map;
};

// An accepted loop closure after the final optimisation: what it measured and what the
// optimised poses give (their difference is the residual the robust loss saw).
struct CarmenLoopClosure {
  int node_id = 0;
  double node_time = 0.0;  // s, log time
  int submap_id = 0;
  double submap_first_time = 0.0;  // s, the first and last node inserted into the submap
  double submap_last_time = 0.0;
  float score = 0.0f;
  Rigid2d measured;   // node in the submap frame
  Rigid2d optimized;  // the same from the optimised poses
};

struct CarmenRunResult {
  std::vector<int64_t> timestamps_us;  // per FLASER scan
  TimedTrajectory slam;                // optimised, per scan
  TimedTrajectory odometry;            // the log's odometry, per scan
  std::vector<double> scan_ms;         // wall time of each AddScan
  std::vector<double> scan_cpu_ms;     // thread CPU time of each AddScan (the machine may be shared)
  double total_cpu_seconds = 0.0;      // thread CPU time of the whole run
  double local_ms = 0.0;               // summed over the scans: local SLAM
  double global_ms = 0.0;              // summed over the scans: the pose graph (searches, optimisation)
  PoseGraphStatistics statistics_before_final;  // before Finish (searches still queued)
  std::vector<double> optimization_ms; // wall time of each optimisation
  double total_seconds = 0.0;          // wall time of the whole run, final optimisation included
  double final_optimization_ms = 0.0;
  PoseGraphStatistics statistics;
  std::vector<TrajectoryPose> nodes;
  std::vector<CarmenLoopClosure> loop_closures;
  OccupancyGrid2D map;  // when render_map
};

CarmenRunResult RunSlamOnCarmenLog(const CarmenLog& log, const CarmenRunOptions& options);

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_CARMEN_RUNNER_H_
