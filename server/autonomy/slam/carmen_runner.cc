#include "server/autonomy/slam/carmen_runner.h"

#include <chrono>
#include <cstdio>
#include <ctime>

namespace youbot::autonomy::slam {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Thread CPU time, ms.
double CpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

}  // namespace

SlamOptions DefaultCarmenSlamOptions(double max_range) {
  SlamOptions options;
  PoseGraphOptions& graph = options.pose_graph;
  // Offline, no tick to keep short: every queued search runs when its node or submap
  // arrives, so each closure is searched from an estimate the earlier ones corrected.
  graph.max_searches_per_node = 0;
  // Keep every submap's branch-and-bound grids: with all searches of a node at once
  // (one per finished submap in range) a 12-submap cache missed on 13576 of 34394 intel
  // searches, and building the grids took 484 of 828 s.
  graph.constraint_builder.max_cached_submaps = 100000;
  // A long loop ends metres off (aces: 2.2 m after about 1000 s of driving); the window
  // must hold it, and the gate must count the drift along the loop, not to a recent tie;
  // each search is narrowed to what the gate would accept from it.
  graph.constraint_builder.fast_correlative_scan_matcher.linear_search_window = 5.0;
  graph.constraint_builder.fast_correlative_scan_matcher.branch_and_bound_depth = 7;
  graph.gate_distance_through_graph = true;
  graph.gate_bounds_search_window = true;
  // The gate's heading floor 0.1 rad instead of 0.03: intel clipped to 5 m had a part of
  // the map turned 6-10 deg against the rest with 537 candidates rejected as implausible
  // (0.163 -> 0.020 m); on the full ranges both logs were the same to 0.2 mm. Aces at 5 m
  // lost (0.048 -> 0.100 m, a closure 2.5 m off let through; 0.06 did the same): README.
  graph.loop_closure_gate.rotation_floor = 0.1;
  // Clipped to 5 m, a scan in a corridor matches anywhere along it (aces at 5 m: a
  // closure 3.5 m off); a match must constrain the translation in both directions. On the
  // full ranges the check cost more than it saved (aces 0.042 -> 0.047 m, README).
  if (max_range > 0.0 && max_range <= 10.0) graph.constraint_builder.min_translation_information_ratio = 0.25;
  return options;
}

CarmenRunResult RunSlamOnCarmenLog(const CarmenLog& log, const CarmenRunOptions& options) {
  CarmenRunResult result;
  const auto start = Clock::now();
  const double cpu_start = CpuMs();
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
    const double scan_cpu_start = CpuMs();
    const SlamUpdate update = slam.AddScan(input);
    result.scan_ms.push_back(Ms(scan_start));
    result.scan_cpu_ms.push_back(CpuMs() - scan_cpu_start);
    result.local_ms += update.local_ms;
    result.global_ms += update.global_ms;
    if (slam.pose_graph().statistics().num_optimizations != optimizations_before) {
      result.optimization_ms.push_back(slam.pose_graph().statistics().last_optimization.wall_ms);
    }
    if (update.inserted) last_node = update.node_id;
    if (options.progress_every > 0 && (local_poses.size() + 1) % options.progress_every == 0) {
      const PoseGraphStatistics& s = slam.pose_graph().statistics();
      std::fprintf(stderr,
                   "scan %zu: nodes %d, submaps %d, searches %d, pending %zu, closures %d, optimisations %d "
                   "(%.1f s), CPU %.1f s, wall %.1f s\n",
                   local_poses.size() + 1, s.num_nodes, s.num_submaps, s.num_searches, s.pending_searches,
                   s.num_loop_closures, s.num_optimizations, s.total_optimization_ms * 1e-3,
                   (CpuMs() - cpu_start) * 1e-3, Ms(start) * 1e-3);
    }
    local_poses.push_back(update.local_pose);
    anchor_nodes.push_back(last_node);
    result.timestamps_us.push_back(scan.timestamp_us);
    result.odometry[scan.timestamp_us] = scan.odometry;
  }
  result.statistics_before_final = slam.pose_graph().statistics();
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
  const auto& submaps = slam.pose_graph().submaps();
  for (const PoseGraphConstraint& c : slam.pose_graph().constraints()) {
    if (c.tag != PoseGraphConstraint::Tag::kInterSubmap) continue;
    const PoseGraphSubmap& submap = submaps[c.submap_id];
    result.loop_closures.push_back({c.node_id, nodes[c.node_id].time, c.submap_id,
                                    nodes[submap.first_node].time, nodes[submap.last_node].time, c.score,
                                    c.relative_pose, submap.global_pose.inverse() * nodes[c.node_id].global_pose});
  }
  result.nodes = slam.Trajectory();
  if (options.render_map) result.map = slam.RenderMap(options.map);
  result.total_seconds = Ms(start) * 1e-3;
  result.total_cpu_seconds = (CpuMs() - cpu_start) * 1e-3;
  return result;
}

}  // namespace youbot::autonomy::slam
