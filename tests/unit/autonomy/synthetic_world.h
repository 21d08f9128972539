// A tiny 2D world for exploration tests: walls (thick segments) and round tables, a
// kinematic holonomic base, a 684-ray lidar, wheel encoders and GPS. No physics engine.
#ifndef YOUBOT_TESTS_UNIT_AUTONOMY_SYNTHETIC_WORLD_H_
#define YOUBOT_TESTS_UNIT_AUTONOMY_SYNTHETIC_WORLD_H_

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "server/autonomy/io/robot_io.h"
#include "server/autonomy/localization/mecanum_odometry.h"
#include "server/autonomy/localization/pose_2d.h"

namespace youbot::autonomy::testing {

struct WallSegment {
  Eigen::Vector2d a, b;
  double thickness = 0.1;
};

struct Disc {
  Eigen::Vector2d center;
  double radius = 0.4;
};

struct WorldLayout {
  std::vector<WallSegment> walls;
  std::vector<Disc> tables;
  // Glass: blocks the base but not the lidar (the map shows a way that is not there).
  std::vector<WallSegment> glass;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  Eigen::Vector2d max = Eigen::Vector2d::Zero();
};

// Adds an axis-aligned wall from a to b with door gaps (centre along the wall, width).
inline void AddWall(WorldLayout* w, Eigen::Vector2d a, Eigen::Vector2d b,
                    std::vector<std::pair<double, double>> doors = {}) {
  const double length = (b - a).norm();
  const Eigen::Vector2d u = (b - a) / length;
  std::sort(doors.begin(), doors.end());
  double s = 0.0;
  for (const auto& [centre, width] : doors) {
    const double e = centre - width / 2;
    if (e > s + 1e-6) w->walls.push_back({a + s * u, a + e * u});
    s = centre + width / 2;
  }
  if (length > s + 1e-6) w->walls.push_back({a + s * u, a + length * u});
}

// A house of `rooms_x` x `rooms_y` rooms with doors between neighbours (random
// positions), a few missing walls (open plans) and round tables.
inline WorldLayout MakeHouse(double size_x, double size_y, int rooms_x, int rooms_y, uint32_t seed, int tables = 3) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  WorldLayout w;
  w.min = {0, 0};
  w.max = {size_x, size_y};
  AddWall(&w, {0, 0}, {size_x, 0});
  AddWall(&w, {size_x, 0}, {size_x, size_y});
  AddWall(&w, {size_x, size_y}, {0, size_y});
  AddWall(&w, {0, size_y}, {0, 0});
  const double rx = size_x / rooms_x;
  const double ry = size_y / rooms_y;
  const double door = 0.9;
  for (int i = 1; i < rooms_x; ++i) {
    const double x = i * rx;
    std::vector<std::pair<double, double>> doors;
    for (int j = 0; j < rooms_y; ++j) doors.emplace_back(j * ry + 0.6 + door / 2 + unit(rng) * (ry - 1.2 - door), door);
    AddWall(&w, {x, 0}, {x, size_y}, doors);
  }
  for (int j = 1; j < rooms_y; ++j) {
    const double y = j * ry;
    std::vector<std::pair<double, double>> doors;
    for (int i = 0; i < rooms_x; ++i) {
      // Some rooms open wide into their neighbour.
      const double width = unit(rng) < 0.25 ? rx - 1.2 : door;
      doors.emplace_back(i * rx + 0.6 + width / 2 + unit(rng) * (rx - 1.2 - width), width);
    }
    AddWall(&w, {0, y}, {size_x, y}, doors);
  }
  const Eigen::Vector2d start(rx / 2 - 0.8, ry / 2 + 0.7);
  for (int t = 0; t < tables; ++t) {
    // A table never covers the start (the base needs room around it).
    for (int attempt = 0; attempt < 20; ++attempt) {
      const int i = static_cast<int>(unit(rng) * rooms_x) % rooms_x;
      const int j = static_cast<int>(unit(rng) * rooms_y) % rooms_y;
      const Eigen::Vector2d c(i * rx + rx / 2 + (unit(rng) - 0.5) * (rx - 2.8),
                              j * ry + ry / 2 + (unit(rng) - 0.5) * (ry - 2.8));
      if ((c - start).norm() < 0.4 + 0.8) continue;
      w.tables.push_back({c, 0.4});
      break;
    }
  }
  w.start = {start.x(), start.y(), unit(rng) * 2 * std::numbers::pi - std::numbers::pi};
  return w;
}

class SyntheticWorld {
 public:
  static constexpr double kHalfLength = 0.285;
  static constexpr double kHalfWidth = 0.18;

  explicit SyntheticWorld(WorldLayout layout, double range_noise = 0.005, uint32_t seed = 7)
      : layout_(std::move(layout)), pose_(layout_.start), rng_(seed), noise_(0.0, range_noise) {}

  const WorldLayout& layout() const { return layout_; }
  const Eigen::Vector3d& pose() const { return pose_; }
  double time() const { return time_; }
  int contacts() const { return contacts_; }
  double min_clearance() const { return min_clearance_; }

  SensorFrame Sensors() {
    SensorFrame f;
    f.time = time_;
    f.wheels.stamp = time_;
    f.wheels.angles = wheel_angles_;
    f.gps.stamp = time_;
    f.gps.position = pose_.head<2>();
    f.gps.yaw = pose_.z();
    LidarScan scan;
    scan.stamp = time_;
    scan.angle_min = -2.0944;
    scan.angle_increment = 4.18879 / 683.0;
    scan.range_max = 5.0;
    scan.mount = Eigen::Vector3d(0.25, 0.0, 0.0);
    const Eigen::Vector2d origin = localization::TransformPoint(pose_, scan.mount.head<2>());
    scan.ranges.resize(684);
    for (int i = 0; i < 684; ++i) {
      const double a = pose_.z() + scan.angle_min + i * scan.angle_increment;
      const double r = CastRay(origin, {std::cos(a), std::sin(a)});
      scan.ranges[i] = r < 5.0 ? static_cast<float>(std::max(0.0, r + noise_(rng_))) : 5.0f;
    }
    f.scan = std::move(scan);
    return f;
  }

  // Applies a base command for dt seconds (kinematic, in substeps), counting contacts.
  // The encoders follow the base's actual motion (as in the MuJoCo world): a base held
  // by glass does not move, and neither do its wheels.
  void Apply(const BaseVelocity& v, double dt) {
    const auto wheel = localization::InverseKinematics(v, {});
    constexpr int kSteps = 5;
    bool touching = false;
    for (int k = 0; k < kSteps; ++k) {
      const Eigen::Vector3d next =
          localization::Compose(pose_, localization::ExpTwist(Eigen::Vector3d(v.forward, v.lateral, v.yaw_rate) * dt / kSteps));
      if (!layout_.glass.empty() && OutlineDistance(next, [&](const Eigen::Vector2d& p) { return DistanceToGlass(p); }) <= 0.0) {
        ++glass_blocks_;  // the base pushes against the glass and does not move
        continue;
      }
      pose_ = next;
      for (int i = 0; i < 4; ++i) wheel_angles_[i] += wheel[i] * dt / kSteps;
      const double clearance = Clearance();
      min_clearance_ = std::min(min_clearance_, clearance);
      if (clearance <= 0.0) touching = true;
    }
    if (touching && !was_touching_) ++contacts_;
    was_touching_ = touching;
    time_ += dt;
  }

  // Distance from the base rectangle to the nearest obstacle (negative when overlapping),
  // approximated by sampling the rectangle's outline.
  double Clearance() const {
    const double reach = std::hypot(kHalfLength, kHalfWidth) + 0.3;
    if (DistanceToObstacles(pose_.head<2>()) > reach) return DistanceToObstacles(pose_.head<2>()) - reach + 0.3;
    return OutlineDistance(pose_, [&](const Eigen::Vector2d& p) { return DistanceToObstacles(p); });
  }

  // The least of distance(p) over the base outline at `pose`, both corners of every side.
  template <typename Distance>
  static double OutlineDistance(const Eigen::Vector3d& pose, Distance&& distance) {
    double best = std::numeric_limits<double>::infinity();
    const int n = 24;
    for (int s = 0; s < 4; ++s) {
      for (int k = 0; k <= n; ++k) {  // both corners of every side
        const double t = -1.0 + 2.0 * k / n;
        Eigen::Vector2d local;
        switch (s) {
          case 0: local = {kHalfLength, t * kHalfWidth}; break;
          case 1: local = {-kHalfLength, t * kHalfWidth}; break;
          case 2: local = {t * kHalfLength, kHalfWidth}; break;
          default: local = {t * kHalfLength, -kHalfWidth}; break;
        }
        best = std::min(best, distance(localization::TransformPoint(pose, local)));
      }
    }
    return best;
  }

  double DistanceToGlass(const Eigen::Vector2d& p) const { return DistanceToSegments(layout_.glass, p); }
  int glass_blocks() const { return glass_blocks_; }

  static double DistanceToSegments(const std::vector<WallSegment>& walls, const Eigen::Vector2d& p) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& w : walls) {
      const Eigen::Vector2d u = (w.b - w.a).normalized();
      const Eigen::Vector2d d = p - w.a;
      const double along = d.dot(u);
      const double across = std::abs(d.x() * u.y() - d.y() * u.x());
      const double len = (w.b - w.a).norm();
      best = std::min(best, std::hypot(std::max({0.0, -along, along - len}), std::max(0.0, across - w.thickness / 2)));
    }
    return best;
  }

  double DistanceToObstacles(const Eigen::Vector2d& p) const {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& w : layout_.walls) {
      const Eigen::Vector2d ab = w.b - w.a;
      const double t = std::clamp((p - w.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      // The wall is a rectangle: the segment swept by +-thickness/2 (ends square).
      const Eigen::Vector2d u = ab.normalized();
      const Eigen::Vector2d d = p - w.a;
      const double along = d.dot(u);
      const double across = std::abs(d.x() * u.y() - d.y() * u.x());
      const double len = ab.norm();
      const double ox = std::max({0.0, -along, along - len});
      const double oy = std::max(0.0, across - w.thickness / 2);
      (void)t;
      best = std::min(best, std::hypot(ox, oy));
    }
    for (const auto& t : layout_.tables) best = std::min(best, (p - t.center).norm() - t.radius);
    return best;
  }

  bool InsideObstacle(const Eigen::Vector2d& p) const { return DistanceToObstacles(p) <= 0.0; }

  double CastRay(const Eigen::Vector2d& o, const Eigen::Vector2d& d) const {
    double best = 1e9;
    for (const auto& w : layout_.walls) {
      const Eigen::Vector2d u = (w.b - w.a).normalized();
      const Eigen::Vector2d n(-u.y(), u.x());
      const double h = w.thickness / 2;
      const Eigen::Vector2d corners[4] = {w.a - u * 0.0 + n * h, w.b + n * h, w.b - n * h, w.a - n * h};
      for (int k = 0; k < 4; ++k) best = std::min(best, RaySegment(o, d, corners[k], corners[(k + 1) % 4]));
    }
    for (const auto& t : layout_.tables) {
      const Eigen::Vector2d m = o - t.center;
      const double b = m.dot(d);
      const double c = m.squaredNorm() - t.radius * t.radius;
      const double disc = b * b - c;
      if (disc >= 0) {
        const double s = -b - std::sqrt(disc);
        if (s > 0) best = std::min(best, s);
      }
    }
    return best;
  }

 private:
  static double RaySegment(const Eigen::Vector2d& o, const Eigen::Vector2d& d, const Eigen::Vector2d& a,
                           const Eigen::Vector2d& b) {
    const Eigen::Vector2d e = b - a;
    const double denom = d.x() * e.y() - d.y() * e.x();
    if (std::abs(denom) < 1e-12) return 1e9;
    const Eigen::Vector2d ao = a - o;
    const double t = (ao.x() * e.y() - ao.y() * e.x()) / denom;
    const double s = (ao.x() * d.y() - ao.y() * d.x()) / denom;
    return (t > 0 && s >= 0 && s <= 1) ? t : 1e9;
  }

  WorldLayout layout_;
  Eigen::Vector3d pose_;
  std::array<double, 4> wheel_angles_{};
  double time_ = 0.0;
  int contacts_ = 0;
  int glass_blocks_ = 0;
  bool was_touching_ = false;
  double min_clearance_ = std::numeric_limits<double>::infinity();
  std::mt19937 rng_;
  std::normal_distribution<double> noise_;
};

}  // namespace youbot::autonomy::testing

#endif  // YOUBOT_TESTS_UNIT_AUTONOMY_SYNTHETIC_WORLD_H_
