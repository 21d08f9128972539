#include "server/runtime/proto_convert.h"

#include <algorithm>
#include <cmath>

namespace youbot::server {

v1::LocalizationMode ToProto(sim::LocalizationMode mode) {
  switch (mode) {
    case sim::LocalizationMode::kGpsAlways: return v1::GPS_ALWAYS;
    case sim::LocalizationMode::kGpsPeriodic: return v1::GPS_PERIODIC;
    case sim::LocalizationMode::kNone: return v1::NONE;
  }
  return v1::LOCALIZATION_MODE_UNSPECIFIED;
}

std::optional<sim::LocalizationMode> FromProto(v1::LocalizationMode mode) {
  switch (mode) {
    case v1::GPS_ALWAYS: return sim::LocalizationMode::kGpsAlways;
    case v1::GPS_PERIODIC: return sim::LocalizationMode::kGpsPeriodic;
    case v1::NONE: return sim::LocalizationMode::kNone;
    default: return std::nullopt;
  }
}

autonomy::LocalizationMode ToAutonomy(sim::LocalizationMode mode) {
  switch (mode) {
    case sim::LocalizationMode::kGpsAlways: return autonomy::LocalizationMode::kGpsAlways;
    case sim::LocalizationMode::kGpsPeriodic: return autonomy::LocalizationMode::kGpsPeriodic;
    case sim::LocalizationMode::kNone: return autonomy::LocalizationMode::kNone;
  }
  return autonomy::LocalizationMode::kGpsAlways;
}

v1::TableKind ToProto(sim::TableKind kind) {
  switch (kind) {
    case sim::TableKind::kEmpty: return v1::EMPTY;
    case sim::TableKind::kEasy: return v1::EASY;
    case sim::TableKind::kHard: return v1::HARD;
  }
  return v1::TABLE_KIND_UNSPECIFIED;
}

v1::ObjectShape ToProto(sim::ObjectShape shape) {
  return shape == sim::ObjectShape::kBox ? v1::BOX : v1::CYLINDER;
}

v1::NoiseConfig ToProto(const sim::Noise& noise) {
  v1::NoiseConfig out;
  out.set_lidar_range_stddev(noise.lidar_range_stddev);
  out.set_wheel_slip(noise.wheel_slip);
  out.set_depth_stddev(noise.depth_stddev);
  out.set_seed(noise.seed);
  return out;
}

double WrapAngle(double a) {
  a = std::remainder(a, 2.0 * M_PI);
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

Eigen::Vector3d ComposePose(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = std::cos(a.z()), s = std::sin(a.z());
  return {a.x() + c * b.x() - s * b.y(), a.y() + s * b.x() + c * b.y(), WrapAngle(a.z() + b.z())};
}

void SetPose(v1::Pose2D* out, const Eigen::Vector3d& pose) {
  out->set_x(pose.x());
  out->set_y(pose.y());
  out->set_yaw(pose.z());
}

namespace {
void SetVec(v1::Vector3* out, const Eigen::Vector3d& v) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}
void SetQuat(v1::Quaternion* out, const Eigen::Quaterniond& q) {
  out->set_w(q.w());
  out->set_x(q.x());
  out->set_y(q.y());
  out->set_z(q.z());
}
v1::SceneGeom::Type GeomType(int mj_type) {
  // mjtGeom: PLANE 0, HFIELD 1, SPHERE 2, CAPSULE 3, ELLIPSOID 4, CYLINDER 5, BOX 6, MESH 7.
  switch (mj_type) {
    case 0: return v1::SceneGeom::PLANE;
    case 2: return v1::SceneGeom::SPHERE;
    case 3: return v1::SceneGeom::CAPSULE;
    case 4: return v1::SceneGeom::ELLIPSOID;
    case 5: return v1::SceneGeom::CYLINDER;
    case 6: return v1::SceneGeom::BOX;
    case 7: return v1::SceneGeom::MESH;
    default: return v1::SceneGeom::TYPE_UNSPECIFIED;
  }
}
}  // namespace

void ToProto(const sim::SceneDescription& scene, uint64_t reset_count, v1::SceneModel* out) {
  out->set_reset_count(reset_count);
  for (const auto& name : scene.body_names) out->add_body_names(name);
  for (const auto& g : scene.geoms) {
    auto* pg = out->add_geoms();
    pg->set_type(GeomType(g.type));
    pg->set_body(static_cast<uint32_t>(std::max(0, g.body)));
    SetVec(pg->mutable_size(), g.size);
    SetVec(pg->mutable_local_pose()->mutable_position(), g.position);
    SetQuat(pg->mutable_local_pose()->mutable_orientation(), g.orientation);
    for (float c : g.rgba) pg->add_rgba(c);
    pg->set_name(g.name);
  }
}

void ToProto(const sim::BodyPoses& poses, v1::BodyPoses* out) {
  out->set_sim_time(poses.time);
  const size_t n = std::min(poses.positions.size(), poses.orientations.size());
  out->mutable_positions()->Reserve(static_cast<int>(3 * n));
  out->mutable_orientations()->Reserve(static_cast<int>(4 * n));
  for (size_t i = 0; i < n; ++i) {
    const auto& p = poses.positions[i];
    out->add_positions(p.x());
    out->add_positions(p.y());
    out->add_positions(p.z());
    const auto& q = poses.orientations[i];
    out->add_orientations(q.w());
    out->add_orientations(q.x());
    out->add_orientations(q.y());
    out->add_orientations(q.z());
  }
}

void ToProto(const autonomy::LidarScan& scan, v1::LaserScan* out) {
  out->set_stamp(scan.stamp);
  out->set_angle_min(scan.angle_min);
  out->set_angle_increment(scan.angle_increment);
  out->set_range_max(scan.range_max);
  out->mutable_ranges()->Add(scan.ranges.begin(), scan.ranges.end());
  SetPose(out->mutable_mount(), scan.mount);
}

void ToProto(const autonomy::MapView& map, const autonomy::PoseEstimate& pose,
             v1::MapSnapshot* out) {
  out->set_version(map.version);
  out->set_sim_time(map.stamp);
  auto* grid = out->mutable_grid();
  grid->set_resolution(map.resolution);
  grid->set_width(static_cast<uint32_t>(std::max(0, map.width)));
  grid->set_height(static_cast<uint32_t>(std::max(0, map.height)));
  grid->mutable_origin()->set_x(map.origin.x());
  grid->mutable_origin()->set_y(map.origin.y());
  grid->set_data(reinterpret_cast<const char*>(map.cells.data()), map.cells.size());
  SetPose(out->mutable_robot_pose(), pose.pose);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out->add_pose_covariance(pose.covariance(r, c));
  for (const auto& p : map.path) {
    auto* pp = out->add_path();
    pp->set_x(p.x());
    pp->set_y(p.y());
  }
  for (const auto& [centroid, cells] : map.frontiers) {
    auto* f = out->add_frontiers();
    f->mutable_centroid()->set_x(centroid.x());
    f->mutable_centroid()->set_y(centroid.y());
    f->set_size(static_cast<uint32_t>(std::max(0, cells)));
  }
  if (map.has_goal) {
    out->mutable_goal()->set_x(map.goal.x());
    out->mutable_goal()->set_y(map.goal.y());
    out->set_goal_valid(true);
  }
}

void ToProto(const sim::GroundTruth& truth, const Eigen::Vector3d& truth_at_estimate,
             const sim::Scenario& scenario, const autonomy::PoseEstimate& estimate,
             const std::optional<Eigen::Vector3d>& map_in_world, v1::GroundTruth* out) {
  out->set_sim_time(truth.time);
  SetPose(out->mutable_robot_pose(), truth_at_estimate);
  SetPose(out->mutable_estimated_pose(), estimate.pose);
  const Eigen::Vector3d origin = map_in_world.value_or(scenario.robot_start);
  const Eigen::Vector3d est_world = ComposePose(origin, estimate.pose);
  out->set_position_error((est_world.head<2>() - truth_at_estimate.head<2>()).norm());
  out->set_heading_error(std::abs(WrapAngle(est_world.z() - truth_at_estimate.z())));
  SetPose(out->mutable_map_origin_in_world(), origin);
  for (const auto& t : scenario.tables) {
    auto* pt = out->add_tables();
    pt->set_name(t.name);
    pt->set_kind(ToProto(t.kind));
    pt->set_x(t.center.x());
    pt->set_y(t.center.y());
    pt->set_radius(t.radius);
    pt->set_height(t.height);
  }
  for (const auto& o : truth.objects) {
    auto* po = out->add_objects();
    po->set_name(o.name);
    po->set_shape(ToProto(o.shape));
    SetVec(po->mutable_size(), o.size);
    SetVec(po->mutable_pose()->mutable_position(), o.position);
    SetQuat(po->mutable_pose()->mutable_orientation(), o.orientation);
    po->set_tilt(o.tilt);
    po->set_on_table(o.on_table);
    po->set_on_floor(o.on_floor);
  }
  out->set_wall_contacts(truth.wall_contacts);
  out->set_contact_steps(truth.contact_steps);
}

}  // namespace youbot::server
