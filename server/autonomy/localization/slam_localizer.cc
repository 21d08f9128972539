#include "server/autonomy/localization/slam_localizer.h"

#include <algorithm>
#include <cmath>

#include "server/autonomy/localization/pose_2d.h"
#include "server/autonomy/slam/slam_2d.h"
#include "server/autonomy/slam/slam_options.h"

namespace youbot::autonomy::localization {
namespace {

slam::Rigid2d ToRigid(const Eigen::Vector3d& v) { return slam::Rigid2d(v.x(), v.y(), v.z()); }
Eigen::Vector3d ToVector(const slam::Rigid2d& r) { return r.ToVector(); }

}  // namespace

nlohmann::json RobotSlamDefaults() {
  // 5 m Hokuyo at 20 Hz on a slow base: a node every 0.2 m or 3 deg. The odometry is
  // weighted by its calibration (localization/README.md: 0.03-0.06 % per metre, heading
  // 0.3 mrad per metre driven and 0.01 % per radian turned): between two nodes (0.2 m or
  // 0.05 rad) that is about 0.1 mm and 0.1 mrad, so both the local refinement's prior on
  // the odometry prediction (no online correlative search) and the pose graph's odometry
  // edges get 1 / sigma = 10000 (1/m, 1/rad); scan matching then corrects only what the
  // wheels get wrong beyond that (slip, a push). Measured in process (tables bench,
  // NONE, default house and seeds 1-5, two sensor-noise draws each, exploration aligned
  // ATE): mean 0.90 cm, worst 1.44 cm, against 2.24 / 5.09 cm with the earlier 100 / 20
  // prior and 10 / 20 edges, and 0.79 cm for the wheel odometry alone on the same runs
  // (slam/README.md, "Weighting the odometry by its calibration"). Submaps of 60 nodes;
  // two loop-closure searches per node (one loses closures), within +-0.2 rad (heading
  // drifts far less between revisits; a third of the cost of +-30 deg, the same
  // closures); loop closures weighted 20 / 40 (1/m, 1/rad): stiffer closures fought local
  // SLAM on the 15 x 15 m house with 3x slip. The searches of the newest node go first: the
  // queue grows to thousands of searches over an exploration, and in FIFO order the
  // current pose waited minutes for its closures.
  return nlohmann::json::parse(R"({
    "local": {
      "motion_filter": {"max_distance_meters": 0.2, "max_angle_radians": 0.05, "max_time_seconds": 5.0},
      "use_online_correlative_scan_matching": false,
      "real_time_correlative_scan_matcher": {"linear_search_window": 0.1, "angular_search_window": 0.1},
      "gauss_newton_scan_matcher": {"translation_weight": 10000.0, "rotation_weight": 10000.0},
      "submaps": {"num_range_data": 60}
    },
    "pose_graph": {"optimize_every_n_nodes": 60, "min_nodes_between_optimizations": 20,
                   "max_searches_per_node": 2, "new_node_searches_first": true,
                   "odometry_translation_weight": 10000.0, "odometry_rotation_weight": 10000.0,
                   "loop_closure_translation_weight": 20.0, "loop_closure_rotation_weight": 40.0,
                   "constraint_builder": {"fast_correlative_scan_matcher": {"angular_search_window": 0.2}}}
  })");
}

struct SlamLocalizer::Rebuild {
  explicit Rebuild(const mapping::MapperOptions& options) : mapper(options) {}
  mapping::Mapper mapper;
  size_t next = 0;
  std::vector<Eigen::Vector3d> poses;  // the poses it was drawn with
};

SlamLocalizer::SlamLocalizer(LocalizationMode mode, const SlamLocalizerOptions& options)
    : mode_(mode), options_(options) {
  slam::SlamOptions slam_options = slam::SlamOptionsFromJson(RobotSlamDefaults());
  slam_options = slam::SlamOptionsFromJson(options.slam, slam_options);
  slam_options.yaw_prior_sigma = options.gps_yaw_sigma;
  slam_options.position_fix_sigma = options.gps_position_sigma;
  slam_ = std::make_unique<slam::Slam2D>(slam_options);
}

SlamLocalizer::~SlamLocalizer() = default;

void SlamLocalizer::Update(const SensorFrame& sensors, const Eigen::Vector3d& odometry_pose, double distance,
                           const std::optional<Eigen::Vector3d>& map_in_world) {
  last_tick_ = {};
  const double dt = started_ ? std::max(0.0, sensors.time - last_time_) : 0.0;
  last_time_ = sensors.time;
  started_ = true;
  const bool gps_mode = mode_ == LocalizationMode::kGpsPeriodic && map_in_world.has_value();
  std::optional<double> yaw;
  std::optional<Eigen::Vector2d> fix;
  if (gps_mode) {
    if (sensors.gps.yaw) yaw = NormalizeAngle(*sensors.gps.yaw - map_in_world->z());
    if (sensors.gps.position) {
      fix = Between(*map_in_world, Eigen::Vector3d(sensors.gps.position->x(), sensors.gps.position->y(), 0.0))
                .head<2>();
    }
  }
  const Eigen::Vector3d before = ToVector(slam_->EstimateGlobalPose(sensors.time, ToRigid(odometry_pose), yaw));
  Eigen::Vector3d best = before;
  if (sensors.scan) {
    slam::SlamInput input;
    input.time = sensors.time;
    input.scan = *sensors.scan;
    input.odometry = ToRigid(odometry_pose);
    input.yaw = yaw;
    input.position_fix = fix;
    const slam::SlamUpdate update = slam_->AddScan(input);
    if (update.inserted) node_scans_.push_back(*sensors.scan);
    best = ToVector(update.global_pose);
    last_tick_ = {true, update.optimized, update.local_ms, update.global_ms};
  }
  // An optimisation that used new loop closures (or a fix) re-anchors the uncertainty.
  const int closures = slam_->pose_graph().statistics().num_loop_closures;
  if (fix || (last_tick_.optimized && closures > seen_loop_closures_)) {
    anchor_distance_ = distance;
    seen_loop_closures_ = closures;
  }

  // A correction moves `best` away from the prediction: report it gradually.
  if (last_tick_.optimized || fix) {
    const Eigen::Vector3d jump = best - before;
    offset_.head<2>() -= jump.head<2>();
    offset_.z() = NormalizeAngle(offset_.z() - NormalizeAngle(jump.z()));
  }
  const double decay = options_.smoothing_time > 0.0 ? std::exp(-dt / options_.smoothing_time) : 0.0;
  offset_ *= decay;
  estimate_.pose = best + offset_;
  estimate_.pose.z() = NormalizeAngle(estimate_.pose.z());
  estimate_.stamp = sensors.time;

  const double since = std::max(0.0, distance - anchor_distance_);
  const double drift =
      mode_ == LocalizationMode::kGpsPeriodic ? options_.drift_per_metre_with_gps_yaw : options_.drift_per_metre;
  const double sigma = options_.base_sigma + drift * since + offset_.head<2>().norm();
  double yaw_sigma = options_.gps_yaw_sigma;
  if (!yaw) yaw_sigma = 0.002 + options_.yaw_sigma_per_metre * since + std::abs(offset_.z());
  estimate_.covariance = Eigen::Vector3d(sigma * sigma, sigma * sigma, yaw_sigma * yaw_sigma).asDiagonal();

  // Re-render when the optimised nodes moved away from the poses the map was drawn with.
  if (last_tick_.optimized && !rebuild_) {
    const auto& nodes = slam_->pose_graph().nodes();
    double moved = 0.0;
    for (size_t i = 0; i < rendered_poses_.size() && i < nodes.size(); ++i) {
      moved = std::max(moved, (nodes[i].global_pose.translation() - rendered_poses_[i].head<2>()).norm());
    }
    if (moved > options_.rerender_threshold) rebuild_ = std::make_unique<Rebuild>(mapping::MapperOptions{});
  }
  // Nodes drawn live keep the pose they were inserted with.
  while (rendered_poses_.size() < node_scans_.size()) {
    rendered_poses_.push_back(ToVector(slam_->pose_graph().nodes()[rendered_poses_.size()].global_pose));
  }
}

bool SlamLocalizer::StepRerender(mapping::Mapper* mapper) {
  if (!rebuild_) return false;
  if (rebuild_->next == 0) rebuild_->mapper = mapping::Mapper(mapper->options());
  const auto& nodes = slam_->pose_graph().nodes();
  const int budget = std::max(1, options_.rerender_scans_per_tick);
  for (int k = 0; k < budget && rebuild_->next < node_scans_.size(); ++k, ++rebuild_->next) {
    const Eigen::Vector3d pose = ToVector(nodes[rebuild_->next].global_pose);
    rebuild_->mapper.ClearFootprint(pose);
    rebuild_->mapper.Insert(node_scans_[rebuild_->next], pose);
    rebuild_->poses.push_back(pose);
  }
  if (rebuild_->next < node_scans_.size()) return false;
  *mapper = std::move(rebuild_->mapper);
  rendered_poses_ = std::move(rebuild_->poses);
  rebuild_.reset();
  ++num_rerenders_;
  return true;
}

std::optional<NodeAnchor> SlamLocalizer::NewestNode() const {
  const std::optional<slam::NodeAnchor> newest = slam_->NewestNode();
  if (!newest) return std::nullopt;
  return NodeAnchor{newest->node, ToVector(newest->pose)};
}

Eigen::Vector3d SlamLocalizer::MotionSince(const NodeAnchor& anchor) const {
  return ToVector(slam_->MotionSince({anchor.node, ToRigid(anchor.pose)}));
}

int SlamLocalizer::num_optimizations() const { return slam_->pose_graph().statistics().num_optimizations; }

std::vector<std::pair<double, Eigen::Vector3d>> SlamLocalizer::Trajectory() const {
  std::vector<std::pair<double, Eigen::Vector3d>> out;
  for (const auto& node : slam_->pose_graph().nodes()) out.emplace_back(node.time, ToVector(node.global_pose));
  return out;
}

}  // namespace youbot::autonomy::localization
