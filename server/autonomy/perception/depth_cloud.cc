#include "server/autonomy/perception/depth_cloud.h"

#include <cmath>
#include <unordered_map>

namespace youbot::autonomy::perception {

Eigen::Vector3d BaseToMap(const Eigen::Vector3d& pose, const Eigen::Vector3d& p) {
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  return {pose.x() + c * p.x() - s * p.y(), pose.y() + s * p.x() + c * p.y(), p.z()};
}

Eigen::Vector3d MapToBase(const Eigen::Vector3d& pose, const Eigen::Vector3d& p) {
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  const double dx = p.x() - pose.x(), dy = p.y() - pose.y();
  return {c * dx + s * dy, -s * dx + c * dy, p.z()};
}

MapCloud StitchClouds(std::span<const PosedCloud> clouds, const StitchOptions& o) {
  MapCloud out;
  for (size_t k = 0; k < clouds.size(); ++k) {
    const PosedCloud& pc = clouds[k];
    out.viewpoints.push_back(BaseToMap(pc.robot_pose, pc.cloud.sensor_origin));
    for (const Eigen::Vector3f& pf : pc.cloud.points) {
      const Eigen::Vector3d p = pf.cast<double>();
      if (!p.allFinite()) continue;
      const double range = (p - pc.cloud.sensor_origin).norm();
      if (range < o.min_range || range > o.max_range) continue;
      if (o.remove_robot && std::abs(p.x()) <= o.robot_half_length && std::abs(p.y()) <= o.robot_half_width &&
          p.z() <= o.robot_height) {
        continue;
      }
      out.points.push_back(BaseToMap(pc.robot_pose, p));
      out.source.push_back(static_cast<int>(k));
    }
  }
  if (o.voxel > 0 && !out.points.empty()) {
    struct Acc {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int n = 0;
      int source = 0;
    };
    std::unordered_map<int64_t, Acc> voxels;
    std::vector<int64_t> order;
    for (size_t i = 0; i < out.points.size(); ++i) {
      const Eigen::Vector3d& p = out.points[i];
      const int64_t x = static_cast<int64_t>(std::floor(p.x() / o.voxel)) & 0x1FFFFF;
      const int64_t y = static_cast<int64_t>(std::floor(p.y() / o.voxel)) & 0x1FFFFF;
      const int64_t z = static_cast<int64_t>(std::floor(p.z() / o.voxel)) & 0x1FFFFF;
      const int64_t key = (x << 42) | (y << 21) | z;
      auto [it, inserted] = voxels.try_emplace(key);
      if (inserted) {
        order.push_back(key);
        it->second.source = out.source[i];
      }
      it->second.sum += p;
      ++it->second.n;
    }
    MapCloud down;
    down.viewpoints = out.viewpoints;
    for (int64_t key : order) {
      const Acc& a = voxels[key];
      down.points.push_back(a.sum / a.n);
      down.source.push_back(a.source);
    }
    return down;
  }
  return out;
}

std::vector<int> CropCylinder(std::span<const Eigen::Vector3d> points, const Eigen::Vector2d& center,
                              double radius, double z_min, double z_max) {
  std::vector<int> idx;
  const double r2 = radius * radius;
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d& p = points[i];
    if (p.z() < z_min || p.z() > z_max) continue;
    if ((p.head<2>() - center).squaredNorm() <= r2) idx.push_back(static_cast<int>(i));
  }
  return idx;
}

}  // namespace youbot::autonomy::perception
