#include "server/autonomy/manipulation/table_docking.h"

#include <algorithm>
#include <cmath>

namespace youbot::autonomy::manipulation {

double DockBearingOf(const TableEstimate& table, const Eigen::Vector3d& base_pose, const ArmGeometry& arm) {
  const Eigen::Vector2d j1 = BaseToMap(base_pose, {arm.j1[0], 0.0, 0.0}).head<2>();
  const Eigen::Vector2d d = j1 - table.center;
  return std::atan2(d.y(), d.x());
}

DockErrorValue DockError(const Eigen::Vector3d& base_pose, const Eigen::Vector3d& dock) {
  return {(dock.head<2>() - base_pose.head<2>()).norm(), WrapAngle(dock.z() - base_pose.z())};
}

Eigen::Vector3d OrbitTarget(const TableEstimate& table, const Eigen::Vector3d& base_pose, double wanted_bearing,
                            const DockControlOptions& control, const ArmGeometry& arm, const DockOptions& dock) {
  const double now = DockBearingOf(table, base_pose, arm);
  const double delta = WrapAngle(wanted_bearing - now);
  const double step = std::clamp(delta, -control.orbit_step, control.orbit_step);
  return DockPose(table, now + step, arm, dock);
}

BaseVelocity DockVelocity(const Eigen::Vector3d& base_pose, const Eigen::Vector3d& target,
                          const DockControlOptions& options) {
  const Eigen::Vector2d e = target.head<2>() - base_pose.head<2>();
  const double distance = e.norm();
  const double yaw_error = WrapAngle(target.z() - base_pose.z());
  BaseVelocity v;
  if (distance > 1e-9) {
    double speed = std::min(options.max_speed, options.gain * distance);
    if (distance > options.position_tolerance) speed = std::max(speed, std::min(options.min_speed, options.max_speed));
    const Eigen::Vector2d map_v = speed * e / distance;
    const double c = std::cos(base_pose.z()), s = std::sin(base_pose.z());
    v.forward = c * map_v.x() + s * map_v.y();
    v.lateral = -s * map_v.x() + c * map_v.y();
  }
  v.yaw_rate = std::clamp(options.yaw_gain * yaw_error, -options.max_yaw_rate, options.max_yaw_rate);
  return v;
}

Eigen::Vector3d StagingPose(const TableEstimate& table, double bearing, double offset, const ArmGeometry& arm,
                            const DockOptions& dock) {
  Eigen::Vector3d pose = DockPose(table, bearing, arm, dock);
  pose.head<2>() += offset * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
  return pose;
}

std::vector<Eigen::Vector3d> AroundTable(const TableEstimate& table, const Eigen::Vector3d& from,
                                         const Eigen::Vector3d& to, double radius, double step) {
  const Eigen::Vector2d a = from.head<2>() - table.center;
  const Eigen::Vector2d b = to.head<2>() - table.center;
  const double start = std::atan2(a.y(), a.x());
  const double sweep = WrapAngle(std::atan2(b.y(), b.x()) - start);
  const double turn = WrapAngle(to.z() - from.z());
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(sweep) / std::max(step, 1e-3))));
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i <= n; ++i) {
    const double s = static_cast<double>(i) / n;
    const double bearing = start + s * sweep;
    const Eigen::Vector2d p = table.center + radius * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
    out.emplace_back(p.x(), p.y(), WrapAngle(from.z() + s * turn));
  }
  out.push_back(to);
  return out;
}

}  // namespace youbot::autonomy::manipulation
