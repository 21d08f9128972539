#include "server/autonomy/mapping/scan_inserter.h"

#include <cmath>

#include "server/autonomy/mapping/ray_tracer.h"

namespace youbot::autonomy::mapping {
namespace {

float LogOdds(double p) { return static_cast<float>(std::log(p / (1.0 - p))); }

}  // namespace

ScanPoints ProjectScan(const LidarScan& scan, const Eigen::Vector3d& pose, double min_range) {
  ScanPoints points;
  const double c = std::cos(pose.z());
  const double s = std::sin(pose.z());
  const Eigen::Vector2d mount(scan.mount.x(), scan.mount.y());
  points.origin = pose.head<2>() + Eigen::Vector2d(c * mount.x() - s * mount.y(), s * mount.x() + c * mount.y());
  const double laser_yaw = pose.z() + scan.mount.z();
  points.ends.reserve(scan.ranges.size());
  points.hits.reserve(scan.ranges.size());
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    double range = scan.ranges[i];
    if (std::isnan(range) || range < min_range) continue;
    const bool hit = std::isfinite(range) && range < scan.range_max;
    if (!hit) range = scan.range_max;
    const double angle = laser_yaw + scan.angle_min + i * scan.angle_increment;
    points.ends.emplace_back(points.origin + range * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
    points.hits.push_back(hit ? 1 : 0);
  }
  return points;
}

std::pair<Eigen::Vector2d, Eigen::Vector2d> ScanBounds(const ScanPoints& points) {
  Eigen::Vector2d lo = points.origin;
  Eigen::Vector2d hi = points.origin;
  for (const auto& end : points.ends) {
    lo = lo.cwiseMin(end);
    hi = hi.cwiseMax(end);
  }
  return {lo, hi};
}

ScanInserter::ScanInserter(const ScanInserterOptions& options)
    : options_(options), hit_delta_(LogOdds(options.hit_probability)), miss_delta_(LogOdds(options.miss_probability)) {}

bool ScanInserter::Insert(const LidarScan& scan, const Eigen::Vector3d& pose, LogOddsGrid* grid) {
  return Insert(ProjectScan(scan, pose, options_.min_range), grid);
}

bool ScanInserter::Insert(const ScanPoints& points, LogOddsGrid* grid) {
  if (points.ends.empty()) return false;
  const auto [lo, hi] = ScanBounds(points);
  const bool grew = grid->EnsureContains(lo, hi);
  const GridGeometry& geometry = grid->geometry();
  if (grid->geometry_version() != geometry_version_ || touched_.size() != static_cast<size_t>(geometry.size())) {
    touched_.assign(geometry.size(), 0);
    stamp_ = 0;
    geometry_version_ = grid->geometry_version();
  }
  if (++stamp_ == 0) {
    std::fill(touched_.begin(), touched_.end(), 0);
    stamp_ = 1;
  }
  const Eigen::Vector2i origin_cell = geometry.CellAt(points.origin);
  if (!geometry.Contains(origin_cell)) return grew;
  // Hits first, so a cell that is both hit and crossed in this scan counts as a hit.
  for (size_t i = 0; i < points.ends.size(); ++i) {
    if (!points.hits[i]) continue;
    const Eigen::Vector2i cell = geometry.CellAt(points.ends[i]);
    if (!geometry.Contains(cell)) continue;
    const int index = geometry.Index(cell);
    if (touched_[index] == stamp_) continue;
    touched_[index] = stamp_;
    grid->Update(index, hit_delta_);
  }
  for (size_t i = 0; i < points.ends.size(); ++i) {
    const Eigen::Vector2i end = geometry.CellAt(points.ends[i]);
    const bool hit = points.hits[i] != 0;
    TraceRay(geometry, points.origin, points.ends[i], [&](int x, int y) {
      if (hit && x == end.x() && y == end.y()) return false;
      if (x < 0 || y < 0 || x >= geometry.width || y >= geometry.height) return false;
      const int index = geometry.Index(x, y);
      if (touched_[index] != stamp_) {
        touched_[index] = stamp_;
        grid->Update(index, miss_delta_);
      }
      return true;
    });
  }
  return grew;
}

}  // namespace youbot::autonomy::mapping
