// LogOddsGrid: a growing occupancy grid storing clamped log-odds per cell.
//
// Cells start unknown. Each update adds a log-odds increment (positive for a hit,
// negative for a miss) and clamps the sum, so a cell can always change its mind in a
// bounded number of observations. A cell becomes occupied when its log-odds exceeds
// `occupied_log_odds` and stays so until it falls below `release_log_odds` (so walls
// seen at grazing angles do not flicker); an observed cell that is not occupied is free.
//
// The grid grows in steps of `growth_margin` when asked to contain a region it does not
// cover; the old cells keep their place in the map frame (the origin moves by whole cells).
// It records which cells changed state (unknown / free / occupied) so the costmap and
// the frontier search can work on the changed region only.
#ifndef YOUBOT_SERVER_AUTONOMY_MAPPING_OCCUPANCY_GRID_H_
#define YOUBOT_SERVER_AUTONOMY_MAPPING_OCCUPANCY_GRID_H_

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "server/autonomy/mapping/grid_2d.h"

namespace youbot::autonomy::mapping {

struct OccupancyGridOptions {
  double resolution = 0.05;          // m/cell
  double initial_half_extent = 8.0;  // m, the first grid is this far around the origin
  double growth_margin = 4.0;        // m added beyond the requested region when growing
  double max_extent = 80.0;          // m, the grid never grows wider or taller than this
  double clamp_min = -2.0;           // log-odds
  double clamp_max = 3.5;            // log-odds
  double occupied_log_odds = 0.0;    // a cell becomes occupied above this
  double release_log_odds = -0.6;    // and stops being occupied below this (hysteresis)
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(OccupancyGridOptions, resolution, initial_half_extent,
                                                growth_margin, max_extent, clamp_min, clamp_max,
                                                occupied_log_odds, release_log_odds)

// Cells that became occupied or stopped being occupied, and the box around them; and
// the cells observed for the first time (they stopped being unknown) with their box.
struct ObstacleChanges {
  std::vector<int> added;
  std::vector<int> removed;
  CellBox box;
  std::vector<int> known;
  CellBox known_box;
  bool empty() const { return added.empty() && removed.empty() && known.empty(); }
};

enum class CellState : uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

class LogOddsGrid {
 public:
  explicit LogOddsGrid(const OccupancyGridOptions& options = {});

  const OccupancyGridOptions& options() const { return options_; }
  const GridGeometry& geometry() const { return geometry_; }

  // Grows the grid (if needed and allowed) so it covers the box [min, max] in metres.
  // Returns true when the geometry changed.
  bool EnsureContains(const Eigen::Vector2d& min, const Eigen::Vector2d& max);

  float log_odds(int index) const { return log_odds_[index]; }
  CellState state(int index) const { return static_cast<CellState>(state_[index]); }
  bool IsFree(int index) const { return state_[index] == static_cast<uint8_t>(CellState::kFree); }
  bool IsOccupied(int index) const { return state_[index] == static_cast<uint8_t>(CellState::kOccupied); }
  bool IsUnknown(int index) const { return state_[index] == static_cast<uint8_t>(CellState::kUnknown); }
  const std::vector<uint8_t>& states() const { return state_; }

  // Adds `delta` to the cell's log-odds, clamped. The cell becomes observed.
  void Update(int index, float delta);

  // Occupancy in ROS convention: -1 unknown, else round(100 * p).
  int8_t OccupancyValue(int index) const;
  std::vector<int8_t> ToOccupancy() const;

  // Cells whose occupied/not-occupied status changed, and cells observed for the first
  // time, since the last TakeObstacleChanges.
  ObstacleChanges TakeObstacleChanges();
  // Cells whose state changed in any way since the last TakeStateChanges.
  CellBox TakeStateChanges();
  // The number of free cells.
  int free_cells() const { return free_cells_; }
  // The box of every cell observed so far (empty before the first update).
  const CellBox& known_box() const { return known_box_; }
  // Bumped on every state change and on growth.
  uint64_t version() const { return version_; }
  // Bumped on growth only.
  uint64_t geometry_version() const { return geometry_version_; }

 private:
  uint8_t StateOf(float log_odds, uint8_t before) const;

  OccupancyGridOptions options_;
  GridGeometry geometry_;
  std::vector<float> log_odds_;
  std::vector<uint8_t> state_;
  ObstacleChanges obstacle_changes_;
  CellBox state_changes_;
  CellBox known_box_;
  int free_cells_ = 0;
  uint64_t version_ = 0;
  uint64_t geometry_version_ = 0;
  std::array<int8_t, 1024> occupancy_lut_{};
};

}  // namespace youbot::autonomy::mapping

#endif  // YOUBOT_SERVER_AUTONOMY_MAPPING_OCCUPANCY_GRID_H_
