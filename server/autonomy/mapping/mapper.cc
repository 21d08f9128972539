#include "server/autonomy/mapping/mapper.h"

#include <cmath>

namespace youbot::autonomy::mapping {

Mapper::Mapper(const MapperOptions& options)
    : options_(options), grid_(options.grid), inserter_(options.inserter), costmap_(options.costmap) {
  costmap_.Rebuild(grid_);
  synced_geometry_ = grid_.geometry_version();
}

void Mapper::SyncCostmap() {
  const ObstacleChanges obstacles = grid_.TakeObstacleChanges();
  const CellBox states = grid_.TakeStateChanges();
  if (grid_.geometry_version() != synced_geometry_) {
    // Right after a growth nothing changed yet: the costmap shifts its arrays. Changes
    // after a growth (not made by this class) need a full recompute.
    if (obstacles.empty() && states.empty()) {
      costmap_.Grow(grid_);
    } else {
      costmap_.Rebuild(grid_);
    }
    synced_geometry_ = grid_.geometry_version();
    const GridGeometry& g = grid_.geometry();
    pending_state_changes_ = CellBox{{0, 0}, {g.width - 1, g.height - 1}};
    return;
  }
  costmap_.Update(grid_, obstacles, states);
  pending_state_changes_.Extend(states);
}

void Mapper::Insert(const LidarScan& scan, const Eigen::Vector3d& pose) {
  const ScanPoints points = ProjectScan(scan, pose, options_.inserter.min_range);
  if (!points.ends.empty()) {
    const auto [lo, hi] = ScanBounds(points);
    if (grid_.EnsureContains(lo, hi)) SyncCostmap();
  }
  inserter_.Insert(points, &grid_);
  SyncCostmap();
}

void Mapper::ClearFootprint(const Eigen::Vector3d& pose) {
  const double r = options_.footprint_clear_radius;
  const Eigen::Vector2d c = pose.head<2>();
  if (grid_.EnsureContains(c.array() - r, c.array() + r)) SyncCostmap();
  const GridGeometry& g = grid_.geometry();
  const Eigen::Vector2i lo = g.CellAt(c.array() - r);
  const Eigen::Vector2i hi = g.CellAt(c.array() + r);
  for (int y = lo.y(); y <= hi.y(); ++y) {
    for (int x = lo.x(); x <= hi.x(); ++x) {
      const int i = g.Index(x, y);
      if (grid_.IsUnknown(i) && (g.CenterOf(Eigen::Vector2i(x, y)) - c).norm() <= r) {
        grid_.Update(i, static_cast<float>(options_.grid.clamp_min * 0.25));
      }
    }
  }
  SyncCostmap();
}

}  // namespace youbot::autonomy::mapping
