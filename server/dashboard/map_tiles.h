// map_tiles: the changed part of an occupancy grid between two snapshots, as tiles.
#ifndef YOUBOT_SERVER_DASHBOARD_MAP_TILES_H_
#define YOUBOT_SERVER_DASHBOARD_MAP_TILES_H_

#include <optional>

#include "youbot/v1/dashboard.pb.h"
#include "youbot/v1/map.pb.h"

namespace youbot::server::dashboard {

inline constexpr uint32_t kMapTileSize = 32;  // cells per tile side

// A MapUpdate that turns `before`'s grid into `after`'s: the tiles (kMapTileSize square,
// clipped at the edges) whose cells differ, and `after` without grid.data. nullopt when
// the grids differ in size, origin or resolution, or when the changed tiles would carry
// more than `max_fraction` of the grid's cells (a full frame is cheaper then).
std::optional<v1::MapUpdate> DiffMaps(const v1::MapSnapshot& before, const v1::MapSnapshot& after,
                                      double max_fraction = 0.5);

// Applies `update` to `grid` (which must be of update.base_version); false when the
// tiles do not fit it. For tests and for clients written in C++.
bool ApplyMapUpdate(const v1::MapUpdate& update, v1::OccupancyGrid* grid);

// m^2 of known free cells (0 <= value < 50).
double FreeArea(const v1::OccupancyGrid& grid);

}  // namespace youbot::server::dashboard

#endif  // YOUBOT_SERVER_DASHBOARD_MAP_TILES_H_
