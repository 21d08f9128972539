#include "server/autonomy/control/safety_layer.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

#include "server/autonomy/localization/pose_2d.h"

namespace youbot::autonomy::control {

SafetyLayer::SafetyLayer(const SafetyOptions& options) : options_(options) {}

void SafetyLayer::AddScan(const LidarScan& scan, const Eigen::Vector3d& pose, double time) {
  pose_ = pose;
  const double c = std::cos(pose.z());
  const double s = std::sin(pose.z());
  const Eigen::Vector2d laser(pose.x() + c * scan.mount.x() - s * scan.mount.y(),
                              pose.y() + s * scan.mount.x() + c * scan.mount.y());
  const double laser_yaw = pose.z() + scan.mount.z();
  const long n = static_cast<long>(scan.ranges.size());
  const double range2 = options_.memory_range * options_.memory_range;
  // The range a ray measured, for clearing: no return counts as range_max; a reading
  // that says nothing (NaN, too short) clears nothing.
  auto measured = [&](long i) {
    const double r = scan.ranges[i];
    if (std::isnan(r) || r < options_.min_range) return 0.0;
    return std::min(r, scan.range_max);
  };
  for (auto it = memory_.begin(); it != memory_.end();) {
    const StoredPoint& stored = it->second;
    bool forget = stored.time < time - options_.memory_time ||
                  (stored.point - pose.head<2>()).squaredNorm() > range2;
    if (!forget && n >= 3 && scan.angle_increment > 0.0) {
      const Eigen::Vector2d l = stored.point - laser;
      const double rho = l.norm();
      if (rho > options_.min_range) {
        const double bearing = localization::NormalizeAngle(std::atan2(l.y(), l.x()) - laser_yaw);
        const long i = std::lround((bearing - scan.angle_min) / scan.angle_increment);
        if (i >= 1 && i + 1 < n) {
          // Forgotten only when the ray and both its neighbours went past it.
          const double shortest = std::min({measured(i - 1), measured(i), measured(i + 1)});
          forget = shortest > rho + options_.clear_tolerance;
        }
      }
    }
    it = forget ? memory_.erase(it) : std::next(it);
  }
  const double mc = std::cos(scan.mount.z());
  const double ms = std::sin(scan.mount.z());
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (!std::isfinite(r) || r < options_.min_range || r >= scan.range_max) continue;
    const double a = scan.angle_min + i * scan.angle_increment;
    const Eigen::Vector2d in_laser(r * std::cos(a), r * std::sin(a));
    const Eigen::Vector2d in_base(scan.mount.x() + mc * in_laser.x() - ms * in_laser.y(),
                                  scan.mount.y() + ms * in_laser.x() + mc * in_laser.y());
    if (in_base.squaredNorm() > range2) continue;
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

Eigen::Vector2d SafetyLayer::AwayFromNearestPoint(const Eigen::Vector2d& fallback) const {
  Eigen::Vector2d away = fallback;
  double nearest = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& p : PointsInBase()) {
    const double d = DistanceToFootprint(p, options_.half_length, options_.half_width);
    if (d >= 0.0 && d < nearest) {
      nearest = d;
      away = -p;
    }
  }
  return away.norm() > 1e-6 ? Eigen::Vector2d(away.normalized()) : Eigen::Vector2d(-1.0, 0.0);
}

BaseVelocity SafetyLayer::Limit(const BaseVelocity& command, const Eigen::Vector3d& pose) {
  pose_ = pose;
  report_ = SafetyReport{};
  BaseVelocity out = command;
  const double hx = options_.half_length;
  const double hy = options_.half_width;
  const double margin = options_.stop_margin;
  const double a = options_.max_deceleration;
  const double latency = options_.latency;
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
    // Head on, the footprint stops stop_margin short of a point; passing by, the
    // footprint grown by pass_margin must not reach it (so the base does not graze a
    // corner either); a point already within pass_margin forbids any motion that brings
    // the footprint closer to it (motion away or along stays free).
    const double gx = hx + options_.pass_margin;
    const double gy = hy + options_.pass_margin;
    double travel = std::numeric_limits<double>::infinity();
    bool approaching = false;
    for (const auto& p : points) {
      travel = std::min(travel, TravelToContact(p, u, hx, hy) - margin);
      if (std::abs(p.x()) < gx && std::abs(p.y()) < gy) {
        const double now = DistanceToFootprint(p, hx, hy);
        if (DistanceToFootprint(p - 1e-3 * u, hx, hy) < now - 1e-6) approaching = true;
      } else {
        travel = std::min(travel, TravelToContact(p, u, gx, gy));
      }
    }
    if (approaching) travel = 0.0;
    report_.free_travel = travel;
    const double available = travel;
    // The largest v with max(v, v_last) * latency + v^2 / (2a) <= available: during the
    // latency the base still moves at the speed it was last given.
    double allowed = available <= 0.0 ? 0.0 : a * (-latency + std::sqrt(latency * latency + 2.0 * available / a));
    const double lag = last_speed_ * latency;
    allowed = std::min(allowed, available > lag ? std::sqrt(2.0 * a * (available - lag)) : 0.0);
    if (allowed < speed) {
      const double k = allowed / speed;
      out.forward *= k;
      out.lateral *= k;
      report_.limited = true;
      report_.blocked = allowed < 0.02;
    }
  }
  last_speed_ = std::hypot(out.forward, out.lateral);
  const double w = command.yaw_rate;
  if (std::abs(w) > 1e-3) {
    // The angle swept before the base can stop turning, and the translation (as limited
    // above) over its stopping distance, both applied progressively.
    const double sweep = std::abs(w) * latency + w * w / (2.0 * options_.max_yaw_deceleration) + 0.03;
    const Eigen::Vector2d v_out(out.forward, out.lateral);
    const double speed_out = v_out.norm();
    const Eigen::Vector2d shift =
        speed_out > 1e-9 ? Eigen::Vector2d(v_out * (latency + speed_out / (2.0 * a))) : Eigen::Vector2d::Zero();
    const double reach = std::hypot(hx, hy) + margin + shift.norm();
    bool unsafe = false;
    for (const auto& p : points) {
      if (p.squaredNorm() > reach * reach) continue;
      for (int k = 1; k <= 4 && !unsafe; ++k) {
        const double f = k / 4.0;
        const Eigen::Vector2d moved = p - f * shift;
        const double translated = DistanceToFootprint(moved, hx, hy);
        const double angle = -std::copysign(sweep * f, w);  // points turn against the base
        const double c = std::cos(angle);
        const double s = std::sin(angle);
        const Eigen::Vector2d q(c * moved.x() - s * moved.y(), s * moved.x() + c * moved.y());
        const double d = DistanceToFootprint(q, hx, hy);
        if (d < margin && d < translated - 1e-4) unsafe = true;
      }
      if (unsafe) break;
    }
    if (unsafe) {
      out.yaw_rate = 0.0;
      report_.limited = true;
      report_.turn_blocked = true;
    }
  }
  return out;
}

}  // namespace youbot::autonomy::control
