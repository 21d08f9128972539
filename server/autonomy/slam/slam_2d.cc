#include "server/autonomy/slam/slam_2d.h"

#include <chrono>

namespace youbot::autonomy::slam {
namespace {

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

Slam2D::Slam2D(const SlamOptions& options, const Rigid2d& initial_pose)
    : options_(options), local_(options.local), pose_graph_(options.pose_graph, initial_pose) {}

SlamUpdate Slam2D::AddScan(const SlamInput& input) {
  SlamUpdate update;
  const auto start = std::chrono::steady_clock::now();
  std::optional<Rigid2d> odometry = input.odometry;
  if (!odometry && input.odometry_delta) {
    accumulated_odometry_ = accumulated_odometry_.value_or(Rigid2d::Identity()) * (*input.odometry_delta);
    odometry = accumulated_odometry_;
  }
  const RangeData range_data = ScanToRangeData(input.scan, options_.local.range_data);
  const LocalMatchingResult result =
      local_.AddRangeData(input.time, range_data, odometry, input.yaw, input.position_fix.has_value());
  last_local_pose_ = result.local_pose;
  update.local_pose = result.local_pose;
  update.score = result.score;
  update.local_ms = MillisecondsSince(start);

  if (result.inserted) {
    const auto global_start = std::chrono::steady_clock::now();
    update.inserted = true;
    update.node_id = pose_graph_.AddNode(result, odometry);
    update.optimized = pose_graph_.optimized_last_call();
    if (input.yaw && options_.use_yaw_priors) {
      pose_graph_.AddYawPrior(update.node_id, *input.yaw, options_.yaw_prior_sigma);
    }
    if (input.position_fix) {
      pose_graph_.AddPositionPrior(update.node_id, *input.position_fix, options_.position_fix_sigma);
      update.optimized = update.optimized || pose_graph_.optimized_last_call();
    }
    update.global_ms = MillisecondsSince(global_start);
  } else {
    const auto global_start = std::chrono::steady_clock::now();
    pose_graph_.AddScanWithoutNode();
    update.global_ms = MillisecondsSince(global_start);
  }
  update.global_pose = global_pose();
  return update;
}

Rigid2d Slam2D::EstimateGlobalPose(double time, const std::optional<Rigid2d>& odometry,
                                   std::optional<double> yaw) const {
  return pose_graph_.local_to_global() * local_.PredictLocalPose(time, odometry, yaw);
}

std::vector<TrajectoryPose> Slam2D::Trajectory() const {
  std::vector<TrajectoryPose> out;
  out.reserve(pose_graph_.nodes().size());
  for (const PoseGraphNode& node : pose_graph_.nodes()) out.push_back({node.time, node.global_pose});
  return out;
}

std::optional<NodeAnchor> Slam2D::NewestNode() const {
  if (pose_graph_.nodes().empty()) return std::nullopt;
  return NodeAnchor{pose_graph_.nodes().size() - 1, pose_graph_.nodes().back().global_pose};
}

Rigid2d Slam2D::MotionSince(const NodeAnchor& anchor) const {
  if (anchor.node >= pose_graph_.nodes().size()) return Rigid2d::Identity();
  return pose_graph_.nodes()[anchor.node].global_pose * anchor.pose.inverse();
}

}  // namespace youbot::autonomy::slam
