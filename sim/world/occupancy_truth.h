// OccupancyTruth: the scenario's true occupancy (walls and tables) on a grid, and the free
// area the robot can reach from its start, for scoring exploration coverage.
//
// A cell is occupied when any wall box or table disc comes within half a cell of its
// centre. `traversable` holds the cells the robot's centre may occupy: free cells at least
// robot_radius from every occupied cell (and off the grid's rim). `reachable` holds the
// traversable cells 8-connected to the start cell.
// `reachable_free` is the free area the robot's disc sweeps from there: every free cell
// within robot_radius of a reachable cell. Coverage is scored against reachable_free.
//
// ScoreCoverage compares a map in ROS OccupancyGrid convention (-1 unknown, 0..100, in a
// frame whose pose in the world is map_in_world) with reachable_free: a reachable free
// cell counts as mapped when the map cell under its centre is known (free or occupied),
// and as mapped free when that cell is also below free_threshold.
#ifndef YOUBOT_SIM_WORLD_OCCUPANCY_TRUTH_H_
#define YOUBOT_SIM_WORLD_OCCUPANCY_TRUTH_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "sim/scenario/scenario.h"

namespace youbot::sim {

struct OccupancyTruth {
  double resolution = 0.05;                          // m per cell
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // world xy of cell (0, 0)'s lower corner
  int width = 0;                                     // cells along x
  int height = 0;                                    // cells along y
  // Row-major from the origin (index = y * width + x), 1 = set.
  std::vector<uint8_t> occupied;
  std::vector<uint8_t> traversable;
  std::vector<uint8_t> reachable;
  std::vector<uint8_t> reachable_free;
  size_t occupied_count = 0;
  size_t traversable_count = 0;
  size_t reachable_count = 0;
  size_t reachable_free_count = 0;

  bool Contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  size_t Index(int x, int y) const { return static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x); }
  // The cell holding world point p; false when outside the grid.
  bool CellOf(const Eigen::Vector2d& p, int* x, int* y) const;
  Eigen::Vector2d CellCenter(int x, int y) const;
  double reachable_free_area() const { return static_cast<double>(reachable_free_count) * resolution * resolution; }
};

// A map to score, in ROS OccupancyGrid convention (row-major from `origin`, the outer
// corner of cell (0, 0) in the map frame).
struct MapRaster {
  double resolution = 0.05;                          // m per cell
  int width = 0;
  int height = 0;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // map frame
  const int8_t* cells = nullptr;                     // width * height values
  size_t cell_count = 0;
  Eigen::Vector3d map_in_world = Eigen::Vector3d::Zero();  // (x, y, yaw) of the map frame
};

struct CoverageScore {
  size_t reachable_free_cells = 0;  // the truth's reachable free cells
  size_t mapped_cells = 0;          // of them, known in the map
  size_t mapped_free_cells = 0;     // of them, known free in the map
  double coverage = 0.0;            // mapped_cells / reachable_free_cells (0 when none)
  double free_coverage = 0.0;       // mapped_free_cells / reachable_free_cells
  double reachable_free_area = 0.0; // m^2
  double mapped_free_area = 0.0;    // m^2 of the reachable free area known in the map
};

CoverageScore ScoreCoverage(const OccupancyTruth& truth, const MapRaster& map, int free_threshold = 50);

// Rasterises `scenario` over the walls' bounding box plus `margin`. robot_radius is the
// clearance the robot's centre keeps from obstacles (0.30 m fits a 0.57 x 0.36 base turning
// through doors of 0.9 m and more).
OccupancyTruth ComputeOccupancyTruth(const Scenario& scenario, double resolution = 0.05, double robot_radius = 0.30,
                                     double margin = 0.5);

}  // namespace youbot::sim

#endif  // YOUBOT_SIM_WORLD_OCCUPANCY_TRUTH_H_
