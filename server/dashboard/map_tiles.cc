#include "server/dashboard/map_tiles.h"

#include <algorithm>
#include <cstring>

namespace youbot::server::dashboard {
namespace {

bool SameFrame(const v1::OccupancyGrid& a, const v1::OccupancyGrid& b) {
  return a.width() == b.width() && a.height() == b.height() && a.resolution() == b.resolution() &&
         a.origin().x() == b.origin().x() && a.origin().y() == b.origin().y() &&
         a.origin().yaw() == b.origin().yaw() && a.data().size() == b.data().size() &&
         a.data().size() == static_cast<size_t>(a.width()) * a.height();
}

}  // namespace

std::optional<v1::MapUpdate> DiffMaps(const v1::MapSnapshot& before, const v1::MapSnapshot& after,
                                      double max_fraction) {
  const v1::OccupancyGrid& a = before.grid();
  const v1::OccupancyGrid& b = after.grid();
  if (!SameFrame(a, b) || a.width() == 0 || a.height() == 0) return std::nullopt;
  const uint32_t W = b.width(), H = b.height();
  const char* pa = a.data().data();
  const char* pb = b.data().data();
  v1::MapUpdate update;
  update.set_base_version(before.version());
  size_t cells = 0;
  const size_t budget = static_cast<size_t>(max_fraction * W * H);
  for (uint32_t ty = 0; ty < H; ty += kMapTileSize) {
    const uint32_t th = std::min(kMapTileSize, H - ty);
    for (uint32_t tx = 0; tx < W; tx += kMapTileSize) {
      const uint32_t tw = std::min(kMapTileSize, W - tx);
      bool changed = false;
      for (uint32_t r = 0; r < th && !changed; ++r) {
        const size_t off = static_cast<size_t>(ty + r) * W + tx;
        changed = std::memcmp(pa + off, pb + off, tw) != 0;
      }
      if (!changed) continue;
      cells += static_cast<size_t>(tw) * th;
      if (cells > budget) return std::nullopt;
      v1::MapTile* tile = update.add_tiles();
      tile->set_x(tx);
      tile->set_y(ty);
      tile->set_width(tw);
      tile->set_height(th);
      std::string* data = tile->mutable_data();
      data->reserve(static_cast<size_t>(tw) * th);
      for (uint32_t r = 0; r < th; ++r) data->append(pb + static_cast<size_t>(ty + r) * W + tx, tw);
    }
  }
  v1::MapSnapshot* snap = update.mutable_snapshot();
  *snap = after;
  snap->mutable_grid()->clear_data();
  return update;
}

bool ApplyMapUpdate(const v1::MapUpdate& update, v1::OccupancyGrid* grid) {
  const v1::OccupancyGrid& g = update.snapshot().grid();
  if (g.width() != grid->width() || g.height() != grid->height() ||
      grid->data().size() != static_cast<size_t>(grid->width()) * grid->height())
    return false;
  std::string* data = grid->mutable_data();
  for (const v1::MapTile& t : update.tiles()) {
    if (t.x() + t.width() > grid->width() || t.y() + t.height() > grid->height() ||
        t.data().size() != static_cast<size_t>(t.width()) * t.height())
      return false;
    for (uint32_t r = 0; r < t.height(); ++r)
      std::memcpy(data->data() + static_cast<size_t>(t.y() + r) * grid->width() + t.x(),
                  t.data().data() + static_cast<size_t>(r) * t.width(), t.width());
  }
  return true;
}

double FreeArea(const v1::OccupancyGrid& grid) {
  size_t free = 0;
  for (char c : grid.data()) {
    const auto v = static_cast<int8_t>(c);
    if (v >= 0 && v < 50) ++free;
  }
  return static_cast<double>(free) * grid.resolution() * grid.resolution();
}

}  // namespace youbot::server::dashboard
