// Mapper: the occupancy grid and its costmap, kept in step scan by scan.
//
// Insert() traces a scan into the log-odds grid and brings the costmap up to date in
// the changed region only. ClearFootprint() marks the cells under the base as free
// where nothing was seen yet (the base stands there, so they are free). Both grow the
// grid first, when needed, and let the costmap follow the growth before any cell
// changes (InflationCostmap::Grow shifts its arrays instead of recomputing them).
#ifndef YOUBOT_SERVER_AUTONOMY_MAPPING_MAPPER_H_
#define YOUBOT_SERVER_AUTONOMY_MAPPING_MAPPER_H_

#include <nlohmann/json.hpp>

#include "server/autonomy/io/robot_io.h"
#include "server/autonomy/mapping/costmap.h"
#include "server/autonomy/mapping/occupancy_grid.h"
#include "server/autonomy/mapping/scan_inserter.h"

namespace youbot::autonomy::mapping {

struct MapperOptions {
  OccupancyGridOptions grid;
  ScanInserterOptions inserter;
  CostmapOptions costmap;
  double footprint_clear_radius = 0.17;  // m
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(MapperOptions, grid, inserter, costmap, footprint_clear_radius)

class Mapper {
 public:
  explicit Mapper(const MapperOptions& options = {});

  // Inserts a scan taken with the base at `pose` (map frame) and updates the costmap.
  void Insert(const LidarScan& scan, const Eigen::Vector3d& pose);
  // Marks the unknown cells under the base at `pose` as free.
  void ClearFootprint(const Eigen::Vector3d& pose);

  const LogOddsGrid& grid() const { return grid_; }
  const InflationCostmap& costmap() const { return costmap_; }
  const MapperOptions& options() const { return options_; }
  // The state-change box accumulated since the last TakeStateChanges (for frontier search).
  CellBox TakeStateChanges() { return std::exchange(pending_state_changes_, CellBox{}); }

 private:
  void SyncCostmap();

  MapperOptions options_;
  LogOddsGrid grid_;
  ScanInserter inserter_;
  InflationCostmap costmap_;
  CellBox pending_state_changes_;
  uint64_t synced_geometry_ = ~uint64_t{0};
};

}  // namespace youbot::autonomy::mapping

#endif  // YOUBOT_SERVER_AUTONOMY_MAPPING_MAPPER_H_
