#include "server/autonomy/slam/carmen_runner.h"

#include <chrono>

namespace youbot::autonomy::slam {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

SlamOptions DefaultCarmenSlamOptions() {
  SlamOptions options;
  return options;
}

CarmenRunResult RunSlamOnCarmenLog(const CarmenLog& log, const CarmenRunOptions& options) {
  CarmenRunResult result;
  const auto start = Clock::now();
  Slam2D slam(options.slam);
  const double range_max =
      options.max_range > 0.0 ? std::min(options.max_range, options.sensor_range_max) : options.sensor_range_max;
  // Per scan: its local pose and the last node at or before it.
  std::vector<Rigid2d> local_poses;
  std::vector<int> anchor_nodes;
  local_poses.reserve(log.scans.size());
  anchor_nodes.reserve(log.scans.size());
  int last_node = -1;
  for (const CarmenLaserScan& scan : log.scans) {
    SlamInput input;
    input.time = static_cast<double>(scan.timestamp_us) * 1e-6;
    input.scan = ToLidarScan(scan, range_max);
    if (options.use_odometry) input.odometry = scan.odometry;
    const int optimizations_before = slam.pose_graph().statistics().num_optimizations;
    const auto scan_start = Clock::now();
    const SlamUpdate update = slam.AddScan(input);
    result.scan_ms.push_back(Ms(scan_start));
    if (slam.pose_graph().statistics().num_optimizations != optimizations_before) {
      result.optimization_ms.push_back(slam.pose_graph().statistics().last_optimization.wall_ms);
    }
    if (update.inserted) last_node = update.node_id;
    local_poses.push_back(update.local_pose);
    anchor_nodes.push_back(last_node);
    result.timestamps_us.push_back(scan.timestamp_us);
    result.odometry[scan.timestamp_us] = scan.odometry;
  }
  const auto final_start = Clock::now();
  slam.Finish();
  result.final_optimization_ms = Ms(final_start);
  const auto& nodes = slam.pose_graph().nodes();
  for (size_t i = 0; i < log.scans.size(); ++i) {
    const int n = anchor_nodes[i];
    const Rigid2d pose = n < 0 ? local_poses[i]
                               : nodes[n].global_pose * (nodes[n].local_pose.inverse() * local_poses[i]);
    result.slam[result.timestamps_us[i]] = pose;
  }
  result.statistics = slam.pose_graph().statistics();
  result.nodes = slam.Trajectory();
  if (options.render_map) result.map = slam.RenderMap(options.map);
  result.total_seconds = Ms(start) * 1e-3;
  return result;
}

}  // namespace youbot::autonomy::slam
