// proto_convert: the one place where World, Scenario and Autonomy types become protos.
#ifndef YOUBOT_SERVER_RUNTIME_PROTO_CONVERT_H_
#define YOUBOT_SERVER_RUNTIME_PROTO_CONVERT_H_

#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "server/autonomy/autonomy.h"
#include "sim/scenario/scenario.h"
#include "sim/world/world.h"
#include "youbot/v1/dashboard.pb.h"
#include "youbot/v1/map.pb.h"
#include "youbot/v1/robot.pb.h"
#include "youbot/v1/simulation.pb.h"

namespace youbot::server {

v1::LocalizationMode ToProto(sim::LocalizationMode mode);
// nullopt for UNSPECIFIED and unknown values.
std::optional<sim::LocalizationMode> FromProto(v1::LocalizationMode mode);
autonomy::LocalizationMode ToAutonomy(sim::LocalizationMode mode);
v1::TableKind ToProto(sim::TableKind kind);
v1::ObjectShape ToProto(sim::ObjectShape shape);
v1::NoiseConfig ToProto(const sim::Noise& noise);

// (x, y, yaw) composition a * b and the angle wrapped into (-pi, pi].
Eigen::Vector3d ComposePose(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
double WrapAngle(double a);
void SetPose(v1::Pose2D* out, const Eigen::Vector3d& pose);

void ToProto(const sim::SceneDescription& scene, uint64_t reset_count, v1::SceneModel* out);
void ToProto(const sim::BodyPoses& poses, v1::BodyPoses* out);
void ToProto(const autonomy::LidarScan& scan, v1::LaserScan* out);
// The map with the pose estimate it was built with.
void ToProto(const autonomy::MapView& map, const autonomy::PoseEstimate& pose,
             v1::MapSnapshot* out);
// Ground truth. The estimate is carried into the world by the map frame's pose there
// (`map_in_world`, the autonomy's own when it knows it; else the scenario's start pose,
// where the map frame starts) before it is compared with `truth_at_estimate`, the true
// base pose at the instant the estimate was made (the sensors it was built from); that
// pose is also the reported robot_pose. The rest (time, objects, contacts) is `truth`'s.
void ToProto(const sim::GroundTruth& truth, const Eigen::Vector3d& truth_at_estimate,
             const sim::Scenario& scenario,
             const autonomy::PoseEstimate& estimate,
             const std::optional<Eigen::Vector3d>& map_in_world, v1::GroundTruth* out);

}  // namespace youbot::server

#endif  // YOUBOT_SERVER_RUNTIME_PROTO_CONVERT_H_
