#include "server/autonomy/control/safety_layer.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

namespace youbot::autonomy::control {

SafetyLayer::SafetyLayer(const SafetyOptions& options) : options_(options) {}

void SafetyLayer::AddScan(const LidarScan& scan, const Eigen::Vector3d& pose, double time) {
  for (auto it = memory_.begin(); it != memory_.end();) {
    it = it->second.time < time - options_.memory_time ? memory_.erase(it) : std::next(it);
  }
  const double c = std::cos(pose.z());
  const double s = std::sin(pose.z());
  const double mc = std::cos(scan.mount.z());
  const double ms = std::sin(scan.mount.z());
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (!std::isfinite(r) || r < options_.min_range || r >= scan.range_max) continue;
    const double a = scan.angle_min + i * scan.angle_increment;
    const Eigen::Vector2d in_laser(r * std::cos(a), r * std::sin(a));
    const Eigen::Vector2d in_base(scan.mount.x() + mc * in_laser.x() - ms * in_laser.y(),
                                  scan.mount.y() + ms * in_laser.x() + mc * in_laser.y());
    if (in_base.norm() > options_.memory_range) continue;
    const Eigen::Vector2d p(pose.x() + c * in_base.x() - s * in_base.y(), pose.y() + s * in_base.x() + c * in_base.y());
    const int64_t kx = static_cast<int64_t>(std::floor(p.x() / options_.memory_resolution));
    const int64_t ky = static_cast<int64_t>(std::floor(p.y() / options_.memory_resolution));
    memory_[(kx << 32) ^ (ky & 0xffffffff)] = {p, time};
  }
}

std::vector<Eigen::Vector2d> SafetyLayer::PointsInBase(const Eigen::Vector3d& pose) const {
  std::vector<Eigen::Vector2d> points;
  const double c = std::cos(pose.z());
  const double s = std::sin(pose.z());
  const double range2 = options_.memory_range * options_.memory_range;
  points.reserve(memory_.size());
  for (const auto& [key, stored] : memory_) {
    const Eigen::Vector2d d = stored.point - pose.head<2>();
    const Eigen::Vector2d b(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
    if (b.squaredNorm() <= range2) points.push_back(b);
  }
  return points;
}

double SafetyLayer::TravelToContact(const Eigen::Vector2d& p, const Eigen::Vector2d& u, double hx, double hy) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double lo = 0.0;
  double hi = kInf;
  const double half[2] = {hx, hy};
  for (int a = 0; a < 2; ++a) {
    if (std::abs(u[a]) < 1e-12) {
      if (std::abs(p[a]) > half[a]) return kInf;
      continue;
    }
    double t1 = (p[a] - half[a]) / u[a];
    double t2 = (p[a] + half[a]) / u[a];
    if (t1 > t2) std::swap(t1, t2);
    lo = std::max(lo, t1);
    hi = std::min(hi, t2);
  }
  return lo <= hi ? lo : kInf;
}

double SafetyLayer::DistanceToFootprint(const Eigen::Vector2d& p, double hx, double hy) {
  const Eigen::Vector2d q(std::abs(p.x()) - hx, std::abs(p.y()) - hy);
  const double outside = q.cwiseMax(0.0).norm();
  const double inside = std::min(std::max(q.x(), q.y()), 0.0);
  return outside + inside;
}

BaseVelocity SafetyLayer::Limit(const BaseVelocity& command, const Eigen::Vector3d& pose) {
  report_ = SafetyReport{};
  BaseVelocity out = command;
  const double hx = options_.half_length;
  const double hy = options_.half_width;
  const double margin = options_.stop_margin;
  std::vector<Eigen::Vector2d> points = PointsInBase(pose);
  // A point inside the footprint is not a real obstacle (the laser cannot see there).
  points.erase(std::remove_if(points.begin(), points.end(),
                              [&](const Eigen::Vector2d& p) { return DistanceToFootprint(p, hx, hy) < 0.0; }),
               points.end());
  for (const auto& p : points) report_.nearest = std::min(report_.nearest, DistanceToFootprint(p, hx, hy));

  const Eigen::Vector2d v(command.forward, command.lateral);
  const double speed = v.norm();
  if (speed > 1e-6) {
    const Eigen::Vector2d u = v / speed;
    double travel = std::numeric_limits<double>::infinity();
    for (const auto& p : points) travel = std::min(travel, TravelToContact(p, u, hx, hy));
    report_.free_travel = travel;
    const double available = travel - margin;
    const double a = options_.max_deceleration;
    const double latency = options_.latency;
    // The largest v with v * latency + v^2 / (2a) <= available.
    const double allowed = available <= 0.0 ? 0.0 : a * (-latency + std::sqrt(latency * latency + 2.0 * available / a));
    if (allowed < speed) {
      const double k = allowed / speed;
      out.forward *= k;
      out.lateral *= k;
      report_.limited = true;
      report_.blocked = allowed < 0.02;
    }
  }
  const double w = command.yaw_rate;
  if (std::abs(w) > 1e-3) {
    const double sweep = std::abs(w) * options_.latency + w * w / (2.0 * options_.max_yaw_deceleration) + 0.03;
    const double reach = std::hypot(hx, hy) + margin;
    bool unsafe = false;
    for (const auto& p : points) {
      if (p.squaredNorm() > reach * reach) continue;
      const double d0 = DistanceToFootprint(p, hx, hy);
      for (int k = 1; k <= 4 && !unsafe; ++k) {
        const double angle = -std::copysign(sweep * k / 4.0, w);  // points turn against the base
        const double c = std::cos(angle);
        const double s = std::sin(angle);
        const Eigen::Vector2d q(c * p.x() - s * p.y(), s * p.x() + c * p.y());
        const double d = DistanceToFootprint(q, hx, hy);
        if (d < margin && d < d0 - 1e-4) unsafe = true;
      }
      if (unsafe) break;
    }
    if (unsafe) {
      out.yaw_rate = 0.0;
      report_.limited = true;
    }
  }
  return out;
}

}  // namespace youbot::autonomy::control
