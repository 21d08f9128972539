// A synthetic planar world for SLAM tests: walls as segments, a lidar that ray-casts them.
#ifndef YOUBOT_TESTS_UNIT_SLAM_SYNTHETIC_WORLD_H_
#define YOUBOT_TESTS_UNIT_SLAM_SYNTHETIC_WORLD_H_

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "server/autonomy/io/robot_io.h"
#include "server/autonomy/slam/probability_grid.h"
#include "server/autonomy/slam/range_data.h"
#include "server/autonomy/slam/range_data_inserter_2d.h"
#include "server/autonomy/slam/rigid2d.h"

namespace youbot::autonomy::slam::testing {

struct Segment {
  Eigen::Vector2d a, b;
};

class SyntheticWorld {
 public:
  void AddWall(double x0, double y0, double x1, double y1) { walls_.push_back({{x0, y0}, {x1, y1}}); }
  void AddBox(double x0, double y0, double x1, double y1) {
    AddWall(x0, y0, x1, y0);
    AddWall(x1, y0, x1, y1);
    AddWall(x1, y1, x0, y1);
    AddWall(x0, y1, x0, y0);
  }

  // An irregular 12 x 10 m room with inner walls and boxes: no symmetry to confuse matching.
  static SyntheticWorld Default() {
    SyntheticWorld w;
    w.AddWall(0, 0, 12, 0);
    w.AddWall(12, 0, 12, 10);
    w.AddWall(12, 10, 0, 10);
    w.AddWall(0, 10, 0, 0);
    w.AddWall(4, 0, 4, 3.5);
    w.AddWall(8, 10, 8, 6.0);
    w.AddWall(0, 6, 2.5, 6);
    w.AddWall(9.5, 3, 12, 3);
    w.AddBox(5.5, 4.5, 6.3, 5.1);
    w.AddBox(2.0, 8.0, 2.6, 8.9);
    w.AddBox(9.8, 7.2, 10.1, 8.4);
    w.AddWall(6.5, 1.2, 7.5, 2.0);
    return w;
  }

  double Cast(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction, double max_range) const {
    double best = std::numeric_limits<double>::infinity();
    for (const Segment& s : walls_) {
      const Eigen::Vector2d e = s.b - s.a;
      const double denom = direction.x() * e.y() - direction.y() * e.x();
      if (std::abs(denom) < 1e-12) continue;
      const Eigen::Vector2d d = s.a - origin;
      const double t = (d.x() * e.y() - d.y() * e.x()) / denom;
      const double u = (d.x() * direction.y() - d.y() * direction.x()) / denom;
      if (t > 1e-9 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
    }
    return best < max_range ? best : max_range;
  }

  // A Hokuyo-like scan from `pose` (base = laser), ranges >= range_max when nothing is hit.
  LidarScan Scan(const Rigid2d& pose, int beams = 684, double fov = 4.18879, double range_max = 5.0,
                 double noise_sigma = 0.0, std::mt19937* rng = nullptr) const {
    LidarScan scan;
    scan.angle_min = -fov / 2.0;
    scan.angle_increment = fov / (beams - 1);
    scan.range_max = range_max;
    std::normal_distribution<double> noise(0.0, noise_sigma);
    for (int i = 0; i < beams; ++i) {
      const double angle = pose.rotation() + scan.angle_min + i * scan.angle_increment;
      double r = Cast(pose.translation(), {std::cos(angle), std::sin(angle)}, range_max);
      if (r < range_max && rng != nullptr && noise_sigma > 0.0) r += noise(*rng);
      scan.ranges.push_back(static_cast<float>(r));
    }
    return scan;
  }

  // A probability grid of the world seen from several poses. A hit marks the cell that
  // holds it, so a wall is known to its cell only; with the default origin the walls
  // of Default() (on whole and half metres) run through cell centres, and the grid is
  // unbiased. An origin on the walls' lines puts them on cell boundaries instead.
  ProbabilityGrid BuildGrid(const std::vector<Rigid2d>& poses, double resolution = 0.05,
                            const Eigen::Vector2d& origin = Eigen::Vector2d(-1.025, -1.025)) const {
    MapLimits limits;
    limits.resolution = resolution;
    limits.origin = origin;
    limits.width = static_cast<int>(14.0 / resolution);
    limits.height = static_cast<int>(12.0 / resolution);
    ProbabilityGrid grid(limits);
    const RangeDataInserter2D inserter;
    RangeDataOptions options;
    for (int repeat = 0; repeat < 3; ++repeat) {
      for (const Rigid2d& pose : poses) {
        inserter.Insert(TransformRangeData(ScanToRangeData(Scan(pose), options), pose), &grid);
      }
    }
    return grid;
  }

 private:
  std::vector<Segment> walls_;
};

}  // namespace youbot::autonomy::slam::testing

#endif  // YOUBOT_TESTS_UNIT_SLAM_SYNTHETIC_WORLD_H_
