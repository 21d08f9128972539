#include "server/autonomy/mapping/costmap.h"

#include <algorithm>
#include <cmath>

namespace youbot::autonomy::mapping {
namespace {

constexpr double kInfinity = 1e20;

// One-dimensional squared distance transform of f[0..n), into d; v and z are scratch
// of sizes n and n + 1.
void Transform1d(const double* f, int n, double* d, int* v, double* z) {
  int k = 0;
  v[0] = 0;
  z[0] = -kInfinity;
  z[1] = kInfinity;
  for (int q = 1; q < n; ++q) {
    double s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * q - 2.0 * v[k]);
    while (s <= z[k]) {
      --k;
      s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * q - 2.0 * v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInfinity;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    d[q] = (q - v[k]) * static_cast<double>(q - v[k]) + f[v[k]];
  }
}

// Transforms the w x h row-major array `grid` in place; scratch sized to max(w, h) (+1).
void Transform2d(double* grid, int w, int h, std::vector<double>& f, std::vector<double>& d,
                 std::vector<int>& v, std::vector<double>& z) {
  const int n = std::max(w, h);
  f.resize(n);
  d.resize(n);
  v.resize(n);
  z.resize(n + 1);
  for (int x = 0; x < w; ++x) {
    for (int y = 0; y < h; ++y) f[y] = grid[y * w + x];
    Transform1d(f.data(), h, d.data(), v.data(), z.data());
    for (int y = 0; y < h; ++y) grid[y * w + x] = d[y];
  }
  for (int y = 0; y < h; ++y) {
    double* row = grid + y * w;
    std::copy_n(row, w, f.data());
    Transform1d(f.data(), w, row, v.data(), z.data());
  }
}

}  // namespace

std::vector<double> SquaredDistanceTransform(const std::vector<uint8_t>& obstacle, int width, int height) {
  std::vector<double> grid(obstacle.size());
  for (size_t i = 0; i < obstacle.size(); ++i) grid[i] = obstacle[i] ? 0.0 : kInfinity;
  std::vector<double> f, d, z;
  std::vector<int> v;
  Transform2d(grid.data(), width, height, f, d, v, z);
  return grid;
}

InflationCostmap::InflationCostmap(const CostmapOptions& options) : options_(options) {
  circumscribed_cost_ = CostFor(static_cast<float>(options_.circumscribed_radius));
  cost_lut_.resize(static_cast<size_t>(options_.inflation_radius * 1000.0) + 2);
  for (size_t mm = 0; mm < cost_lut_.size(); ++mm) cost_lut_[mm] = CostFor(static_cast<float>(mm * 1e-3));
}

void InflationCostmap::CountUnknown(const LogOddsGrid& grid) {
  unknown_kernel_.clear();
  unknown_half_.clear();
  unknown_count_.clear();
  if (!(options_.unknown_radius > 0.0)) return;
  const double r = options_.unknown_radius / geometry_.resolution;
  const int reach = static_cast<int>(std::floor(r + 1e-9));
  unknown_half_.resize(2 * reach + 1);
  for (int dy = -reach; dy <= reach; ++dy) {
    unknown_half_[dy + reach] = static_cast<int>(std::floor(std::sqrt(std::max(0.0, r * r - dy * dy)) + 1e-9));
    for (int dx = -unknown_half_[dy + reach]; dx <= unknown_half_[dy + reach]; ++dx) {
      unknown_kernel_.emplace_back(dx, dy);
    }
  }
  unknown_count_.assign(geometry_.size(), 0);
  CountUnknownIn(grid, CellBox{{0, 0}, {geometry_.width - 1, geometry_.height - 1}});
}

void InflationCostmap::CountUnknownIn(const LogOddsGrid& grid, const CellBox& box) {
  if (unknown_count_.empty() || box.empty()) return;
  const int reach = static_cast<int>(unknown_half_.size() / 2);
  const int w = geometry_.width, h = geometry_.height;
  // Row prefix sums of unknown cells over the box grown by the reach, then each disc row
  // by two lookups.
  const CellBox source = box.Grown(reach).Clipped(w, h);
  const int sw = source.width();
  std::vector<int> prefix(static_cast<size_t>(sw + 1) * source.height(), 0);
  for (int y = source.min.y(); y <= source.max.y(); ++y) {
    int* row = prefix.data() + static_cast<size_t>(y - source.min.y()) * (sw + 1);
    const int base = geometry_.Index(source.min.x(), y);
    for (int x = 0; x < sw; ++x) row[x + 1] = row[x] + (grid.IsUnknown(base + x) ? 1 : 0);
  }
  for (int y = box.min.y(); y <= box.max.y(); ++y) {
    for (int x = box.min.x(); x <= box.max.x(); ++x) {
      int count = 0;
      for (int dy = -reach; dy <= reach; ++dy) {
        const int yy = y + dy;
        if (yy < 0 || yy >= h) continue;
        const int* row = prefix.data() + static_cast<size_t>(yy - source.min.y()) * (sw + 1);
        const int x0 = std::max(0, x - unknown_half_[dy + reach]) - source.min.x();
        const int x1 = std::min(w, x + unknown_half_[dy + reach] + 1) - source.min.x();
        count += row[x1] - row[x0];
      }
      unknown_count_[geometry_.Index(x, y)] = static_cast<uint16_t>(count);
    }
  }
}

uint8_t InflationCostmap::CostFor(float distance) const {
  // Distances are floats: compare with a little slack.
  if (distance <= options_.lethal_radius + 1e-6) return kInscribed;
  if (distance >= options_.inflation_radius - 1e-6) return kFree;
  const double cost = (kInscribed - 1) * std::exp(-options_.cost_scaling_factor * (distance - options_.lethal_radius));
  return static_cast<uint8_t>(std::clamp(std::lround(cost), 1L, static_cast<long>(kInscribed - 1)));
}

void InflationCostmap::Rebuild(const LogOddsGrid& grid) {
  geometry_ = grid.geometry();
  grid_geometry_version_ = grid.geometry_version();
  distance_.assign(geometry_.size(), static_cast<float>(options_.inflation_radius));
  cost_.assign(geometry_.size(), kUnknown);
  const CellBox all{{0, 0}, {geometry_.width - 1, geometry_.height - 1}};
  CountUnknown(grid);
  RecomputeDistances(grid, all);
  RecomputeCosts(grid, all);
  ++version_;
}

namespace {

// The cells of `outer` outside `inner` (a sub-box of it), as up to four boxes.
std::vector<CellBox> Ring(const CellBox& outer, const CellBox& inner) {
  if (inner.empty()) return {outer};
  std::vector<CellBox> out;
  auto add = [&](const CellBox& b) {
    if (!b.empty()) out.push_back(b);
  };
  add({outer.min, {outer.max.x(), inner.min.y() - 1}});
  add({{outer.min.x(), inner.max.y() + 1}, outer.max});
  add({{outer.min.x(), inner.min.y()}, {inner.min.x() - 1, inner.max.y()}});
  add({{inner.max.x() + 1, inner.min.y()}, {outer.max.x(), inner.max.y()}});
  return out;
}

}  // namespace

void InflationCostmap::Grow(const LogOddsGrid& grid) {
  const GridGeometry& ng = grid.geometry();
  const GridGeometry og = geometry_;
  const Eigen::Vector2d shift = (og.origin - ng.origin) / ng.resolution;
  const Eigen::Vector2i offset(static_cast<int>(std::lround(shift.x())), static_cast<int>(std::lround(shift.y())));
  const bool extends = og.size() > 0 && ng.resolution == og.resolution && offset.x() >= 0 && offset.y() >= 0 &&
                       std::abs(shift.x() - offset.x()) < 1e-6 && std::abs(shift.y() - offset.y()) < 1e-6 &&
                       offset.x() + og.width <= ng.width && offset.y() + og.height <= ng.height &&
                       distance_.size() == static_cast<size_t>(og.size());
  if (!extends) {
    Rebuild(grid);
    return;
  }
  geometry_ = ng;
  grid_geometry_version_ = grid.geometry_version();
  const float cap = static_cast<float>(options_.inflation_radius);
  std::vector<float> distance(ng.size(), cap);
  std::vector<uint8_t> cost(ng.size(), kUnknown);
  std::vector<uint16_t> count(unknown_count_.empty() ? 0 : ng.size(), 0);
  for (int y = 0; y < og.height; ++y) {
    const int src = y * og.width;
    const int dst = ng.Index(offset.x(), offset.y() + y);
    std::copy_n(distance_.begin() + src, og.width, distance.begin() + dst);
    std::copy_n(cost_.begin() + src, og.width, cost.begin() + dst);
    if (!count.empty()) std::copy_n(unknown_count_.begin() + src, og.width, count.begin() + dst);
  }
  distance_ = std::move(distance);
  cost_ = std::move(cost);
  unknown_count_ = std::move(count);
  const CellBox all{{0, 0}, {ng.width - 1, ng.height - 1}};
  const CellBox old_box{offset, offset + Eigen::Vector2i(og.width - 1, og.height - 1)};
  // Distances: only the new cells (no obstacle was added, so the old ones keep theirs).
  for (const CellBox& b : Ring(all, old_box)) RecomputeDistances(grid, b);
  // Unknown tallies and costs: the new cells and the old ones near the old edge.
  const int reach = unknown_half_.empty() ? 0 : static_cast<int>(unknown_half_.size() / 2);
  const CellBox inner{old_box.min.array() + reach, old_box.max.array() - reach};
  for (const CellBox& b : Ring(all, inner.empty() ? CellBox{} : inner)) {
    CountUnknownIn(grid, b);
    RecomputeCosts(grid, b);
  }
  ++version_;
}

void InflationCostmap::EnsureKernels() {
  if (!kernel_.empty()) return;
  const int radius = static_cast<int>(std::ceil(options_.inflation_radius / geometry_.resolution));
  for (int dy = -radius; dy <= radius; ++dy) {
    for (int dx = -radius; dx <= radius; ++dx) {
      const float d = static_cast<float>(std::hypot(dx, dy) * geometry_.resolution);
      if (d < options_.inflation_radius) kernel_.push_back({dx, dy, d});
    }
  }
}

void InflationCostmap::Update(const LogOddsGrid& grid, const ObstacleChanges& obstacle_changes,
                              const CellBox& state_changes) {
  if (grid.geometry_version() != grid_geometry_version_ || !(grid.geometry() == geometry_)) {
    Rebuild(grid);
    return;
  }
  if (obstacle_changes.empty() && state_changes.empty()) return;
  const int radius = static_cast<int>(std::ceil(options_.inflation_radius / geometry_.resolution));
  EnsureKernels();
  constexpr int kTile = 8;
  std::vector<int64_t> tiles;
  for (int i : obstacle_changes.removed) {
    if (grid.IsOccupied(i)) continue;
    const Eigen::Vector2i c = geometry_.CellOf(i);
    tiles.push_back((static_cast<int64_t>(c.y() / kTile) << 32) | (c.x() / kTile));
  }
  std::sort(tiles.begin(), tiles.end());
  tiles.erase(std::unique(tiles.begin(), tiles.end()), tiles.end());
  for (int64_t t : tiles) {
    const Eigen::Vector2i lo(static_cast<int>(t & 0xffffffff) * kTile, static_cast<int>(t >> 32) * kTile);
    const CellBox tile{lo, lo.array() + (kTile - 1)};
    RecomputeDistances(grid, tile.Grown(radius).Clipped(geometry_.width, geometry_.height));
  }
  for (int i : obstacle_changes.added) {
    if (!grid.IsOccupied(i)) continue;
    const Eigen::Vector2i c = geometry_.CellOf(i);
    const bool inside = c.x() >= radius && c.y() >= radius && c.x() + radius < geometry_.width &&
                        c.y() + radius < geometry_.height;
    for (const KernelCell& k : kernel_) {
      const int x = c.x() + k.dx;
      const int y = c.y() + k.dy;
      if (!inside && (x < 0 || y < 0 || x >= geometry_.width || y >= geometry_.height)) continue;
      float& d = distance_[y * geometry_.width + x];
      d = std::min(d, k.distance);
    }
  }
  // Newly observed cells leave the unknown tally of the cells around them.
  if (!unknown_count_.empty()) {
    for (int i : obstacle_changes.known) {
      const Eigen::Vector2i c = geometry_.CellOf(i);
      for (const Eigen::Vector2i& k : unknown_kernel_) {
        const int x = c.x() + k.x();
        const int y = c.y() + k.y();
        if (x < 0 || y < 0 || x >= geometry_.width || y >= geometry_.height) continue;
        uint16_t& n = unknown_count_[y * geometry_.width + x];
        if (n > 0) --n;
      }
    }
  }
  CellBox cost_box = state_changes;
  if (!obstacle_changes.box.empty()) cost_box.Extend(obstacle_changes.box.Grown(radius));
  if (!obstacle_changes.known_box.empty()) {
    cost_box.Extend(obstacle_changes.known_box.Grown(
        static_cast<int>(std::ceil(options_.unknown_radius / geometry_.resolution))));
  }
  RecomputeCosts(grid, cost_box.Clipped(geometry_.width, geometry_.height));
  ++version_;
}

void InflationCostmap::RecomputeDistances(const LogOddsGrid& grid, const CellBox& box) {
  const int radius = static_cast<int>(std::ceil(options_.inflation_radius / geometry_.resolution));
  const CellBox source = box.Grown(radius).Clipped(geometry_.width, geometry_.height);
  const int w = source.width();
  const int h = source.height();
  column_.resize(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y) {
    const int row = geometry_.Index(source.min.x(), source.min.y() + y);
    for (int x = 0; x < w; ++x) column_[y * w + x] = grid.IsOccupied(row + x) ? 0.0 : kInfinity;
  }
  Transform2d(column_.data(), w, h, f_, d_, v_, z_);
  const float cap = static_cast<float>(options_.inflation_radius);
  const double resolution = geometry_.resolution;
  for (int y = box.min.y(); y <= box.max.y(); ++y) {
    const double* src = column_.data() + (y - source.min.y()) * w - source.min.x();
    float* dst = distance_.data() + geometry_.Index(0, y);
    for (int x = box.min.x(); x <= box.max.x(); ++x) {
      dst[x] = std::min(cap, static_cast<float>(std::sqrt(src[x]) * resolution));
    }
  }
}

void InflationCostmap::RecomputeCosts(const LogOddsGrid& grid, const CellBox& box) {
  if (box.empty()) return;
  for (int y = box.min.y(); y <= box.max.y(); ++y) {
    for (int x = box.min.x(); x <= box.max.x(); ++x) {
      const int i = geometry_.Index(x, y);
      if (grid.IsOccupied(i)) {
        cost_[i] = kLethal;
      } else if (grid.IsUnknown(i)) {
        cost_[i] = kUnknown;
      } else if (!unknown_count_.empty() && unknown_count_[i] > 0) {
        cost_[i] = kInscribed;
      } else {
        // Rounded to the mm: a float distance capped at the inflation radius reads 0.8999..
        cost_[i] = cost_lut_[std::min(cost_lut_.size() - 1, static_cast<size_t>(std::lround(distance_[i] * 1000.0f)))];
      }
    }
  }
}

uint8_t InflationCostmap::CostAt(const Eigen::Vector2d& point) const {
  const Eigen::Vector2i cell = geometry_.CellAt(point);
  return geometry_.Contains(cell) ? cost_[geometry_.Index(cell)] : kUnknown;
}

float InflationCostmap::DistanceAt(const Eigen::Vector2d& point) const {
  const Eigen::Vector2i cell = geometry_.CellAt(point);
  return geometry_.Contains(cell) ? distance_[geometry_.Index(cell)] : 0.0f;
}

}  // namespace youbot::autonomy::mapping
