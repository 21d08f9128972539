// Synthetic occupancy grids for table-detection tests: walls, round tables and clutter,
// mapped by a simulated planar lidar from a few viewpoints (hits occupied, rays free).
#ifndef YOUBOT_TESTS_UNIT_PERCEPTION_SYNTHETIC_MAP_H_
#define YOUBOT_TESTS_UNIT_PERCEPTION_SYNTHETIC_MAP_H_

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "server/autonomy/perception/grid_map.h"

namespace youbot::autonomy::perception::testing {

struct Segment {
  Eigen::Vector2d a, b;
};

struct Disc {
  Eigen::Vector2d center;
  double radius;
};

class SyntheticWorld {
 public:
  // A wall of `thickness` as its four outline segments.
  void AddWall(Eigen::Vector2d a, Eigen::Vector2d b, double thickness = 0.1) {
    const Eigen::Vector2d d = (b - a).normalized();
    const Eigen::Vector2d n(-d.y() * thickness / 2, d.x() * thickness / 2);
    a -= d * thickness / 2;
    b += d * thickness / 2;
    segments_.push_back({a + n, b + n});
    segments_.push_back({a - n, b - n});
    segments_.push_back({a + n, a - n});
    segments_.push_back({b + n, b - n});
  }
  void AddRoom(double x0, double y0, double x1, double y1) {
    AddWall({x0, y0}, {x1, y0});
    AddWall({x1, y0}, {x1, y1});
    AddWall({x1, y1}, {x0, y1});
    AddWall({x0, y1}, {x0, y0});
  }
  void AddDisc(Eigen::Vector2d c, double r) { discs_.push_back({c, r}); }
  void AddBox(Eigen::Vector2d c, double half) {
    const Eigen::Vector2d p[4] = {c + Eigen::Vector2d(-half, -half), c + Eigen::Vector2d(half, -half),
                                  c + Eigen::Vector2d(half, half), c + Eigen::Vector2d(-half, half)};
    for (int i = 0; i < 4; ++i) segments_.push_back({p[i], p[(i + 1) % 4]});
  }

  // Distance along the ray to the first hit, or infinity.
  double Cast(const Eigen::Vector2d& o, const Eigen::Vector2d& d) const {
    double best = std::numeric_limits<double>::infinity();
    for (const Segment& s : segments_) {
      const Eigen::Vector2d e = s.b - s.a;
      const double den = d.x() * e.y() - d.y() * e.x();
      if (std::abs(den) < 1e-12) continue;
      const Eigen::Vector2d w = s.a - o;
      const double t = (w.x() * e.y() - w.y() * e.x()) / den;
      const double u = (w.x() * d.y() - w.y() * d.x()) / den;
      if (t > 1e-6 && u >= 0 && u <= 1) best = std::min(best, t);
    }
    for (const Disc& c : discs_) {
      const Eigen::Vector2d m = o - c.center;
      const double b = m.dot(d), cc = m.squaredNorm() - c.radius * c.radius;
      const double disc = b * b - cc;
      if (disc < 0) continue;
      const double t = -b - std::sqrt(disc);
      if (t > 1e-6) best = std::min(best, t);
    }
    return best;
  }

 private:
  std::vector<Segment> segments_;
  std::vector<Disc> discs_;
};

struct LidarOptions {
  double range_max = 5.0;
  int rays = 1440;
  double fov = 2 * M_PI;
  double noise = 0.005;
  uint32_t seed = 3;
};

// Maps `world` from `viewpoints` into a grid covering [x0, x1] x [y0, y1].
inline GridMap MapWorld(const SyntheticWorld& world, const std::vector<Eigen::Vector2d>& viewpoints,
                        double x0, double y0, double x1, double y1, double resolution = 0.05,
                        const LidarOptions& lidar = {}) {
  GridMap map;
  map.resolution = resolution;
  map.origin = {x0, y0};
  map.width = static_cast<int>(std::ceil((x1 - x0) / resolution));
  map.height = static_cast<int>(std::ceil((y1 - y0) / resolution));
  std::vector<int> hits(static_cast<size_t>(map.width) * map.height, 0), misses(hits.size(), 0);
  std::mt19937 rng(lidar.seed);
  std::normal_distribution<double> noise(0.0, lidar.noise);
  const auto index = [&](const Eigen::Vector2d& p) -> std::optional<size_t> {
    const int c = static_cast<int>(std::floor((p.x() - x0) / resolution));
    const int r = static_cast<int>(std::floor((p.y() - y0) / resolution));
    if (c < 0 || r < 0 || c >= map.width || r >= map.height) return std::nullopt;
    return static_cast<size_t>(r) * map.width + c;
  };
  for (const Eigen::Vector2d& o : viewpoints) {
    for (int i = 0; i < lidar.rays; ++i) {
      const double a = -lidar.fov / 2 + lidar.fov * (i + 0.5) / lidar.rays;
      const Eigen::Vector2d d(std::cos(a), std::sin(a));
      double t = world.Cast(o, d);
      const bool hit = t < lidar.range_max;
      if (hit) t += noise(rng);
      const double free_len = hit ? t - resolution * 0.5 : lidar.range_max;
      for (double s = 0; s < free_len; s += resolution / 3) {
        if (auto k = index(o + s * d)) ++misses[*k];
      }
      if (hit) {
        if (auto k = index(o + t * d)) hits[*k] += 3;
      }
    }
  }
  map.cells.assign(hits.size(), -1);
  for (size_t k = 0; k < hits.size(); ++k) {
    if (hits[k] > 0 && hits[k] >= misses[k]) {
      map.cells[k] = 100;
    } else if (misses[k] > 0) {
      map.cells[k] = 0;
    }
  }
  return map;
}

// Marks cells occupied directly (clutter, sensor artefacts).
inline void MarkOccupied(GridMap* map, const Eigen::Vector2d& p) {
  const int c = static_cast<int>(std::floor((p.x() - map->origin.x()) / map->resolution));
  const int r = static_cast<int>(std::floor((p.y() - map->origin.y()) / map->resolution));
  if (c >= 0 && r >= 0 && c < map->width && r < map->height) {
    map->cells[static_cast<size_t>(r) * map->width + c] = 100;
  }
}

}  // namespace youbot::autonomy::perception::testing

#endif  // YOUBOT_TESTS_UNIT_PERCEPTION_SYNTHETIC_MAP_H_
