// SlamLocalizer: the pose in the map frame for the modes without continuous GPS, from
// wheel odometry, the lidar and whatever absolute data the mode allows, through the 2D
// SLAM of server/autonomy/slam (local scan-to-submap matching, loop closure by branch
// and bound, sparse pose graph; Hess et al. 2016).
//
//   kNone        odometry + scan matching + loop closure. The map frame is the start
//                pose (the first node sits at the identity and fixes the gauge).
//   kGpsPeriodic the yaw of every tick becomes a prior on each node and the predictor's
//                heading; a position fix (once a minute) becomes a position prior and
//                forces a node, and the graph is optimised: the past trajectory moves,
//                the map is re-rendered. The map frame is the first GPS pose.
//
// Per tick: (1) the odometry pose (integrated every tick by MecanumOdometry) goes to
// Slam2D with the scan; ticks without a scan extrapolate from odometry; (2) when an
// optimisation moved the current pose, the jump is not reported at once: the reported
// pose carries the old-minus-new offset, which decays with time constant
// `smoothing_time`, so the pose never jumps; (3) the covariance is a model: sigma grows
// with the distance since the last absolute anchor (a loop closure in kNone, a fix in
// kGpsPeriodic) at `drift_per_metre` (`drift_per_metre_with_gps_yaw` in kGpsPeriodic),
// from `base_sigma`; the yaw sigma is the GPS one
// when the yaw is measured.
//
// Map re-rendering (MapRebuild): every node keeps its raw scan; when the optimised
// nodes moved by more than `rerender_threshold` since the map was drawn, a fresh
// Mapper is filled from the nodes' scans at their optimised poses, `rerender_scans_per_tick`
// scans per tick so that no tick exceeds its budget, and then replaces the live one.
#ifndef YOUBOT_SERVER_AUTONOMY_LOCALIZATION_SLAM_LOCALIZER_H_
#define YOUBOT_SERVER_AUTONOMY_LOCALIZATION_SLAM_LOCALIZER_H_

#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "server/autonomy/autonomy.h"
#include "server/autonomy/io/robot_io.h"
#include "server/autonomy/mapping/mapper.h"

namespace youbot::autonomy::slam {
class Slam2D;
}

namespace youbot::autonomy::localization {

struct SlamLocalizerOptions {
  // Slam2D options as JSON (server/autonomy/slam/slam_options.h), over the robot defaults.
  nlohmann::json slam = nlohmann::json::object();
  double smoothing_time = 1.0;      // s, decay of a correction in the reported pose
  double base_sigma = 0.01;         // m
  double drift_per_metre = 0.01;    // m/m since the last anchor (kNone)
  // m/m since the last fix in kGpsPeriodic, where the GPS yaw keeps the heading (tables
  // bench, 11 houses: position error over sigma p95 0.87; 0.69 with 0.01 on three houses;
  // a consistent 2D sigma gives 2.45, and base_sigma keeps a 1 cm floor)
  double drift_per_metre_with_gps_yaw = 0.003;
  double yaw_sigma_per_metre = 0.002;  // rad/m since the last anchor (kNone)
  double rerender_threshold = 0.02;    // m, largest node move that triggers a re-render
  int rerender_scans_per_tick = 2;
  double gps_yaw_sigma = 0.005;     // rad
  double gps_position_sigma = 0.01; // m
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SlamLocalizerOptions, slam, smoothing_time, base_sigma,
                                                drift_per_metre, drift_per_metre_with_gps_yaw, yaw_sigma_per_metre,
                                                rerender_threshold, rerender_scans_per_tick, gps_yaw_sigma,
                                                gps_position_sigma)

// The robot-side Slam2D options (5 m Hokuyo, 50 ms ticks), before JSON overrides.
nlohmann::json RobotSlamDefaults();

// A pose-graph node and where it stood (map frame) when an estimate was hung on it.
struct NodeAnchor {
  size_t node = 0;
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();  // x, y, yaw
};

struct SlamTickStats {
  bool scan = false;       // a scan went through local SLAM
  bool optimized = false;  // the pose graph was optimised this tick
  double local_ms = 0.0;
  double global_ms = 0.0;
};

class SlamLocalizer {
 public:
  SlamLocalizer(LocalizationMode mode, const SlamLocalizerOptions& options);
  ~SlamLocalizer();
  SlamLocalizer(const SlamLocalizer&) = delete;
  SlamLocalizer& operator=(const SlamLocalizer&) = delete;

  // odometry_pose: MecanumOdometry's pose after this tick's update; distance: its
  // distance travelled. map_in_world: the map frame in the world frame (GPS modes).
  void Update(const SensorFrame& sensors, const Eigen::Vector3d& odometry_pose, double distance,
              const std::optional<Eigen::Vector3d>& map_in_world);

  const PoseEstimate& estimate() const { return estimate_; }
  const SlamTickStats& last_tick() const { return last_tick_; }
  const slam::Slam2D& slam() const { return *slam_; }

  // Advances a pending map re-render by a bounded slice. Returns true when `mapper`
  // was replaced by a map drawn from the optimised poses.
  bool StepRerender(mapping::Mapper* mapper);
  int num_rerenders() const { return num_rerenders_; }

  // The newest node as it stands now; none before the first. What is estimated from the
  // current pose (a table seen with the depth sensor) hangs on it and moves with it.
  std::optional<NodeAnchor> NewestNode() const;
  // The rigid motion (map frame) the optimisations have applied to the anchor's node
  // since: a point p estimated beside the anchor now lies at TransformPoint(motion, p).
  Eigen::Vector3d MotionSince(const NodeAnchor& anchor) const;
  // Pose-graph optimisations so far: node poses change only with them.
  int num_optimizations() const;

  // Optimised node poses (map frame) with their times, for evaluation.
  std::vector<std::pair<double, Eigen::Vector3d>> Trajectory() const;

 private:
  struct Rebuild;

  LocalizationMode mode_;
  SlamLocalizerOptions options_;
  std::unique_ptr<slam::Slam2D> slam_;
  std::vector<LidarScan> node_scans_;          // the raw scan of every node
  std::vector<Eigen::Vector3d> rendered_poses_;  // node poses the live map was drawn with
  std::unique_ptr<Rebuild> rebuild_;
  PoseEstimate estimate_;
  SlamTickStats last_tick_;
  Eigen::Vector3d offset_ = Eigen::Vector3d::Zero();  // reported - best, decaying
  double last_time_ = 0.0;
  double anchor_distance_ = 0.0;  // odometry distance at the last anchor
  int seen_loop_closures_ = 0;
  int num_rerenders_ = 0;
  bool started_ = false;
};

}  // namespace youbot::autonomy::localization

#endif  // YOUBOT_SERVER_AUTONOMY_LOCALIZATION_SLAM_LOCALIZER_H_
